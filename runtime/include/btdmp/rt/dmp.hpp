// Discrete DMP integrator (docs/dmp.md formulation): position in any number of dimensions plus an
// optional unit-quaternion orientation on the log error to the goal, sharing one phase.
// The method (exact discrete transition of the linear part, first-order hold on the forcing term,
// bases evaluated only within reach of the phase) is documented in docs/dmp.md.
#pragma once

#include <cstdint>

#include "btdmp/rt/model.hpp"

namespace btdmp::rt {

// State of one integrated dimension: a position dimension, or one of the three components of the
// orientation log error e = 2 log(q_goal * conj(q)).
struct DmpDim {
  real y;             // position (or log-error component) = goal + x
  real x;             // y - goal: the integrated state (keeps float resolution near the goal)
  real z;             // scaled velocity tau * dy/dt
  real y0;            // value at start
  real goal;          // goal (0 for log-error components)
  real u_prev;        // input at the current sample, divided by K: f(s) - (g - y0) s
  real start_offset;  // y0 - goal
  real acc;           // scratch: sum_i w_i psi_i over the bases in reach (dmp_step only)
};

struct DmpConstants;

// Everything a DMP needs while it plays; dims points at caller-owned storage holding
// dmp_dim_count(spec) entries, which (like spec and params) must outlive the playing DMP.
struct DmpState {
  const DmpSpec* spec;
  const real* params;
  DmpDim* dims;
  std::uint8_t dim_count;
  real tau;        // effective tau = spec.tau * tau_scale
  real s;          // phase
  real t;          // time since start (s)
  real q_goal[4];  // w, x, y, z
  // Exact transition over one step for the linear part, shared by all dimensions, in increment
  // form (docs/dmp.md): [x, z] += (Phi - I) [x, z] + gamma0 u_k + gamma1 u_k+1 (u: DmpDim::u_prev).
  real step_dt;
  real phi[4];             // Phi - I, row-major: [[phi11 - 1, phi12], [phi21, phi22 - 1]]
  real gamma0[2];          // response to the input sample at the start of the step
  real gamma1[2];          // response to the input sample at the end of the step
  real s_decay;            // exp(-alpha * dt / tau)
  std::uint16_t basis_lo;  // first basis still within reach of the phase
  std::uint16_t basis_hi;  // one past the last basis within reach
  // Added by the integrator (read-only for callers).
  real phase_rate;               // alpha * dt / tau: s = exp(-phase_rate * steps) (closed form)
  real inv_tau;                  // 1 / tau
  real k;                        // spec.k
  real d;                        // 2 sqrt(K)
  const real* centres;           // spec's n_basis centres (params + basis_offset)
  const real* widths;            // spec's n_basis widths
  const real* weights;           // dim_count rows of n_basis weights
  std::uint32_t steps;           // steps taken since start; t = steps * step_dt
  bool full_scan;                // basis reach not monotone in the index: scan every basis (slower)
  const DmpConstants* prepared;  // the start's constants, if it had them: the first step's sums
};

// Gaussians with h (s - c)^2 more than this above the smallest one in reach are left out
// (relative weight < e^-20 = 2.1e-9). docs/dmp.md states the resulting error bound (measured
// 4.5e-9 m on the input for weights up to 0.75) and why 20 (the window grows as its sqrt).
inline constexpr real kDmpBasisCutoff = real(20);

// Number of DmpDim entries a DMP needs: its position dimensions plus 3 for orientation.
constexpr std::uint8_t dmp_dim_count(const DmpSpec& spec) {
  return static_cast<std::uint8_t>(spec.pos_dims + (spec.has_orientation ? 3 : 0));
}

// What dmp_start() computes that does not depend on the start state: the exact transition,
// the basis-reach check and the weighted basis sum at s = 1. dmp_prepare() fills it once (e.g.
// at init, for every DMP of a model) so that a start costs only its state-dependent part; a
// start with it is bit for bit the start without it.
struct DmpConstants {
  const DmpSpec* spec = nullptr;  // the DMP these hold for, with the tau_scale and dt below
  real tau_scale = 0;
  real dt = 0;
  real tau = 0, inv_tau = 0, d = 0;
  real phi[4] = {}, gamma0[2] = {}, gamma1[2] = {};
  real s_decay = 0, phase_rate = 0;
  bool full_scan = false;
  std::uint16_t basis_lo = 0, basis_hi = 0;  // the window at s = 1
  real inv_sum = 0;                          // 1 / sum of the bases at s = 1
  real acc[kMaxPosDims + 3] = {};            // sum_i w_i psi_i per dimension at s = 1
  // The same after the first step (dmp_step runs it in the start's cycle).
  std::uint16_t basis_lo1 = 0, basis_hi1 = 0;
  real inv_sum1 = 0;
  real acc1[kMaxPosDims + 3] = {};
  // The model's goal orientation normalised (so3::normalised), when goal_ready: a start without a
  // goal override takes it instead of normalising the goal again. Set by dmp_prepare() and
  // written by codegen; validate() checks that it is that normalisation bit for bit. A table
  // that leaves goal_ready false costs each start the normalisation.
  real q_goal[4] = {};
  bool goal_ready = false;
};

// The integration step of a control period in whole microseconds, as init() computes it; generated
// start constants (Model::dmp_constants) write their dt with it, so the two agree bit for bit.
constexpr real period_seconds(std::uint32_t period_us) {
  return static_cast<real>(period_us) * real(1e-6);
}

// Where a DMP starts: the current state, so that a switch mid-motion is smooth.
struct DmpStart {
  const real* position;          // spec.pos_dims values
  const real* velocity;          // spec.pos_dims values, dx/dt; null = at rest
  const real* quaternion;        // w, x, y, z; needed when spec.has_orientation
  const real* angular_velocity;  // 3 values (rad/s, world frame); null = at rest
  const real* goal_override;     // null = the model's goal; else pos_dims + 4 (w, x, y, z) values
  real tau_scale;                // 1 = as demonstrated, 2 = twice as slow
  // Optional: dmp_prepare()'s constants; used when they are for this spec, tau_scale and dt.
  const DmpConstants* prepared = nullptr;
};

// Reads the current output of a DMP.
struct DmpOutput {
  real* position;              // spec.pos_dims values
  real* velocity;              // spec.pos_dims values
  real* acceleration;          // spec.pos_dims values
  real* quaternion;            // 4 values (if has_orientation)
  real* angular_velocity;      // 3 values (if has_orientation)
  real* angular_acceleration;  // 3 values (if has_orientation)
};

// TooManyDims: dim_capacity < dmp_dim_count(spec) (or more than 255 dims). BadStart: a null
// pointer that the spec needs, a zero or non-finite quaternion, tau_scale not > 0. BadStep: dt not
// > 0 or not finite.
enum class DmpError : std::uint8_t { Ok = 0, TooManyDims, BadStart, BadStep };

constexpr const char* to_string(DmpError error) {
  switch (error) {
    case DmpError::Ok:
      return "ok";
    case DmpError::TooManyDims:
      return "more dimensions than the state holds";
    case DmpError::BadStart:
      return "bad start: a missing pose, a zero or non-finite quaternion, or a constant not > 0";
    case DmpError::BadStep:
      return "bad step: dt not > 0 or not finite";
  }
  return "unknown DMP error";
}

// Starts `spec` (parameters in `params`) from `start`; precomputes the step transition for dt.
DmpError dmp_start(DmpState& state, DmpDim* dims, std::uint8_t dim_capacity, const DmpSpec& spec,
                   const real* params, const DmpStart& start, real dt);

// Fills `out` for `spec` started with `tau_scale` and stepped by `dt`; `scratch` (dim_capacity
// entries, at least dmp_dim_count(spec) and at most kMaxPosDims + 3 used) holds the basis sums
// meanwhile. Errors as dmp_start's. O(n_basis).
DmpError dmp_prepare(DmpConstants& out, const DmpSpec& spec, const real* params, real tau_scale,
                     real dt, DmpDim* scratch, std::uint8_t dim_capacity);

// Advances one step of the dt given to dmp_start. Bounded work: O(dims x bases within reach).
void dmp_step(DmpState& state);

// Writes the current sample; any null pointer in `out` is skipped. The quaternion is continuous
// with the start quaternion (same sign) and the angular velocity/acceleration are the exact
// derivatives of the quaternion trajectory, world frame.
void dmp_read(const DmpState& state, const DmpOutput& out);

// True once the demonstrated duration (tau, scaled) has elapsed: steps * dt >= tau, with a
// tolerance of 1e-3 step so that a tau that is a multiple of dt ends on that step.
bool dmp_done(const DmpState& state);

// Largest number of bases dmp_step evaluates in one step for this spec, over the whole phase
// range (0, 1]: its cost is about linear in it (docs/dmp.md, §Cost). Geometric layouts with
// h_i = 1 / (c_i+1 - c_i)^2 keep it near 10 while alpha / (N - 1) < 0.25; wider Gaussians that
// still reach s = 0 within the cutoff all stay in the window, up to n_basis. O(n_basis).
std::uint16_t dmp_window_bound(const DmpSpec& spec, const real* params);

// e^-r for 0 <= r <= 40, the table-based exponential dmp_step evaluates the bases and the phase
// with (relative error 3.9e-14 in double, 1.4 ulp in float). Exposed for its test.
real dmp_exp_neg(real r);

}  // namespace btdmp::rt
