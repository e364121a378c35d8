// Private quaternion helpers of the learner (w, x, y, z order, Hamilton product).
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

namespace btdmp::learn::detail {

using Quat = Eigen::Vector4d;

inline Quat qmul(const Quat& a, const Quat& b) {
  return {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
          a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
          a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
          a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}

inline Quat qconj(const Quat& q) {
  return {q[0], -q[1], -q[2], -q[3]};
}

// Rotation vector of a unit quaternion (2 log q), taking the shorter of q and -q.
inline Eigen::Vector3d rotation_vector(Quat p) {
  if (p[0] < 0) p = -p;
  const Eigen::Vector3d v = p.tail<3>();
  const double n = v.norm();
  if (n < 1e-12) return 2.0 * v / std::max(p[0], 1e-300);
  return 2.0 * std::atan2(n, p[0]) / n * v;
}

// The orientation DMP's coordinate: e = 2 log(q_goal * conj(q)).
inline Eigen::Vector3d log_error(const Quat& q_goal, const Quat& q) {
  return rotation_vector(qmul(q_goal, qconj(q)));
}

// exp(r / 2): the unit quaternion of rotation vector r.
inline Quat exp_half(const Eigen::Vector3d& r) {
  const double n = r.norm();
  if (n < 1e-12) return Quat(1.0, 0.5 * r[0], 0.5 * r[1], 0.5 * r[2]).normalized();
  const Eigen::Vector3d v = std::sin(0.5 * n) / n * r;
  return {std::cos(0.5 * n), v[0], v[1], v[2]};
}

// Rotation angle between two unit quaternions, in [0, pi].
inline double angle_between(const Quat& a, const Quat& b) {
  const Quat p = qmul(qconj(a), b);
  return 2.0 * std::atan2(p.tail<3>().norm(), std::abs(p[0]));
}

inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v[2], v[1], v[2], 0, -v[0], -v[1], v[0], 0;
  return m;
}

// Left Jacobian of SO(3): the world-frame angular velocity of R(t) = Exp(r(t)) is J_l(r) dr/dt.
inline Eigen::Matrix3d left_jacobian(const Eigen::Vector3d& r) {
  const double th = r.norm();
  const Eigen::Matrix3d k = skew(r);
  if (th < 1e-6) return Eigen::Matrix3d::Identity() + 0.5 * k + k * k / 6.0;
  return Eigen::Matrix3d::Identity() + (1.0 - std::cos(th)) / (th * th) * k +
         (th - std::sin(th)) / (th * th * th) * k * k;
}

// Slerp from a to b (b already on a's side), u in [0, 1].
inline Quat slerp(const Quat& a, const Quat& b, double u) {
  const Eigen::Vector3d r = rotation_vector(qmul(b, qconj(a)));
  return qmul(exp_half(u * r), a).normalized();
}

}  // namespace btdmp::learn::detail
