// The orientation DMP (see docs/dmp.md, §Orientation): three DMP dims integrate the log error
// e = 2 log(q_goal (x) conj(q)); the maps here take the start pose to e, de/dt and e, de/dt,
// d2e/dt2 back to the quaternion, angular velocity and angular acceleration. The quaternion
// helpers are the runtime's (btdmp/rt/so3.hpp).
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "btdmp/rt/so3.hpp"
#include "dmp_internal.hpp"
#include "vec.hpp"

namespace btdmp::rt::detail {
namespace {

// Functions of theta = |e| that the exponential map and the right Jacobian need (see §Orientation):
//   J_r(e) x = (sin t / t) x - a (e x x) + b (e . x) e,  a = (1 - cos t) / t^2, b = (t - sin t) /
//   t^3,
// with a_t = a'(t) / t and b_t = b'(t) / t for its time derivative (theta_rates: only the angular
// acceleration needs them), and cos(t/2), sin(t/2) / t for exp(-e/2). Below t = 1 the cancelling
// ones come from Taylor series in t^2 (kTerms below), above it from sin(t/2) / t and cos(t/2)
// (so3::detail::half_angle: polynomials up to t = 3.5, libm beyond).
struct ThetaFunctions {
  real cos_half;
  real sin_half_over;
  real sinc;  // sin t / t
  real a;
  real b;
  real inv2;  // 1 / t^2 (t >= 1 only)
};

using so3::detail::poly;

// The first M terms of a Horner polynomial (float needs fewer of the Taylor series' terms).
template <std::size_t M, std::size_t K = 0, std::size_t N>
real poly_first(const std::array<real, N>& coef, real x) {
  static_assert(M <= N, "more terms than coefficients");
  if constexpr (K + 1 == M) {
    return coef[K];
  } else {
    return coef[K] + x * poly_first<M, K + 1>(coef, x);
  }
}

// Taylor terms of the t < 1 branch: 8 in double (first omitted term < 2e-16 relative), 5 in
// float (truncation at most 1.8e-9 relative, against float's 6e-8 ulp; computed over t^2 < 1).
constexpr std::size_t kTerms = sizeof(real) == sizeof(float) ? 5 : 8;

// The coefficients, k = 0..7, from their formulas. Every denominator is an integer exact in
// double (its odd part is below 2^53), so each is one correctly rounded division, as the
// written-out literal 1.0 / d would be, then rounded to real.
constexpr double factorial(int n) {
  double f = 1;
  for (int i = 2; i <= n; ++i) f *= i;
  return f;
}
constexpr double alternating(int k) {
  return k % 2 == 0 ? 1.0 : -1.0;
}
template <typename Term>
constexpr std::array<real, 8> series(Term term) {
  std::array<real, 8> c{};
  for (int k = 0; k < 8; ++k) c[static_cast<std::size_t>(k)] = static_cast<real>(term(k));
  return c;
}
// sin(t/2)/t = sum_k (-1)^k t^2k / (2^(2k+1) (2k+1)!)
constexpr auto kSinHalfOver = series([](int k) {
  return alternating(k) /
         (static_cast<double>(std::uint64_t{1} << (2 * k + 1)) * factorial(2 * k + 1));
});
// b = sum_k (-1)^k t^2k / (2k+3)!
constexpr auto kB = series([](int k) { return alternating(k) / factorial(2 * k + 3); });
// a_t = sum_{k>=1} (-1)^k 2k t^(2k-2) / (2k+2)!, b_t likewise with (2k+3)! (index k - 1 here).
constexpr auto kAt =
    series([](int k) { return -alternating(k) * (2.0 * (k + 1)) / factorial(2 * k + 4); });
constexpr auto kBt =
    series([](int k) { return -alternating(k) * (2.0 * (k + 1)) / factorial(2 * k + 5); });
static_assert(kSinHalfOver[1] == real(-1.0 / 48) && kB[7] == real(-1.0 / 355687428096000.0) &&
                  kAt[0] == real(-2.0 / 24) && kBt[7] == real(16.0 / 121645100408832000.0),
              "the series' coefficients as written out");

ThetaFunctions theta_functions(real theta2) {
  ThetaFunctions f{};
  if (theta2 < kOne) {
    f.sin_half_over = poly_first<kTerms>(kSinHalfOver, theta2);
    const real sin_half2 = theta2 * f.sin_half_over * f.sin_half_over;
    f.cos_half = std::sqrt(kOne - sin_half2);  // >= cos(1/2): no loss of precision
    f.sinc = real(2) * f.sin_half_over * f.cos_half;
    f.a = real(2) * f.sin_half_over * f.sin_half_over;
    f.b = poly_first<kTerms>(kB, theta2);
    return f;
  }
  so3::detail::half_angle(theta2, f.sin_half_over, f.cos_half);
  f.inv2 = kOne / theta2;
  f.sinc = real(2) * f.sin_half_over * f.cos_half;
  f.a = real(2) * f.sin_half_over * f.sin_half_over;
  f.b = (kOne - f.sinc) * f.inv2;
  return f;
}

// a_t and b_t of theta_functions(theta2) = f.
void theta_rates(const ThetaFunctions& f, real theta2, real& a_t, real& b_t) {
  if (theta2 < kOne) {
    a_t = poly_first<kTerms>(kAt, theta2);
    b_t = poly_first<kTerms>(kBt, theta2);
    return;
  }
  a_t = (f.sinc - real(2) * f.a) * f.inv2;
  b_t = (f.a - real(3) * f.b) * f.inv2;
}

// de/dt = -J_r(e)^-1 omega, J_r^-1 = I + [e]x / 2 + c [e]x^2, c = 1/t^2 - cot(t/2) / (2 t)
// = (2 sin(t/2)/t - cos(t/2)) / (2 t^2 sin(t/2)/t).
void omega_to_edot(const real e[3], const real omega[3], real edot[3]) {
  const real theta2 = dot3(e, e);
  real c = 0;
  if (theta2 < real(0.01)) {
    c = real(1.0 / 12) +
        theta2 * (real(1.0 / 720) + theta2 * (real(1.0 / 30240) + theta2 * real(1.0 / 1209600)));
  } else {
    real sho = 0;
    real ch = 0;
    so3::detail::half_angle(theta2, sho, ch);
    c = (real(2) * sho - ch) / (real(2) * sho * theta2);
  }
  real ex_w[3];
  real ex_ex_w[3];
  cross(e, omega, ex_w);
  cross(e, ex_w, ex_ex_w);
  for (int i = 0; i < 3; ++i) {
    edot[i] = -(omega[i] + kHalf * ex_w[i] + c * ex_ex_w[i]);
  }
}

}  // namespace

[[gnu::noinline]] bool unit_quaternion(const real* q, real* out) {
  return so3::normalised(q, out);
}

// Orientation dims: e0 = 2 log(q_goal conj(q0)) the short way, de0/dt from omega0.
// Flattened like read_orientation: the log error (and its product) inline; left to itself g++
// calls log_error out of line (O1's switch 4418 -> 4359 instructions, M4 -8 B).
[[gnu::flatten]] DmpError start_orientation(DmpState& st, const DmpSpec& spec, const real* goal_q,
                                            bool prepared, const DmpStart& start) {
  real q0[4];
  if (!unit_quaternion(start.quaternion, q0)) {
    return DmpError::BadStart;
  }
  if (prepared && start.goal_override == nullptr && start.prepared->goal_ready) {
    for (int i = 0; i < 4; ++i) st.q_goal[i] = start.prepared->q_goal[i];
  } else if (!unit_quaternion(goal_q, st.q_goal)) {
    return DmpError::BadStart;
  }
  real e0[3];
  if (so3::log_error(st.q_goal, q0, e0)) {
    // Use the goal of the same sign as q0: short way, output continuous with q0.
    for (int i = 0; i < 4; ++i) {
      st.q_goal[i] = -st.q_goal[i];
    }
  }
  real edot0[3] = {0, 0, 0};
  if (start.angular_velocity != nullptr) {
    omega_to_edot(e0, start.angular_velocity, edot0);
  }
  for (int i = 0; i < 3; ++i) {
    DmpDim& dim = st.dims[spec.pos_dims + i];
    dim.y = dim.y0 = dim.x = e0[i];
    dim.z = st.tau * edot0[i];
    dim.goal = 0;
  }
  return DmpError::Ok;
}

namespace {

// e and de/dt of the orientation dims. Unrolled: as a loop, g++ -O2 stores them to the stack and
// loads them back.
void orientation_state(const DmpState& st, real e[3], real ed[3]) {
  const DmpDim* dim = st.dims + st.spec->pos_dims;
  const real inv_tau = st.inv_tau;
  e[0] = dim[0].y;
  e[1] = dim[1].y;
  e[2] = dim[2].y;
  ed[0] = dim[0].z * inv_tau;
  ed[1] = dim[1].z * inv_tau;
  ed[2] = dim[2].z * inv_tau;
}

// d2e/dt2 of the orientation dims (only the angular acceleration needs it).
void orientation_acceleration(const DmpState& st, real edd[3]) {
  const real inv_tau2 = st.inv_tau * st.inv_tau;
  for (int i = 0; i < 3; ++i) {
    const DmpDim& dim = st.dims[st.spec->pos_dims + i];
    edd[i] = (st.k * (dim.u_prev - dim.x) - st.d * dim.z) * inv_tau2;
  }
}

}  // namespace

// Flattened: so3::mul inline, so that e, e' and the theta functions stay in registers across the
// product instead of being spilled around a call (read_orientation + mul 284 -> 259 instructions
// a cycle on x86, +28 B of M4 flash). half_angle and log_scale stay out of line (noinline).
[[gnu::flatten]] void read_orientation(const DmpState& st, const DmpOutput& out) {
  real e[3];
  real ed[3];
  orientation_state(st, e, ed);
  const real theta2 = dot3(e, e);
  const ThetaFunctions f = theta_functions(theta2);
  if (out.quaternion != nullptr) {
    // q = exp(-e/2) q_goal
    const real exp_err[4] = {f.cos_half, -f.sin_half_over * e[0], -f.sin_half_over * e[1],
                             -f.sin_half_over * e[2]};
    so3::mul(exp_err, st.q_goal, out.quaternion);
  }
  if (out.angular_velocity == nullptr && out.angular_acceleration == nullptr) {
    return;
  }
  real c1[3];
  cross(e, ed, c1);  // e x e'
  const real ee = dot3(e, ed);
  if (out.angular_velocity != nullptr) {
    // omega = -J_r(e) e'
    const real be = f.b * ee;
    for (int i = 0; i < 3; ++i) {
      out.angular_velocity[i] = -(f.sinc * ed[i] - f.a * c1[i] + be * e[i]);
    }
  }
  if (out.angular_acceleration != nullptr) {
    // domega/dt = -(J_r e'' + (dJ_r/dt) e'); expanding e x (e x v) = e (e.v) - t^2 v gives
    // (dJ_r/dt) e' = -a_t (e.e') (e x e') + (b_t (e.e')^2 + b |e'|^2) e - (a - 2b) (e.e') e'.
    real edd[3];
    orientation_acceleration(st, edd);
    real a_t = 0;
    real b_t = 0;
    theta_rates(f, theta2, a_t, b_t);
    real d1[3];
    cross(e, edd, d1);  // e x e''
    const real ce = f.b * dot3(e, edd) + b_t * ee * ee + f.b * dot3(ed, ed);
    const real cc1 = a_t * ee;
    const real ced = (f.a - real(2) * f.b) * ee;
    for (int i = 0; i < 3; ++i) {
      out.angular_acceleration[i] =
          -(f.sinc * edd[i] - f.a * d1[i] - cc1 * c1[i] + ce * e[i] - ced * ed[i]);
    }
  }
}

}  // namespace btdmp::rt::detail
