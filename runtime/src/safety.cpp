#include "btdmp/rt/safety.hpp"

#include <cmath>

#include "btdmp/rt/so3.hpp"
#include "vec.hpp"

namespace btdmp::rt {
namespace {

using detail::norm;

// Speed along the displacement `distance` that can still stop within it at `accel`, and that
// reaches it in one step when close. Braking in steps of a*dt from speed v travels
// v^2 / (2a) + v dt / 2, so the largest safe speed solves that for d (the discrete braking curve:
// the continuous sqrt(2 a d) would overshoot by about v dt / 2).
real approach_speed(real distance, real accel, real dt) {
  const real one_step = distance / dt;
  const real half = real(0.5) * accel * dt;
  const real braking = std::sqrt(half * half + real(2) * accel * distance) - half;
  return one_step < braking ? one_step : braking;
}

// Scales v (n values) so that its norm is at most `limit`; returns true if it did.
bool clamp_norm(real* v, std::uint8_t n, real limit) {
  const real length = norm(v, n);
  if (length <= limit) return false;
  const real k = limit / length;
  for (std::uint8_t i = 0; i < n; ++i) v[i] *= k;
  return true;
}

// One bounded step of velocity `v` (n values) toward `wanted`: the speed and the change of
// velocity are clamped. Writes the new velocity and the acceleration it took.
bool bounded_velocity(real* v, real* accel, real* wanted, std::uint8_t n, real max_speed,
                      real max_accel, real dt) {
  bool limited = clamp_norm(wanted, n, max_speed);
  real dv[kMaxPosDims];
  for (std::uint8_t i = 0; i < n; ++i) dv[i] = wanted[i] - v[i];
  limited = clamp_norm(dv, n, max_accel * dt) || limited;
  for (std::uint8_t i = 0; i < n; ++i) {
    v[i] += dv[i];
    accel[i] = dv[i] / dt;
  }
  return limited;
}

// The reference can be taken as it is: it keeps the speed and acceleration limits (compared
// squared, to spare the square roots on the hot path).
// Speed and velocity change of the reference within the limits (compared squared, to spare the
// square roots on the hot path). a_ref may be null (not checked).
bool passes(const real* v_now, const real* v_ref, const real* a_ref, std::uint8_t n, real max_speed,
            real max_accel, real dt) {
  // The slack admits the rounding of a finite difference against the analytic acceleration.
  const real max_dv = max_accel * dt * (real(1) + real(1e-6));
  return detail::norm2(v_ref, n) <= max_speed * max_speed &&
         (a_ref == nullptr || detail::norm2(a_ref, n) <= max_accel * max_accel) &&
         detail::distance2(v_ref, v_now, n) <= max_dv * max_dv;
}

bool inside_box(const real* p, const Limits& limits, std::uint8_t n) {
  for (std::uint8_t i = 0; i < n; ++i) {
    if (p[i] < limits.box_min[i] || p[i] > limits.box_max[i]) return false;
  }
  return true;
}

// Keeps the command inside the workspace box; an axis that meets a wall stops there. The box
// takes priority over the acceleration limit.
bool enforce_box(Setpoint& c, const Limits& limits, std::uint8_t n) {
  bool hit = false;
  for (std::uint8_t i = 0; i < n; ++i) {
    const real clamped = c.position[i] < limits.box_min[i]   ? limits.box_min[i]
                         : c.position[i] > limits.box_max[i] ? limits.box_max[i]
                                                             : c.position[i];
    if (clamped != c.position[i]) {
      c.position[i] = clamped;
      c.velocity[i] = 0;
      c.acceleration[i] = 0;
      hit = true;
    }
  }
  return hit;
}

// The command chases the reference position within the limits. Out of line, as
// chase_orientation(): the cycle whose reference passes then saves no registers for it.
[[gnu::noinline]] std::uint8_t chase_position(SafetyState& s, const Setpoint& ref, Setpoint& c,
                                              const Limits& limits, std::uint8_t n, real dt) {
  real e[kMaxPosDims];
  for (std::uint8_t i = 0; i < n; ++i) e[i] = ref.position[i] - c.position[i];
  const real distance = norm(e, n);
  real wanted[kMaxPosDims] = {};
  if (distance > 0) {
    const real speed = approach_speed(distance, limits.max_acceleration, dt);
    for (std::uint8_t i = 0; i < n; ++i) wanted[i] = e[i] * (speed / distance);
  }
  bounded_velocity(c.velocity, c.acceleration, wanted, n, limits.max_speed, limits.max_acceleration,
                   dt);
  for (std::uint8_t i = 0; i < n; ++i) c.position[i] += c.velocity[i] * dt;
  const bool hit = enforce_box(c, limits, n);
  real miss[kMaxPosDims];
  for (std::uint8_t i = 0; i < n; ++i) miss[i] = ref.position[i] - c.position[i];
  s.on_track_position = norm(miss, n) <= real(1e-9);
  return static_cast<std::uint8_t>(kLimitSpeed | (hit ? kLimitBox : 0));
}

std::uint8_t follow_position(SafetyState& s, const Setpoint& ref, Setpoint& c, const Limits& limits,
                             std::uint8_t n, real dt) {
  const real max_step = limits.max_speed * dt;
  if (s.on_track_position &&
      detail::distance2(ref.position, c.position, n) <= max_step * max_step &&
      inside_box(ref.position, limits, n) &&
      passes(c.velocity, ref.velocity, ref.acceleration, n, limits.max_speed,
             limits.max_acceleration, dt)) {
    return kLimitNone;
  }
  return chase_position(s, ref, c, limits, n, dt);
}

// True when the orientation part of the reference can be taken as it is.
bool orientation_passes(const SafetyState& s, const Setpoint& ref, const Setpoint& c,
                        const Limits& limits, real dt) {
  // The turn to the reference is at most max_angular_speed * dt = 2 h when
  // sin^2(turn / 2) = 1 - <q, q_ref>^2 <= sin^2 h; (h - h^3/6)^2 <= sin^2 h keeps the test strict
  // without a trigonometric call.
  const real dot = detail::dot4(c.quaternion, ref.quaternion);
  const real h = real(0.5) * limits.max_angular_speed * dt;
  const real sin_h = h - h * h * h / real(6);
  return s.on_track_orientation && real(1) - dot * dot <= sin_h * sin_h &&
         passes(c.angular_velocity, ref.angular_velocity, nullptr, 3, limits.max_angular_speed,
                limits.max_angular_acceleration, dt);
}

// Chases the reference orientation from the command c (in place).
[[gnu::noinline]] void chase_orientation(SafetyState& s, const Setpoint& ref, Setpoint& c,
                                         const Limits& limits, real dt) {
  // Rotation (world frame) that takes the command to the reference.
  real e[3];
  so3::log_error(ref.quaternion, c.quaternion, e);
  const real angle = norm(e, 3);
  real wanted[3] = {};
  if (angle > 0) {
    const real speed = approach_speed(angle, limits.max_angular_acceleration, dt);
    for (int i = 0; i < 3; ++i) wanted[i] = e[i] * (speed / angle);
  }
  bounded_velocity(c.angular_velocity, c.angular_acceleration, wanted, 3, limits.max_angular_speed,
                   limits.max_angular_acceleration, dt);
  real turn[3];
  for (int i = 0; i < 3; ++i) turn[i] = c.angular_velocity[i] * dt;
  so3::turn(c.quaternion, turn);
  for (int i = 0; i < 3; ++i) turn[i] = e[i] - turn[i];
  s.on_track_orientation = norm(turn, 3) <= real(1e-9);
}

// The reference's angular acceleration as the finite difference of the angular velocities. Plain
// pointers: indexing the two buffers through the state costs x86 an address computation per
// element (safety_follow 254 -> 245 instructions a cycle, M4 -12 B).
void angular_difference(Setpoint& ref, const Setpoint& c, real dt) {
  real* out = ref.angular_acceleration;
  const real* w = ref.angular_velocity;
  const real* w0 = c.angular_velocity;
  for (int i = 0; i < 3; ++i) out[i] = (w[i] - w0[i]) / dt;
}

template <typename T, int N>
void copy(T (&to)[N], const T (&from)[N]) {
  for (int i = 0; i < N; ++i) to[i] = from[i];
}

}  // namespace

bool limits_valid(const Limits& l, std::uint8_t pos_dims) {
  const auto positive = [](real x) { return std::isfinite(x) && x > 0; };
  if (!positive(l.max_speed) || !positive(l.max_acceleration) || !positive(l.max_angular_speed) ||
      !positive(l.max_angular_acceleration)) {
    return false;
  }
  for (std::uint8_t i = 0; i < pos_dims; ++i) {
    if (std::isnan(l.box_min[i]) || std::isnan(l.box_max[i]) || !(l.box_min[i] < l.box_max[i])) {
      return false;
    }
  }
  return true;
}

void safety_reset(SafetyState& s, const real* position, const real* quaternion,
                  std::uint8_t pos_dims) {
  s = SafetyState{};
  Setpoint& c = s.command();
  for (std::uint8_t i = 0; i < pos_dims; ++i) c.position[i] = position[i];
  for (int i = 0; i < 4; ++i) c.quaternion[i] = quaternion[i];
  so3::normalised(c.quaternion, c.quaternion);
  s.on_track_position = true;
  s.on_track_orientation = true;
}

std::uint8_t safety_follow(SafetyState& s, const Limits& limits, std::uint8_t pos_dims,
                           bool orientation, real dt) {
  Setpoint& ref = s.reference();
  Setpoint& c = s.command();
  const std::uint8_t position_flags = follow_position(s, ref, c, limits, pos_dims, dt);
  const bool position_passed = position_flags == kLimitNone;
  bool orientation_passed = true;
  if (!orientation) {
    // Nothing drives the orientation: it stays as the command has it.
    copy(ref.quaternion, c.quaternion);
    copy(ref.angular_velocity, c.angular_velocity);
    copy(ref.angular_acceleration, c.angular_acceleration);
  } else {
    orientation_passed = orientation_passes(s, ref, c, limits, dt);
    if (orientation_passed) {
      // q and -q are the same orientation: keep the sign of the command continuous.
      if (detail::dot4(c.quaternion, ref.quaternion) < 0) {
        for (int i = 0; i < 4; ++i) ref.quaternion[i] = -ref.quaternion[i];
      }
      angular_difference(ref, c, dt);
    } else {
      chase_orientation(s, ref, c, limits, dt);
    }
  }
  // Whatever passed is taken from the reference: by swapping buffers when all of it passed,
  // else by copying the part that passed into the command.
  if (position_passed && orientation_passed) {
    s.current ^= 1;
  } else if (position_passed) {
    copy(c.position, ref.position);
    copy(c.velocity, ref.velocity);
    copy(c.acceleration, ref.acceleration);
  } else if (orientation_passed) {
    copy(c.quaternion, ref.quaternion);
    copy(c.angular_velocity, ref.angular_velocity);
    copy(c.angular_acceleration, ref.angular_acceleration);
  }
  return static_cast<std::uint8_t>(position_flags | (orientation_passed ? 0 : kLimitAngular));
}

std::uint8_t safety_brake(SafetyState& s, const Limits& limits, std::uint8_t pos_dims, real dt) {
  Setpoint& c = s.command();
  real zero[kMaxPosDims] = {};
  bounded_velocity(c.velocity, c.acceleration, zero, pos_dims, limits.max_speed,
                   limits.max_acceleration, dt);
  for (std::uint8_t i = 0; i < pos_dims; ++i) c.position[i] += c.velocity[i] * dt;
  const bool hit = enforce_box(c, limits, pos_dims);
  real none[3] = {};
  bounded_velocity(c.angular_velocity, c.angular_acceleration, none, 3, limits.max_angular_speed,
                   limits.max_angular_acceleration, dt);
  real turn[3];
  for (int i = 0; i < 3; ++i) turn[i] = c.angular_velocity[i] * dt;
  so3::turn(c.quaternion, turn);
  // After braking the command is at rest wherever it stopped: the next DMP starts from there.
  s.on_track_position = true;
  s.on_track_orientation = true;
  return hit ? kLimitBox : kLimitNone;
}

}  // namespace btdmp::rt
