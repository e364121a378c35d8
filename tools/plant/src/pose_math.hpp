// Small rotation and random-number helpers shared by the plant and the teacher (private).
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

#include "btdmp/plant/plant.hpp"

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

// Deterministic random numbers: mt19937_64's output is fixed by the standard, and the conversions
// below are ours, so a seed gives the same numbers with every standard library.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double normal() {                     // Box-Muller, one value per call
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
  Vec3 normal3(double sigma) { return sigma * Vec3(normal(), normal(), normal()); }
  Vec3 uniform3(double half) {
    return Vec3(uniform(-half, half), uniform(-half, half), uniform(-half, half));
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace btdmp::plant::detail
