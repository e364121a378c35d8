// Small fixed-size vector and quaternion helpers shared by the runtime's sources (internal).
#pragma once

#include <cmath>
#include <cstdint>

#include "btdmp/rt/real.hpp"

namespace btdmp::rt::detail {

// Cartesian poses (n = 3) take the unrolled path; -O2 keeps a loop of runtime length rolled.
inline real norm2(const real* v, std::uint8_t n) {
  if (n == 3) return v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
  real sum = 0;
  for (std::uint8_t i = 0; i < n; ++i) sum += v[i] * v[i];
  return sum;
}

inline real distance2(const real* a, const real* b, std::uint8_t n) {
  if (n == 3) {
    const real d0 = a[0] - b[0], d1 = a[1] - b[1], d2 = a[2] - b[2];
    return d0 * d0 + d1 * d1 + d2 * d2;
  }
  real sum = 0;
  for (std::uint8_t i = 0; i < n; ++i) sum += (a[i] - b[i]) * (a[i] - b[i]);
  return sum;
}

inline real norm(const real* v, std::uint8_t n) { return std::sqrt(norm2(v, n)); }

inline real dot4(const real* a, const real* b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
}

// out = a (x) b, quaternions stored w, x, y, z.
inline void quat_mul(const real* a, const real* b, real* out) {
  const real w = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
  const real x = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  const real y = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
  const real z = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
  out[0] = w;
  out[1] = x;
  out[2] = y;
  out[3] = z;
}

// Rotation vector r (angle * axis) of the unit quaternion q, taking the short way (|r| <= pi).
inline void quat_to_rotvec(const real* q, real* r) {
  const real sign = q[0] < 0 ? real(-1) : real(1);
  const real s = std::sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  // angle / sin(angle / 2); its limit at s -> 0 is 2 / w.
  const real k = s > real(1e-12) ? real(2) * std::atan2(s, sign * q[0]) / s : real(2) / (sign * q[0]);
  for (int i = 0; i < 3; ++i) r[i] = sign * k * q[i + 1];
}

// Unit quaternion of the rotation vector r.
inline void rotvec_to_quat(const real* r, real* q) {
  const real angle = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  const real half = real(0.5) * angle;
  // sin(angle / 2) / angle; its limit at 0 is 1/2.
  const real k = angle > real(1e-12) ? std::sin(half) / angle : real(0.5);
  q[0] = std::cos(half);
  for (int i = 0; i < 3; ++i) q[i + 1] = k * r[i];
}

inline void quat_normalize(real* q) {
  const real n = norm(q, 4);
  for (int i = 0; i < 4; ++i) q[i] /= n;
}

}  // namespace btdmp::rt::detail
