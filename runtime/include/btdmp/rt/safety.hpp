// Safety monitor: turns the DMP reference into the commanded setpoint. While the reference stays
// inside the limits the command IS the reference (what the learner scored is what runs); when it
// leaves them the setpoint chases it with bounded speed and acceleration, braking along the
// time-optimal curve v = sqrt(2 a d) so that it does not overshoot a stopped reference. The setpoint
// never jumps: each cycle moves it by at most max_speed * dt.
#pragma once

#include <cstdint>

#include "btdmp/rt/model.hpp"

namespace btdmp::rt {

struct Limits {
  real max_speed = real(1.7);                  // m/s, norm of the translational velocity
  real max_acceleration = real(13);            // m/s^2
  real max_angular_speed = real(2.5);          // rad/s
  real max_angular_acceleration = real(25);    // rad/s^2
  real box_min[kMaxPosDims] = {-1, -1, -1, -1, -1, -1, -1, -1};  // workspace box (m)
  real box_max[kMaxPosDims] = {1, 1, 1, 1, 1, 1, 1, 1};
};

// True when every limit is positive and finite and every box is non-empty.
bool limits_valid(const Limits& limits, std::uint8_t pos_dims);

enum LimitFlags : std::uint8_t {
  kLimitNone = 0,
  kLimitSpeed = 1 << 0,         // translational speed or acceleration bounded the command
  kLimitAngular = 1 << 1,       // angular speed or acceleration bounded the command
  kLimitBox = 1 << 2,           // the workspace box stopped an axis
  kLimitHold = 1 << 3,          // fault hold: braking to rest within the limits, then at rest
};

// The commanded setpoint.
struct Setpoint {
  real position[kMaxPosDims];
  real velocity[kMaxPosDims];
  real acceleration[kMaxPosDims];
  real quaternion[4];
  real angular_velocity[3];
  real angular_acceleration[3];
};

// Two setpoints: the command and the reference the DMP writes next to it. When the reference
// passes, the two swap roles instead of being copied.
struct SafetyState {
  Setpoint buffer[2];
  std::uint8_t current;      // index of the command in buffer
  bool on_track_position;    // the command sits exactly on the reference
  bool on_track_orientation;

  const Setpoint& command() const { return buffer[current]; }
  Setpoint& command() { return buffer[current]; }
  // Where the next reference goes (the DMP writes it here before safety_follow).
  Setpoint& reference() { return buffer[current ^ 1]; }
};

// Starts the command at a measured pose, at rest.
void safety_reset(SafetyState& state, const real* position, const real* quaternion,
                  std::uint8_t pos_dims);

// Moves the command toward state.reference() (the DMP state at the end of this cycle). The
// reference's angular_acceleration is not read: the command's is the finite difference of its
// angular velocity.
std::uint8_t safety_follow(SafetyState& state, const Limits& limits, std::uint8_t pos_dims,
                           bool orientation, real dt);

// No reference (nothing playing): decelerates to rest within the limits.
std::uint8_t safety_brake(SafetyState& state, const Limits& limits, std::uint8_t pos_dims,
                          real dt);

}  // namespace btdmp::rt
