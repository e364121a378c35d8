// Small rotation and random-number helpers shared by the plant and the teacher (private).
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

#include "btdmp/plant/plant.hpp"
#include "btdmp/plant/rng.hpp"

namespace btdmp::plant::detail {

// Rotation vector (axis * angle, angle in [0, pi]) of a unit quaternion.
inline Vec3 log_map(const Quat& q_in) {
  Quat q = q_in.w() < 0.0 ? Quat(-q_in.coeffs()) : q_in;
  const Vec3 v = q.vec();
  const double n = v.norm();
  if (n < 1e-12) {
    return 2.0 * v;  // first order; exact in the limit
  }
  return v * (2.0 * std::atan2(n, q.w()) / n);
}

// Unit quaternion of a rotation vector.
inline Quat exp_map(const Vec3& r) {
  const double angle = r.norm();
  if (angle < 1e-12) {
    return Quat(1.0, 0.5 * r.x(), 0.5 * r.y(), 0.5 * r.z()).normalized();
  }
  return Quat(Eigen::AngleAxisd(angle, r / angle));
}

// Minimum-jerk blend s(u) = 10u^3 - 15u^4 + 6u^5 and its derivative with respect to u.
inline double min_jerk(double u) {
  return u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
}
inline double min_jerk_rate(double u) {
  return 30.0 * u * u * (1.0 - u) * (1.0 - u);
}

using plant::Rng;  // btdmp/plant/rng.hpp

}  // namespace btdmp::plant::detail
