// Quaternion / SO(3) helpers, the one set the runtime's DMP and safety monitor use and the
// learner (offline/src/quat.hpp) calls in double, so all three agree on order and sign by
// construction. Templates on the scalar: the runtime instantiates them for rt::real, the learner
// for double. Conventions (docs/dmp.md, §3 Conventions; tests/offline/test_so3_conventions.cpp
// also pins the plant's Eigen versions to them):
//   - quaternions are stored w, x, y, z and multiplied in Hamilton order, a (x) b = "b, then a"
//     for rotations acting on world-frame vectors;
//   - a rotation vector r = angle * axis is 2 log(q); the log takes the short way, |r| <= pi, so
//     q and -q give the same r (exp(r/2) takes any r);
//   - the orientation error to a goal is e = 2 log(q_goal (x) conj(q)), the rotation (world frame)
//     that takes q to q_goal; q = exp(-e/2) (x) q_goal recovers q.
#pragma once

#include <cmath>
#include <cstddef>
#include <type_traits>

namespace btdmp::rt::so3 {
namespace detail {

// Horner evaluation of sum_k coef[k] x^k, unrolled at compile time (-O2 keeps loops rolled).
template <std::size_t K, class T, std::size_t N>
T horner(const T (&coef)[N], T x) {
  if constexpr (K + 1 == N) {
    return coef[K];
  } else {
    return coef[K] + x * horner<K + 1>(coef, x);
  }
}

template <class T, std::size_t N>
T poly(const T (&coef)[N], T x) {
  return horner<0>(coef, x);
}

// float and double get polynomials below; any other scalar (long double in tests) uses libm.
template <class T>
inline constexpr bool kHasPoly = std::is_same_v<T, float> || std::is_same_v<T, double>;

// Polynomials in x = t^2 fitted (mpmath chebyfit, docs/dmp.md §Orientation without libm) to
//   atan(t) / t          on 0 <= x <= (sqrt 2 - 1)^2   (fit error 3.5e-17 double, 1.9e-8 float),
//   sin(t / 2) / t       on 0 <= x <= kHalfAngleMax    (7.2e-19, 6.3e-9),
//   cos(t / 2)           on 0 <= x <= kHalfAngleMax    (2.7e-17, 8.0e-10).
// The float sets are shorter: they only need float's 6e-8.
inline constexpr double kHalfAngleMax = 12.25;  // t <= 3.5: past pi, the largest |log error|
template <class T>
struct Poly;
template <>
struct Poly<double> {
  static constexpr double atan_over[] = {0x1p+0,
                                         -0x1.55555555551e4p-2,
                                         0x1.9999999934e5p-3,
                                         -0x1.2492490095732p-3,
                                         0x1.c71c648aca6a2p-4,
                                         -0x1.745baa2843f92p-4,
                                         0x1.3afb01bbe7601p-4,
                                         -0x1.0ffbe63b09941p-4,
                                         0x1.d1fd545f28ae3p-5,
                                         -0x1.64314395b2626p-5,
                                         0x1.5a482e20112ecp-6};
  static constexpr double sin_half_over[] = {0x1p-1,
                                             -0x1.5555555555553p-6,
                                             0x1.1111111110f93p-12,
                                             -0x1.a01a01a005fd3p-20,
                                             0x1.71de3a4d038bap-28,
                                             -0x1.ae645286c52ccp-37,
                                             0x1.61234714fd611p-46,
                                             -0x1.ae23d83aa01f8p-56,
                                             0x1.8527d0fd3de58p-66};
  static constexpr double cos_half[] = {0x1p+0,
                                        -0x1.fffffffffffe6p-4,
                                        0x1.5555555554e45p-9,
                                        -0x1.6c16c16be76p-16,
                                        0x1.a01a018c31c3ep-24,
                                        -0x1.27e4f6c439795p-32,
                                        0x1.1eec40f4502e4p-41,
                                        -0x1.932b0b6da80fap-51,
                                        0x1.9b837beffcd7fp-61};
};
template <>
struct Poly<float> {
  static constexpr float atan_over[] = {0x1p+0f, -0x1.5553e6p-2f, 0x1.9911b8p-3f, -0x1.1b9df8p-3f,
                                        0x1.46b57cp-4f};
  static constexpr float sin_half_over[] = {0x1p-1f, -0x1.55553ap-6f, 0x1.110c9p-12f,
                                            -0x1.9f116cp-20f, 0x1.58ee06p-28f};
  static constexpr float cos_half[] = {0x1p+0f,          -0x1.fffffep-4f, 0x1.55552ep-9f,
                                       -0x1.6c1008p-16f, 0x1.9f09c8p-24f, -0x1.13efdcp-32f};
};

// 2 atan2(s, w) / s for w >= 0 and s = sqrt(s2) (the log's scale; its limit at s = 0 is 2 / w),
// without atan2: with n = sqrt(s2 + w^2), phi = atan2(s, w) in [0, pi/2] and
//   phi <= pi/4 (s <= w): phi = 2 atan(t), t = s / (n + w) <= sqrt 2 - 1, so the scale is
//                         4 (atan(t) / t) / (n + w);
//   phi > pi/4:           phi = pi/2 - 2 atan(t'), t' = w / (n + s) <= sqrt 2 - 1.
// Independent of n, as atan2 is. Relative error (tests/runtime/test_so3.cpp, against long
// double atan2 over the whole range): 5.2e-16 (2.4 ulp) double, 2.9e-7 (2.4 ulp) float.
// Out of line, as half_angle: inlined into every caller (start, read, the safety monitor's log
// error and turn) they cost the M4 several hundred bytes of flash for a call's few instructions.
template <class T>
[[gnu::noinline]] T log_scale(T w, T s2) {
  if constexpr (!kHasPoly<T>) {
    const T s = std::sqrt(s2);
    return s > T(0) ? T(2) * std::atan2(s, w) / s : T(2) / w;
  } else {
    // Both branches are (a + b P(x)) c, so the polynomial is evaluated (and held in flash) once.
    const T n = std::sqrt(s2 + w * w);
    T x;
    T a;
    T b;
    T c;
    if (s2 <= w * w) {
      c = T(1) / (n + w);
      x = s2 * c * c;
      a = T(0);
      b = T(4);
    } else {
      const T s = std::sqrt(s2);
      const T t = w / (n + s);
      x = t * t;
      a = T(3.14159265358979323846);
      b = T(-4) * t;
      c = T(1) / s;
    }
    return (a + b * poly(Poly<T>::atan_over, x)) * c;
  }
}

// sin(t / 2) / t and cos(t / 2) of t = sqrt(x): the polynomials up to t = 3.5, libm beyond.
template <class T>
[[gnu::noinline]] void half_angle(T x, T& sin_half_over, T& cos_half) {
  if constexpr (kHasPoly<T>) {
    if (x <= T(kHalfAngleMax)) {
      sin_half_over = poly(Poly<T>::sin_half_over, x);
      cos_half = poly(Poly<T>::cos_half, x);
      return;
    }
  }
  const T angle = std::sqrt(x);
  const T half = T(0.5) * angle;
  sin_half_over = angle > T(1e-12) ? std::sin(half) / angle : T(0.5);  // limit 1/2 at 0
  cos_half = std::cos(half);
}

}  // namespace detail

// out = a (x) b. out may alias a or b.
template <class T>
void mul(const T* a, const T* b, T* out) {
  const T w = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
  const T x = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  const T y = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
  const T z = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
  out[0] = w;
  out[1] = x;
  out[2] = y;
  out[3] = z;
}

template <class T>
void conj(const T* q, T* out) {
  out[0] = q[0];
  out[1] = -q[1];
  out[2] = -q[2];
  out[3] = -q[3];
}

// Normalises q into out (out may be q); false, and out untouched, for a zero or non-finite q.
template <class T>
bool normalised(const T* q, T* out) {
  const T n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!std::isfinite(n) || !(n > 0)) {
    return false;
  }
  const T inv = T(1) / n;
  for (int i = 0; i < 4; ++i) {
    out[i] = q[i] * inv;
  }
  return true;
}

