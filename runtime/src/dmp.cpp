// DMP integrator: start, step and read (see docs/dmp.md). The parts are in their own files
// (dmp_internal.hpp lists them).
#include "btdmp/rt/dmp.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

#include "dmp_basis.hpp"
#include "dmp_exp.hpp"
#include "dmp_internal.hpp"

namespace btdmp::rt {
namespace {

using detail::kOne;

// v > 0 and finite (false for NaN): two compares, no isfinite.
bool finite_positive(real v) {
  return v > 0 && v <= std::numeric_limits<real>::max();
}

DmpError check_start(const DmpSpec& spec, const real* params, const DmpStart& start, real dt,
                     DmpDim* dims, std::uint8_t dim_capacity) {
  const unsigned dim_count = spec.pos_dims + (spec.has_orientation ? 3u : 0u);
  if (dim_count > 255u || dim_count > dim_capacity) {
    return DmpError::TooManyDims;
  }
  if (dims == nullptr || params == nullptr || dim_count == 0 || spec.n_basis == 0) {
    return DmpError::BadStart;
  }
  if (spec.pos_dims > 0 && start.position == nullptr) {
    return DmpError::BadStart;
  }
  if (spec.has_orientation && start.quaternion == nullptr) {
    return DmpError::BadStart;
  }
  if (!finite_positive(start.tau_scale) || !finite_positive(spec.tau) || !finite_positive(spec.k) ||
      !finite_positive(spec.alpha)) {
    return DmpError::BadStart;
  }
  if (!finite_positive(dt)) {
    return DmpError::BadStep;
  }
  return DmpError::Ok;
}

// The phase after st.steps steps. Closed form rather than s *= s_decay: in float the product's
// rounding is biased (measured 3.5e-5 relative after 5000 steps at alpha = 1), the exponential
// is exact to a few ulp. Beyond r = 40 (s = 4e-18) the forcing is over: s = 0.
[[gnu::always_inline]] inline real phase_at(const DmpState& st) {
  const real r = st.phase_rate * static_cast<real>(st.steps);
  return r < detail::kExpNegMax ? detail::exp_neg(r) : real(0);
}

// The first step's window and basis sums from the start's constants (out of line: the other
// steps keep the loop as it was). A prepared start left the sums in dims[].acc already.
[[gnu::noinline]] real first_sums(DmpState& st) {
  const DmpConstants& p = *st.prepared;
  st.basis_lo = p.basis_lo1;
  st.basis_hi = p.basis_hi1;
  return p.inv_sum1;
}

// The phase after the first step, as dmp_step computes it.
real first_phase(DmpState st) {
  st.steps = 1;
  return phase_at(st);
}

// The part of a start that does not depend on the start state: constants, the transition, the
// basis window at s = 1 and the basis sums there (into dims[].acc); returns 1 / their sum.
real start_constants(DmpState& st, DmpDim* dims, const DmpSpec& spec, const real* params,
                     real tau_scale, real dt) {
  st = DmpState{};
  st.spec = &spec;
  st.params = params;
  st.dims = dims;
  st.dim_count = dmp_dim_count(spec);
  st.tau = spec.tau * tau_scale;
  st.inv_tau = kOne / st.tau;
  st.k = spec.k;
  st.d = real(2) * std::sqrt(spec.k);
  st.step_dt = dt;
  st.centres = params + spec.basis_offset;
  st.widths = st.centres + spec.n_basis;
  st.weights = params + spec.weight_offset;
  st.s = kOne;
  detail::compute_transition(st, spec.alpha, dt);
  st.full_scan = !detail::reach_monotone(st.centres, st.widths, spec.n_basis);
  st.basis_hi = st.full_scan ? spec.n_basis : 0;
  detail::update_window(st, st.s);
  return detail::accumulate(st, st.s);
}

// The start's transition and basis window, the fields DmpState and DmpConstants share by name:
// dmp_prepare() stores them, a prepared start copies them back.
template <class To, class From>
void copy_start_fields(To& to, const From& from) {
  for (int i = 0; i < 4; ++i) to.phi[i] = from.phi[i];
  for (int i = 0; i < 2; ++i) {
    to.gamma0[i] = from.gamma0[i];
    to.gamma1[i] = from.gamma1[i];
  }
  to.s_decay = from.s_decay;
  to.phase_rate = from.phase_rate;
  to.full_scan = from.full_scan;
  to.basis_lo = from.basis_lo;
  to.basis_hi = from.basis_hi;
}

bool prepared_for(const DmpConstants* p, const DmpSpec& spec, real tau_scale, real dt) {
  return p != nullptr && p->spec == &spec && p->tau_scale == tau_scale && p->dt == dt;
}

// start_constants() from dmp_prepare()'s copy: the same values, bit for bit, except dims[].acc,
// which dmp_start sets to the first step's sums (acc1, which first_sums() takes); it reads the
// sums at s = 1 from p.acc. Every field is assigned (q_goal by dmp_start) rather than the state
// zeroed first: zeroing is a 31-word store loop (a memset call on the M4) for fields written again.
real copy_constants(DmpState& st, DmpDim* dims, const DmpSpec& spec, const real* params,
                    const DmpConstants& p) {
  st.spec = &spec;
  st.params = params;
  st.dims = dims;
  st.dim_count = dmp_dim_count(spec);
  st.tau = p.tau;
  st.inv_tau = p.inv_tau;
  st.k = spec.k;
  st.d = p.d;
  st.step_dt = p.dt;
  st.centres = params + spec.basis_offset;
  st.widths = st.centres + spec.n_basis;
  st.weights = params + spec.weight_offset;
  st.s = kOne;
  st.t = 0;
  st.steps = 0;
  copy_start_fields(st, p);
  st.prepared = &p;
  return p.inv_sum;
}

}  // namespace

DmpError dmp_prepare(DmpConstants& out, const DmpSpec& spec, const real* params, real tau_scale,
                     real dt, DmpDim* scratch, std::uint8_t dim_capacity) {
  static constexpr real kAny[4] = {1, 0, 0, 0};  // the checks need a start; its values are unused
  const DmpStart start{kAny, nullptr, kAny, nullptr, nullptr, tau_scale, nullptr};
  const std::uint8_t cap = dim_capacity < kMaxPosDims + 3 ? dim_capacity : kMaxPosDims + 3;
  if (const DmpError e = check_start(spec, params, start, dt, scratch, cap); e != DmpError::Ok) {
    return e;
  }
  DmpState st;
  const real inv_sum = start_constants(st, scratch, spec, params, tau_scale, dt);
  out = DmpConstants{};
  out.spec = &spec;
  out.tau_scale = tau_scale;
  out.dt = dt;
  out.tau = st.tau;
  out.inv_tau = st.inv_tau;
  out.d = st.d;
  copy_start_fields(out, st);
  out.inv_sum = inv_sum;
  for (std::uint8_t i = 0; i < st.dim_count; ++i) out.acc[i] = scratch[i].acc;
  // The first step's window and sums, as dmp_step computes them.
  const real s1 = first_phase(st);
  detail::update_window(st, s1);
  out.inv_sum1 = detail::accumulate(st, s1);
  out.basis_lo1 = st.basis_lo;
  out.basis_hi1 = st.basis_hi;
  for (std::uint8_t i = 0; i < st.dim_count; ++i) out.acc1[i] = scratch[i].acc;
  out.goal_ready = spec.has_orientation &&
                   detail::unit_quaternion(params + spec.goal_offset + spec.pos_dims, out.q_goal);
  return DmpError::Ok;
}

DmpError dmp_start(DmpState& st, DmpDim* dims, std::uint8_t dim_capacity, const DmpSpec& spec,
                   const real* params, const DmpStart& start, real dt) {
  if (const DmpError e = check_start(spec, params, start, dt, dims, dim_capacity);
      e != DmpError::Ok) {
    return e;
  }
  const bool prepared = prepared_for(start.prepared, spec, start.tau_scale, dt);
  const real inv_sum = prepared ? copy_constants(st, dims, spec, params, *start.prepared)
                                : start_constants(st, dims, spec, params, start.tau_scale, dt);
  const real* goal = start.goal_override ? start.goal_override : params + spec.goal_offset;
  for (std::uint8_t i = 0; i < spec.pos_dims; ++i) {
    DmpDim& dim = dims[i];
    dim.y = dim.y0 = start.position[i];
    dim.z = start.velocity ? st.tau * start.velocity[i] : real(0);
    dim.goal = goal[i];
    dim.x = dim.y - dim.goal;
  }
  if (spec.has_orientation) {
    if (const DmpError e =
            detail::start_orientation(st, spec, goal + spec.pos_dims, prepared, start);
        e != DmpError::Ok) {
      return e;
    }
  } else {
    st.q_goal[0] = kOne;  // the identity: no orientation
    st.q_goal[1] = st.q_goal[2] = st.q_goal[3] = 0;
  }
  // The sums at s = 1 (u_prev) and those dims[].acc keeps: the prepared ones (the first step's,
  // which first_sums() then leaves in place), or start_constants()'s, copied out of dims[].acc.
  real own[kMaxPosDims + 3];
  const real* acc_s1 = own;
  const real* acc_kept = own;
  if (prepared) {
    acc_s1 = start.prepared->acc;
    acc_kept = start.prepared->acc1;
  } else {
    for (std::uint8_t i = 0; i < st.dim_count; ++i) own[i] = dims[i].acc;
  }
  for (std::uint8_t i = 0; i < st.dim_count; ++i) {
    dims[i].start_offset = dims[i].y0 - dims[i].goal;
    dims[i].u_prev = st.s * (acc_s1[i] * inv_sum + dims[i].start_offset);  // detail::input()
    dims[i].acc = acc_kept[i];
  }
  return DmpError::Ok;
}

void dmp_step(DmpState& st) {
  ++st.steps;
  const real s = phase_at(st);
  st.s = s;
  st.t = static_cast<real>(st.steps) * st.step_dt;
  real inv_sum;
  if (st.steps == 1 && st.prepared != nullptr) [[unlikely]] {
    inv_sum = first_sums(st);  // the start's cycle: the sums are known since init
  } else {
    detail::update_window(st, s);
    inv_sum = detail::accumulate(st, s);
  }
  // The two rows as columns (x's coefficients, z's, ...): x86 then updates x and z as one pair.
  const real cx[2] = {st.phi[0], st.phi[2]};
  const real cz[2] = {st.phi[1], st.phi[3]};
  const real c0[2] = {st.gamma0[0], st.gamma0[1]};
  const real c1[2] = {st.gamma1[0], st.gamma1[1]};
  for (std::uint8_t i = 0; i < st.dim_count; ++i) {
    DmpDim& dim = st.dims[i];
    const real u_new = detail::input(dim, s, inv_sum);
    const real u = dim.u_prev;
    const real xz[2] = {dim.x, dim.z};
    real next[2];
    for (int r = 0; r < 2; ++r) {
      next[r] = xz[r] + (cx[r] * xz[0] + cz[r] * xz[1] + c0[r] * u + c1[r] * u_new);
    }
    dim.x = next[0];
    dim.z = next[1];
    dim.y = dim.goal + dim.x;
    dim.u_prev = u_new;
  }
}

void dmp_read(const DmpState& st, const DmpOutput& out) {
  const real inv_tau2 = st.inv_tau * st.inv_tau;
  for (std::uint8_t i = 0; i < st.spec->pos_dims; ++i) {
    const DmpDim& dim = st.dims[i];
    if (out.position != nullptr) {
      out.position[i] = dim.y;
    }
    if (out.velocity != nullptr) {
      out.velocity[i] = dim.z * st.inv_tau;
    }
    if (out.acceleration != nullptr) {
      out.acceleration[i] = (st.k * (dim.u_prev - dim.x) - st.d * dim.z) * inv_tau2;
    }
  }
  if (st.spec->has_orientation) {
    detail::read_orientation(st, out);
  }
}

real dmp_exp_neg(real r) {
  return detail::exp_neg(r);
}

bool dmp_done(const DmpState& st) {
  return static_cast<real>(st.steps) * st.step_dt >= st.tau - real(1e-3) * st.step_dt;
}

}  // namespace btdmp::rt
