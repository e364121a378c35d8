// The SO(3) helpers' libm-free kernels (btdmp/rt/so3.hpp, docs/dmp.md §Orientation without libm)
// against long double std::atan2 / std::sin / std::cos over their whole ranges, in float and
// double (the helpers are templates: both are checked whatever real the runtime is built with).
// The conventions (short way, sign, Hamilton order) are pinned in
// tests/offline/test_so3_conventions.cpp; the DMP that uses the kernels in test_dmp_orientation.
#include <catch2/catch.hpp>
#include <cmath>
#include <initializer_list>
#include <limits>

#include "btdmp/rt/so3.hpp"

namespace so3 = btdmp::rt::so3;
using ld = long double;

namespace {

constexpr ld kPiL = 3.141592653589793238462643383279502884L;

// Largest relative error of log_scale(w, s^2) against 2 atan2(s, w) / s in long double, over
// phi = atan2(s, w) in [0, pi/2] (w >= 0, the short way) at several norms |q|.
template <class T>
ld log_scale_error(int samples) {
  ld worst = 0;
  for (int i = 0; i <= samples; ++i) {
    for (ld n : {1.0L, 0.7L, 1.3L}) {
      const ld phi = (kPiL / 2) * i / samples;
      const T w = T(n * std::cos(phi));
      const T s = T(n * std::sin(phi));
      const T s2 = s * s;  // as log2 computes it
      const ld sl = std::sqrt(ld(s2));
      const ld want = sl > 0 ? 2 * std::atan2(sl, ld(w)) / sl : 2 / ld(w);
      const ld got = so3::detail::log_scale<T>(w, s2);
      worst = std::fmax(worst, std::fabs(got - want) / want);
    }
  }
  return worst;
}

struct HalfAngleErrors {
  ld sin_half_over;      // relative
  ld sin_half_over_abs;  // absolute
  ld cos_half;           // absolute (cos(t/2) passes 0 at t = pi)
};

// half_angle(x) against sin(t/2)/t and cos(t/2), t = sqrt(x), for x in [0, x_max].
template <class T>
HalfAngleErrors half_angle_errors(ld x_max, int samples) {
  HalfAngleErrors worst{0, 0, 0};
  for (int i = 0; i <= samples; ++i) {
    const T x = T(x_max * i / samples);
    T sho;
    T ch;
    so3::detail::half_angle<T>(x, sho, ch);
    const ld t = std::sqrt(ld(x));
    const ld want_sho = t > 0 ? std::sin(t / 2) / t : 0.5L;
    const ld err = std::fabs(sho - want_sho);
    worst.sin_half_over = std::fmax(worst.sin_half_over, err / want_sho);
    worst.sin_half_over_abs = std::fmax(worst.sin_half_over_abs, err);
    worst.cos_half = std::fmax(worst.cos_half, std::fabs(ch - std::cos(t / 2)));
  }
  return worst;
}

}  // namespace

TEST_CASE("so3 log scale is 2 atan2(s, w) / s within 3 ulp over the whole short-way range",
          "[so3]") {
  // Measured 5.23e-16 (2.36 eps) in double, 2.90e-7 (2.43 eps) in float (2,000,001 angles).
  CHECK(log_scale_error<double>(400000) < 3 * std::numeric_limits<double>::epsilon());
  CHECK(log_scale_error<float>(400000) < 3 * std::numeric_limits<float>::epsilon());
}

TEST_CASE("so3 log scale at the ends and the branch point", "[so3]") {
  // s = 0: the limit 2 / w, for any norm.
  CHECK(so3::detail::log_scale(1.0, 0.0) == 2.0);
  CHECK(so3::detail::log_scale(0.5, 0.0) == Approx(4.0).epsilon(1e-15));
  // w = 0 (a half turn): phi = pi/2, scale = pi / s.
  CHECK(so3::detail::log_scale(0.0, 1.0) == Approx(kPiL).epsilon(1e-15));
  CHECK(so3::detail::log_scale(0.0f, 1.0f) == Approx(float(kPiL)).epsilon(3e-7));
  // s = w: phi = pi/4 from both sides of the branch.
  const double s = std::sqrt(0.5);
  const double want = 2 * (kPiL / 4) / s;
  CHECK(so3::detail::log_scale(s, s * s) == Approx(want).epsilon(1e-15));
  CHECK(so3::detail::log_scale(std::nextafter(s, 0.0), s * s) == Approx(want).epsilon(1e-15));
}

TEST_CASE("so3 half angle is sin(t/2)/t and cos(t/2) within 2 ulp, libm past t = 3.5", "[so3]") {
  // Measured 2.96e-16 / 2.98e-16 (double), 1.56e-7 / 1.50e-7 (float) up to the polynomials' end.
  const ld end = so3::detail::kHalfAngleMax;
  const HalfAngleErrors d = half_angle_errors<double>(end, 400000);
  CHECK(d.sin_half_over < 2 * std::numeric_limits<double>::epsilon());
  CHECK(d.cos_half < 2 * std::numeric_limits<double>::epsilon());
  const HalfAngleErrors f = half_angle_errors<float>(end, 400000);
  CHECK(f.sin_half_over < 2 * std::numeric_limits<float>::epsilon());
  CHECK(f.cos_half < 2 * std::numeric_limits<float>::epsilon());
  // Beyond the polynomials libm takes over (up to t = 2 pi and past it, where sin(t/2) passes 0:
  // relative error means nothing there, so the bound is absolute).
  const HalfAngleErrors far = half_angle_errors<double>(4 * kPiL * kPiL + 10, 20000);
  CHECK(far.sin_half_over_abs < 2 * std::numeric_limits<double>::epsilon());
  CHECK(far.cos_half < 2 * std::numeric_limits<double>::epsilon());
}

TEST_CASE("so3 log2 and exp2 agree with long double axis-angle over the range", "[so3]") {
  // r = angle * axis for angles below pi (the log's range; at pi itself r and -r are the same
  // rotation): exp2(r) against the long double quaternion, log2 of it (and of -q) back to r.
  const ld axis[3] = {0.36L, -0.48L, 0.8L};  // unit
  for (int i = 0; i < 1000; ++i) {
    const ld angle = kPiL * i / 1000;
    CAPTURE(angle);
    const double r[3] = {double(angle * axis[0]), double(angle * axis[1]), double(angle * axis[2])};
    double q[4];
    so3::exp2(r, q);
    const ld ra = std::sqrt(ld(r[0]) * r[0] + ld(r[1]) * r[1] + ld(r[2]) * r[2]);
    const ld k = ra > 0 ? std::sin(ra / 2) / ra : 0.5L;
    CHECK(std::fabs(q[0] - std::cos(ra / 2)) < 4e-16);
    for (int j = 0; j < 3; ++j) CHECK(std::fabs(q[j + 1] - k * r[j]) < 4e-16);
    const double neg[4] = {-q[0], -q[1], -q[2], -q[3]};
    double back[3];
    double back_neg[3];
    so3::log2(q, back);
    so3::log2(neg, back_neg);
    for (int j = 0; j < 3; ++j) {
      CHECK(std::fabs(back[j] - r[j]) < 4e-15);
      CHECK(back_neg[j] == back[j]);  // q and -q: the same r, bit for bit
    }
  }
}
