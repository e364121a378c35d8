// DMP integrator. The derivation of every formula below is in docs/dmp.md; the comments name its
// sections ("see §...").
#include "btdmp/rt/dmp.hpp"

#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

namespace btdmp::rt {
namespace {

constexpr real kOne = real(1);
constexpr real kHalf = real(0.5);

// ---------------------------------------------------------------------------------------------
// Discretisation coefficients (see §Discretisation).

// m_n(y) = integral_0^1 t^n e^(-y t) dt for n = 0, 1, 2. A power series near y = 0 (where the
// closed form cancels), the closed form by upward recurrence elsewhere (amplification n/|y| < 2).
void kernel_moments(real y, real m[3]) {
  if (std::fabs(y) <= kOne) {
    // sum_j (-y)^j / (j! (n + 1 + j)): at most 22 terms (< 1/22! = 9e-22), fewer for small |y|.
    static constexpr real kInv[] = {real(1.0 / 1),  real(1.0 / 2),  real(1.0 / 3),  real(1.0 / 4),
                                    real(1.0 / 5),  real(1.0 / 6),  real(1.0 / 7),  real(1.0 / 8),
                                    real(1.0 / 9),  real(1.0 / 10), real(1.0 / 11), real(1.0 / 12),
                                    real(1.0 / 13), real(1.0 / 14), real(1.0 / 15), real(1.0 / 16),
                                    real(1.0 / 17), real(1.0 / 18), real(1.0 / 19), real(1.0 / 20),
                                    real(1.0 / 21), real(1.0 / 22), real(1.0 / 23), real(1.0 / 24)};
    m[0] = m[1] = m[2] = 0;
    real term = kOne;  // (-y)^j / j!
    for (int j = 0; j < 22 && std::fabs(term) > std::numeric_limits<real>::epsilon() * real(1e-3);
         ++j) {
      m[0] += term * kInv[j];
      m[1] += term * kInv[j + 1];
      m[2] += term * kInv[j + 2];
      term *= -y * kInv[j];
    }
    return;
  }
  const real e = std::exp(-y);
  m[0] = (kOne - e) / y;
  m[1] = (m[0] - e) / y;
  m[2] = (real(2) * m[1] - e) / y;
}

// Exact transition of [x = y - g, z] over h = dt / tau (scaled time) for x'' + D x' + K x = K u,
// with the input u(r) = s_k e^(-alpha r) (v_k + (v_k+1 - v_k) r / h), exact in its phase factor and
// linear in v = m - (g - y0) (see §Discretisation). Stored in increment form; gamma0 and gamma1
// multiply the input samples u_k = s_k v_k and u_k+1.
void compute_transition(DmpState& st, real alpha, real dt) {
  const real h = dt * st.inv_tau;
  const real omega = std::sqrt(st.k);
  const real eta = omega * h;
  real me[3];
  kernel_moments(eta, me);
  const real ee = std::exp(-eta);
  st.phi[0] = -eta * eta * me[1];       // e^-eta (1 + eta) - 1
  st.phi[1] = h * ee;                   // e^-eta h
  st.phi[2] = -st.k * h * ee;           // -K h e^-eta
  st.phi[3] = -eta * me[0] - eta * ee;  // e^-eta (1 - eta) - 1

  real m[3];  // moments at (omega - alpha) h
  kernel_moments((omega - alpha) * h, m);
  st.phase_rate = alpha * h;
  st.s_decay = std::exp(-st.phase_rate);
  const real kh = st.k * h;
  st.gamma0[0] = kh * st.s_decay * h * m[2];
  st.gamma0[1] = kh * st.s_decay * (m[1] - eta * m[2]);
  st.gamma1[0] = kh * h * (m[1] - m[2]);
  st.gamma1[1] = kh * (m[0] - m[1] - eta * (m[1] - m[2]));
}

// ---------------------------------------------------------------------------------------------
// e^-r on the bounded range the bases need (see §Bases / Exponential): r = k ln2/64 + f with |f| <=
// ln2/128, e^-r = 2^-(k/64) e^-f, 2^-(k/64) = 2^-(k>>6) * table[k & 63], e^-f by a short Taylor
// polynomial. Inline and branch-free; std::exp costs ~49 instructions a call, this ~25.

constexpr bool kFloat = sizeof(real) == sizeof(float);
// 2^(-j/64), j = 0..63, correctly rounded to double (mpmath, 200 bits).
constexpr real kExp2Table[64] = {
    real(0x1.0000000000000p+0), real(0x1.fa7c1819e90d8p-1), real(0x1.f50765b6e4540p-1),
    real(0x1.efa1bee615a27p-1), real(0x1.ea4afa2a490dap-1), real(0x1.e502ee78b3ff6p-1),
    real(0x1.dfc97337b9b5fp-1), real(0x1.da9e603db3285p-1), real(0x1.d5818dcfba487p-1),
    real(0x1.d072d4a07897cp-1), real(0x1.cb720dcef9069p-1), real(0x1.c67f12e57d14bp-1),
    real(0x1.c199bdd85529cp-1), real(0x1.bcc1e904bc1d2p-1), real(0x1.b7f76f2fb5e47p-1),
    real(0x1.b33a2b84f15fbp-1), real(0x1.ae89f995ad3adp-1), real(0x1.a9e6b5579fdbfp-1),
    real(0x1.a5503b23e255dp-1), real(0x1.a0c667b5de565p-1), real(0x1.9c49182a3f090p-1),
    real(0x1.97d829fde4e50p-1), real(0x1.93737b0cdc5e5p-1), real(0x1.8f1ae99157736p-1),
    real(0x1.8ace5422aa0dbp-1), real(0x1.868d99b4492edp-1), real(0x1.82589994cce13p-1),
    real(0x1.7e2f336cf4e62p-1), real(0x1.7a11473eb0187p-1), real(0x1.75feb564267c9p-1),
    real(0x1.71f75e8ec5f74p-1), real(0x1.6dfb23c651a2fp-1), real(0x1.6a09e667f3bcdp-1),
    real(0x1.6623882552225p-1), real(0x1.6247eb03a5585p-1), real(0x1.5e76f15ad2148p-1),
    real(0x1.5ab07dd485429p-1), real(0x1.56f4736b527dap-1), real(0x1.5342b569d4f82p-1),
    real(0x1.4f9b2769d2ca7p-1), real(0x1.4bfdad5362a27p-1), real(0x1.486a2b5c13cd0p-1),
    real(0x1.44e086061892dp-1), real(0x1.4160a21f72e2ap-1), real(0x1.3dea64c123422p-1),
    real(0x1.3a7db34e59ff7p-1), real(0x1.371a7373aa9cbp-1), real(0x1.33c08b26416ffp-1),
    real(0x1.306fe0a31b715p-1), real(0x1.2d285a6e4030bp-1), real(0x1.29e9df51fdee1p-1),
    real(0x1.26b4565e27cddp-1), real(0x1.2387a6e756238p-1), real(0x1.2063b88628cd6p-1),
    real(0x1.1d4873168b9aap-1), real(0x1.1a35beb6fcb75p-1), real(0x1.172b83c7d517bp-1),
    real(0x1.1429aaea92de0p-1), real(0x1.11301d0125b51p-1), real(0x1.0e3ec32d3d1a2p-1),
    real(0x1.0b5586cf9890fp-1), real(0x1.0874518759bc8p-1), real(0x1.059b0d3158574p-1),
    real(0x1.02c9a3e778061p-1),
};
constexpr real kInvStep = real(0x1.71547652b82fep+6);  // 64 / ln 2
// ln2/64 split so that k * kStepHi is exact for k < 4096 (Cody-Waite).
constexpr real kStepHi = kFloat ? real(0x1.62ep-7) : real(0x1.62e42fefa4000p-7);
constexpr real kStepLo = kFloat ? real(0x1.0bfbe8e7bcd5ep-21) : real(-0x1.8432a1b0e2634p-49);

// e^-r for 0 <= r <= kExpNegMax. Relative error: the Taylor truncation |f|^5/120 < 4e-14 (double;
// 1000 times below the basis cutoff), |f|^4/24 < 4e-11 (float), plus ~3 roundings.
constexpr real kExpNegMax = real(40);
static_assert(kExpNegMax * kInvStep < real(4000), "exp_neg's split needs k < 4096");
static_assert(kDmpBasisCutoff <= kExpNegMax, "the bases need exp_neg up to the cutoff");

using Bits = std::conditional_t<kFloat, std::uint32_t, std::uint64_t>;
constexpr int kMantissaBits = kFloat ? 23 : 52;
// Adding 1.5 * 2^mantissa rounds to an integer held in the low mantissa bits.
constexpr real kRoundMagic = kFloat ? real(0x1.8p23) : real(0x1.8p52);

inline real exp_neg(real r) {
  const real t = r * kInvStep + kRoundMagic;
  const real kr = t - kRoundMagic;  // k = round(r * 64 / ln2)
  const Bits k = std::bit_cast<Bits>(t);
  const real g = (kr * kStepHi - r) + kr * kStepLo;  // -f, |f| <= ln2/128
  real p = 0;                                        // e^g
  if constexpr (kFloat) {
    p = kOne + g * (kOne + g * (kHalf + g * real(1.0 / 6)));
  } else {
    p = kOne + g * (kOne + g * (kHalf + g * (real(1.0 / 6) + g * real(1.0 / 24))));
  }
  // 2^-(k/64) = table[k & 63] * 2^-(k >> 6): subtract from the table entry's exponent field.
  const Bits scaled = std::bit_cast<Bits>(kExp2Table[k & 63u]) - ((k >> 6) << kMantissaBits);
  return p * std::bit_cast<real>(scaled);
}

// ---------------------------------------------------------------------------------------------
// Basis window (see §Bases: truncation and the window). A basis is in reach when
// h (s - c)^2 <= kDmpBasisCutoff.

bool reached(real s, real c, real h) {
  const real d = s - c;
  return s <= c || h * d * d <= kDmpBasisCutoff;
}

// Left for good: the phase is below the centre and out of reach (s only decreases).
bool left_behind(real s, real c, real h) {
  const real d = c - s;
  return s < c && h * d * d > kDmpBasisCutoff;
}

// Bases enter in index order iff their upper reach c_i + sqrt(B / h_i) is non-increasing.
bool reach_monotone(const real* c, const real* h, std::uint16_t n) {
  real prev = c[0] + std::sqrt(kDmpBasisCutoff / h[0]);
  for (std::uint16_t i = 1; i < n; ++i) {
    const real upper = c[i] + std::sqrt(kDmpBasisCutoff / h[i]);
    if (upper > prev) {
      return false;
    }
    prev = upper;
  }
  return true;
}

// Moves [basis_lo, basis_hi) with the phase. Keeps at least one basis so the average is defined.
void update_window(DmpState& st, real s) {
  const std::uint16_t n = st.spec->n_basis;
  std::uint16_t hi = st.basis_hi;
  while (hi < n && reached(s, st.centres[hi], st.widths[hi])) {
    ++hi;
  }
  if (hi == 0) {
    hi = 1;
  }
  std::uint16_t lo = st.basis_lo;
  while (lo + 1 < hi && left_behind(s, st.centres[lo], st.widths[lo])) {
    ++lo;
  }
  st.basis_lo = lo;
  st.basis_hi = hi;
}

real basis_q(real s, real c, real h) {
  const real d = s - c;
  return h * d * d;
}

// dims[d].acc (+)= sum_j w_d[j] psi[j] for every dimension; three dimensions share each psi load.
template <bool kAdd>
void dots(DmpDim* dims, std::uint8_t dim_count, const real* w, std::uint32_t stride,
          const real* psi, std::uint32_t count) {
  std::uint8_t d = 0;
  for (; d + 3 <= dim_count; d = static_cast<std::uint8_t>(d + 3), w += std::size_t{3} * stride) {
    const real* w1 = w + stride;
    const real* w2 = w1 + stride;
    real a0 = 0;
    real a1 = 0;
    real a2 = 0;
    for (std::uint32_t j = 0; j < count; ++j) {
      const real p = psi[j];
      a0 += w[j] * p;
      a1 += w1[j] * p;
      a2 += w2[j] * p;
    }
    dims[d].acc = kAdd ? dims[d].acc + a0 : a0;
    dims[d + 1].acc = kAdd ? dims[d + 1].acc + a1 : a1;
    dims[d + 2].acc = kAdd ? dims[d + 2].acc + a2 : a2;
  }
  for (; d < dim_count; ++d, w += stride) {
    real a = 0;
    for (std::uint32_t j = 0; j < count; ++j) {
      a += w[j] * psi[j];
    }
    dims[d].acc = kAdd ? dims[d].acc + a : a;
  }
}

// Replaces the squared distances q in buf[0..count) by psi~ = exp(q_min - q), zero beyond the
// cutoff; returns their sum.
real relative_gaussians(real* buf, std::uint32_t count, real q_min) {
  real sum = 0;
  for (std::uint32_t j = 0; j < count; ++j) {
    const real rel = buf[j] - q_min;
    const real e = exp_neg(rel < kDmpBasisCutoff ? rel : kDmpBasisCutoff);
    buf[j] = rel <= kDmpBasisCutoff ? e : real(0);
    sum += buf[j];
  }
  return sum;
}

// Sets dims[d].acc = sum_i w_di psi~_i over the window and returns 1 / sum_i psi~_i, where
// psi~_i = exp(q_min - q_i), q_i = h_i (s - c_i)^2: each Gaussian relative to the largest one in
// reach, so the ratio never underflows and the sum is >= 1. Bases with q_i - q_min > cutoff count
// as zero. A window longer than one chunk (wide layouts, see dmp_window_bound) is handled chunk by
// chunk, recomputing q.
real accumulate(DmpState& st, real s) {
  constexpr std::uint32_t kChunk = 32;
  const std::uint32_t lo = st.basis_lo;
  const std::uint32_t count = static_cast<std::uint32_t>(st.basis_hi) - lo;
  const real* c = st.centres + lo;
  const real* h = st.widths + lo;
  const real* w = st.weights + lo;
  const std::uint32_t n = st.spec->n_basis;
  real buf[kChunk];
  real q_min = basis_q(s, c[0], h[0]);
  if (count <= kChunk) {
    for (std::uint32_t j = 0; j < count; ++j) {
      buf[j] = basis_q(s, c[j], h[j]);
      q_min = buf[j] < q_min ? buf[j] : q_min;
    }
    const real sum = relative_gaussians(buf, count, q_min);
    dots<false>(st.dims, st.dim_count, w, n, buf, count);
    return kOne / sum;
  }
  for (std::uint8_t d = 0; d < st.dim_count; ++d) {
    st.dims[d].acc = 0;
  }
  for (std::uint32_t j = 1; j < count; ++j) {
    const real q = basis_q(s, c[j], h[j]);
    q_min = q < q_min ? q : q_min;
  }
  real sum = 0;
  for (std::uint32_t first = 0; first < count; first += kChunk) {
    const std::uint32_t m = count - first < kChunk ? count - first : kChunk;
    for (std::uint32_t j = 0; j < m; ++j) {
      buf[j] = basis_q(s, c[first + j], h[first + j]);
    }
    sum += relative_gaussians(buf, m, q_min);
    dots<true>(st.dims, st.dim_count, w + first, n, buf, m);
  }
  return kOne / sum;
}

// Input samples u = f(s) - (g - y0) s of every dimension at phase s (after accumulate).
real input(const DmpDim& dim, real s, real inv_sum) {
  return s * (dim.acc * inv_sum + dim.start_offset);
}

// ---------------------------------------------------------------------------------------------
// Quaternions (w, x, y, z) and the orientation maps (see §Orientation).

void quat_mul(const real a[4], const real b[4], real out[4]) {
  out[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
  out[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  out[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
  out[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
}

// Normalises q into out; false for a zero or non-finite quaternion.
bool quat_normalised(const real q[4], real out[4]) {
  const real norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!std::isfinite(norm) || !(norm > 0)) {
    return false;
  }
  const real inv = kOne / norm;
  for (int i = 0; i < 4; ++i) {
    out[i] = q[i] * inv;
  }
  return true;
}

void cross(const real a[3], const real b[3], real out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

real dot3(const real a[3], const real b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// Functions of theta = |e| that the exponential map and the right Jacobian need (see §Orientation):
//   J_r(e) x = (sin t / t) x - a (e x x) + b (e . x) e,  a = (1 - cos t) / t^2, b = (t - sin t) /
//   t^3,
// with a_t = a'(t) / t and b_t = b'(t) / t for its time derivative, and cos(t/2), sin(t/2) / t for
// exp(-e/2). Below t = 1 the cancelling ones come from Taylor series in t^2 (first omitted term
// < 2e-16 relative), above it from sin/cos of t/2.
struct ThetaFunctions {
  real cos_half;
  real sin_half_over;
  real sinc;  // sin t / t
  real a;
  real b;
  real a_t;
  real b_t;
};

// Horner evaluation of sum_k coef[k] x^k, unrolled at compile time (-O2 keeps loops rolled).
template <std::size_t K, std::size_t N>
real horner(const real (&coef)[N], real x) {
  if constexpr (K + 1 == N) {
    return coef[K];
  } else {
    return coef[K] + x * horner<K + 1>(coef, x);
  }
}

template <std::size_t N>
real poly(const real (&coef)[N], real x) {
  return horner<0>(coef, x);
}

ThetaFunctions theta_functions(real theta2) {
  ThetaFunctions f{};
  if (theta2 < kOne) {
    // sin(t/2)/t = sum_k (-1)^k t^2k / (2^(2k+1) (2k+1)!)
    static constexpr real kSinHalfOver[] = {real(1.0 / 2),
                                            real(-1.0 / 48),
                                            real(1.0 / 3840),
                                            real(-1.0 / 645120),
                                            real(1.0 / 185794560),
                                            real(-1.0 / 81749606400.0),
                                            real(1.0 / 51011754393600.0),
                                            real(-1.0 / 42849873690624000.0)};
    // b = sum_k (-1)^k t^2k / (2k+3)!
    static constexpr real kB[] = {real(1.0 / 6),
                                  real(-1.0 / 120),
                                  real(1.0 / 5040),
                                  real(-1.0 / 362880),
                                  real(1.0 / 39916800),
                                  real(-1.0 / 6227020800.0),
                                  real(1.0 / 1307674368000.0),
                                  real(-1.0 / 355687428096000.0)};
    // a_t = sum_{k>=1} (-1)^k 2k t^(2k-2) / (2k+2)!, b_t likewise with (2k+3)!.
    static constexpr real kAt[] = {real(-2.0 / 24),
                                   real(4.0 / 720),
                                   real(-6.0 / 40320),
                                   real(8.0 / 3628800),
                                   real(-10.0 / 479001600),
                                   real(12.0 / 87178291200.0),
                                   real(-14.0 / 20922789888000.0),
                                   real(16.0 / 6402373705728000.0)};
    static constexpr real kBt[] = {real(-2.0 / 120),
                                   real(4.0 / 5040),
                                   real(-6.0 / 362880),
                                   real(8.0 / 39916800),
                                   real(-10.0 / 6227020800.0),
                                   real(12.0 / 1307674368000.0),
                                   real(-14.0 / 355687428096000.0),
                                   real(16.0 / 121645100408832000.0)};
    f.sin_half_over = poly(kSinHalfOver, theta2);
    const real sin_half2 = theta2 * f.sin_half_over * f.sin_half_over;
    f.cos_half = std::sqrt(kOne - sin_half2);  // >= cos(1/2): no loss of precision
    f.sinc = real(2) * f.sin_half_over * f.cos_half;
    f.a = real(2) * f.sin_half_over * f.sin_half_over;
    f.b = poly(kB, theta2);
    f.a_t = poly(kAt, theta2);
    f.b_t = poly(kBt, theta2);
    return f;
  }
  const real theta = std::sqrt(theta2);
  const real inv = kOne / theta;
  const real inv2 = inv * inv;
  const real sh = std::sin(kHalf * theta);
  const real ch = std::cos(kHalf * theta);
  f.cos_half = ch;
  f.sin_half_over = sh * inv;
  f.sinc = real(2) * sh * ch * inv;
  f.a = real(2) * f.sin_half_over * f.sin_half_over;
  f.b = (kOne - f.sinc) * inv2;
  f.a_t = (f.sinc - real(2) * f.a) * inv2;
  f.b_t = (f.a - real(3) * f.b) * inv2;
  return f;
}

// e = 2 log(q) for a unit quaternion q with w >= 0: the rotation vector of q.
void quat_log2(const real q[4], real e[3]) {
  const real n = std::sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  // atan2(n, w) / n is accurate for any n > 0; at n = 0 its limit is 1 / w.
  const real ratio = n > real(0) ? std::atan2(n, q[0]) / n : kOne / q[0];
  for (int i = 0; i < 3; ++i) {
    e[i] = real(2) * ratio * q[i + 1];
  }
}

// de/dt = -J_r(e)^-1 omega, J_r^-1 = I + [e]x / 2 + c [e]x^2, c = 1/t^2 - cot(t/2) / (2 t).
void omega_to_edot(const real e[3], const real omega[3], real edot[3]) {
  const real theta2 = dot3(e, e);
  real c = 0;
  if (theta2 < real(0.01)) {
    c = real(1.0 / 12) +
        theta2 * (real(1.0 / 720) + theta2 * (real(1.0 / 30240) + theta2 * real(1.0 / 1209600)));
  } else {
    const real theta = std::sqrt(theta2);
    c = kOne / theta2 - std::cos(kHalf * theta) / (real(2) * theta * std::sin(kHalf * theta));
  }
  real ex_w[3];
  real ex_ex_w[3];
  cross(e, omega, ex_w);
  cross(e, ex_w, ex_ex_w);
  for (int i = 0; i < 3; ++i) {
    edot[i] = -(omega[i] + kHalf * ex_w[i] + c * ex_ex_w[i]);
  }
}

// ---------------------------------------------------------------------------------------------
// Start.

bool finite_positive(real v) {
  return std::isfinite(v) && v > 0;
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

// Orientation dims: e0 = 2 log(q_goal conj(q0)) the short way, de0/dt from omega0.
DmpError start_orientation(DmpState& st, const DmpSpec& spec, const real* goal_q,
                           const DmpStart& start) {
  real q0[4];
  if (!quat_normalised(start.quaternion, q0) || !quat_normalised(goal_q, st.q_goal)) {
    return DmpError::BadStart;
  }
  const real q0_conj[4] = {q0[0], -q0[1], -q0[2], -q0[3]};
  real err[4];
  quat_mul(st.q_goal, q0_conj, err);
  if (err[0] < 0) {  // Use the goal of the same sign as q0: short way, output continuous with q0.
    for (int i = 0; i < 4; ++i) {
      st.q_goal[i] = -st.q_goal[i];
      err[i] = -err[i];
    }
  }
  real e0[3];
  quat_log2(err, e0);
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

}  // namespace

DmpError dmp_start(DmpState& st, DmpDim* dims, std::uint8_t dim_capacity, const DmpSpec& spec,
                   const real* params, const DmpStart& start, real dt) {
  if (const DmpError e = check_start(spec, params, start, dt, dims, dim_capacity);
      e != DmpError::Ok) {
    return e;
  }
  st = DmpState{};
  st.spec = &spec;
  st.params = params;
  st.dims = dims;
  st.dim_count = dmp_dim_count(spec);
  st.tau = spec.tau * start.tau_scale;
  st.inv_tau = kOne / st.tau;
  st.k = spec.k;
  st.d = real(2) * std::sqrt(spec.k);
  st.step_dt = dt;
  st.centres = params + spec.basis_offset;
  st.widths = st.centres + spec.n_basis;
  st.weights = params + spec.weight_offset;
  st.s = kOne;

  const real* goal = start.goal_override ? start.goal_override : params + spec.goal_offset;
  for (std::uint8_t i = 0; i < spec.pos_dims; ++i) {
    DmpDim& dim = dims[i];
    dim.y = dim.y0 = start.position[i];
    dim.z = start.velocity ? st.tau * start.velocity[i] : real(0);
    dim.goal = goal[i];
    dim.x = dim.y - dim.goal;
  }
  if (spec.has_orientation) {
    if (const DmpError e = start_orientation(st, spec, goal + spec.pos_dims, start);
        e != DmpError::Ok) {
      return e;
    }
  } else {
    st.q_goal[0] = kOne;
  }
  for (std::uint8_t i = 0; i < st.dim_count; ++i) {
    dims[i].start_offset = dims[i].y0 - dims[i].goal;
  }
  compute_transition(st, spec.alpha, dt);

  st.full_scan = !reach_monotone(st.centres, st.widths, spec.n_basis);
  st.basis_hi = st.full_scan ? spec.n_basis : 0;
  update_window(st, st.s);
  const real inv_sum = accumulate(st, st.s);
  for (std::uint8_t i = 0; i < st.dim_count; ++i) {
    dims[i].u_prev = input(dims[i], st.s, inv_sum);
  }
  return DmpError::Ok;
}

void dmp_step(DmpState& st) {
  // Closed form rather than s *= s_decay: in float the product's rounding is biased (measured
  // 3.5e-5 relative after 5000 steps at alpha = 1), the exponential is exact to a few ulp.
  ++st.steps;
  const real r = st.phase_rate * static_cast<real>(st.steps);
  const real s = r < kExpNegMax ? exp_neg(r) : real(0);  // e^-40 = 4e-18: the forcing is over
  st.s = s;
  st.t = static_cast<real>(st.steps) * st.step_dt;
  update_window(st, s);
  const real inv_sum = accumulate(st, s);
  const real p11 = st.phi[0], p12 = st.phi[1], p21 = st.phi[2], p22 = st.phi[3];
  const real a0 = st.gamma0[0], a1 = st.gamma0[1], b0 = st.gamma1[0], b1 = st.gamma1[1];
  for (std::uint8_t i = 0; i < st.dim_count; ++i) {
    DmpDim& dim = st.dims[i];
    const real u_new = input(dim, s, inv_sum);
    const real x = dim.x;
    const real z = dim.z;
    dim.x += p11 * x + p12 * z + a0 * dim.u_prev + b0 * u_new;
    dim.z += p21 * x + p22 * z + a1 * dim.u_prev + b1 * u_new;
    dim.y = dim.goal + dim.x;
    dim.u_prev = u_new;
  }
}

namespace {

// e, de/dt, d2e/dt2 of the orientation dims.
void orientation_derivatives(const DmpState& st, real e[3], real ed[3], real edd[3]) {
  const real inv_tau2 = st.inv_tau * st.inv_tau;
  for (int i = 0; i < 3; ++i) {
    const DmpDim& dim = st.dims[st.spec->pos_dims + i];
    e[i] = dim.y;
    ed[i] = dim.z * st.inv_tau;
    edd[i] = (st.k * (dim.u_prev - dim.x) - st.d * dim.z) * inv_tau2;
  }
}

void read_orientation(const DmpState& st, const DmpOutput& out) {
  real e[3];
  real ed[3];
  real edd[3];
  orientation_derivatives(st, e, ed, edd);
  const ThetaFunctions f = theta_functions(dot3(e, e));
  if (out.quaternion != nullptr) {
    // q = exp(-e/2) q_goal
    const real exp_neg[4] = {f.cos_half, -f.sin_half_over * e[0], -f.sin_half_over * e[1],
                             -f.sin_half_over * e[2]};
    quat_mul(exp_neg, st.q_goal, out.quaternion);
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
    real d1[3];
    cross(e, edd, d1);  // e x e''
    const real ce = f.b * dot3(e, edd) + f.b_t * ee * ee + f.b * dot3(ed, ed);
    const real cc1 = f.a_t * ee;
    const real ced = (f.a - real(2) * f.b) * ee;
    for (int i = 0; i < 3; ++i) {
      out.angular_acceleration[i] =
          -(f.sinc * edd[i] - f.a * d1[i] - cc1 * c1[i] + ce * e[i] - ced * ed[i]);
    }
  }
}

}  // namespace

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
    read_orientation(st, out);
  }
}

real dmp_exp_neg(real r) {
  return exp_neg(r);
}

std::uint16_t dmp_window_bound(const DmpSpec& spec, const real* params) {
  const std::uint16_t n = spec.n_basis;
  const real* c = params + spec.basis_offset;
  const real* h = c + n;
  if (n == 0 || !reach_monotone(c, h, n)) {
    return n;
  }
  // The window only grows when a basis enters, at s = 1 or s = c_k + sqrt(B / h_k) (in order, as
  // the reach is monotone); check just below each entry, counting exits only from just above it.
  std::uint32_t hi = 0;
  std::uint32_t lo = 0;
  std::uint32_t best = 1;
  for (std::uint32_t k = 0; k <= n; ++k) {
    real s_entry = kOne;
    if (k > 0) {
      const real upper = c[k - 1] + std::sqrt(kDmpBasisCutoff / h[k - 1]);
      s_entry = upper < kOne ? upper : kOne;
    }
    const real s_below = s_entry * (kOne - real(8) * std::numeric_limits<real>::epsilon());
    while (hi < n && reached(s_below, c[hi], h[hi])) {
      ++hi;
    }
    if (hi == 0) {
      hi = 1;
    }
    while (lo + 1 < hi && left_behind(s_entry, c[lo], h[lo])) {
      ++lo;
    }
    best = hi - lo > best ? hi - lo : best;
  }
  return static_cast<std::uint16_t>(best);
}

bool dmp_done(const DmpState& st) {
  return static_cast<real>(st.steps) * st.step_dt >= st.tau - real(1e-3) * st.step_dt;
}

}  // namespace btdmp::rt