// Rotation vector r = 2 log(q) of the unit quaternion q, the short way: q and -q give the same r,
// |r| <= pi.
template <class T>
void log2(const T* q, T* r) {
  const T sign = q[0] < 0 ? T(-1) : T(1);
  // angle / sin(angle / 2) = 2 atan2(s, w) / s, s = |q's vector part|.
  const T k = detail::log_scale(sign * q[0], q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (int i = 0; i < 3; ++i) {
    r[i] = sign * k * q[i + 1];
  }
}

// Unit quaternion exp(r / 2) of the rotation vector r.
template <class T>
void exp2(const T* r, T* q) {
  T k;  // sin(angle / 2) / angle
  detail::half_angle(r[0] * r[0] + r[1] * r[1] + r[2] * r[2], k, q[0]);
  for (int i = 0; i < 3; ++i) {
    q[i + 1] = k * r[i];
  }
}

// q <- exp(r / 2) (x) q, renormalised: q turned by the world-frame rotation vector r (an angular
// velocity times a step).
template <class T>
void turn(T* q, const T* r) {
  T dq[4];
  exp2(r, dq);
  mul(dq, q, q);
  normalised(q, q);  // a product of unit quaternions: never zero
}

// e = 2 log(q_goal (x) conj(q)), the short way. Returns true when the short way is to -q_goal
// (q_goal (x) conj(q) has w < 0): a caller that integrates towards the goal uses -q_goal then, so
// that exp(-e/2) (x) goal starts at q itself rather than at -q.
template <class T>
bool log_error(const T* q_goal, const T* q, T* e) {
  T q_conj[4];
  conj(q, q_conj);
  T err[4];
  mul(q_goal, q_conj, err);
  log2(err, e);
  return err[0] < 0;
}

}  // namespace btdmp::rt::so3
