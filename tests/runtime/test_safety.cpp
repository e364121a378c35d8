// Safety monitor: the command equals the reference within limits, and otherwise moves with bounded
// speed and acceleration, never jumps, and stays inside the workspace box.
#include <cmath>
#include <limits>
#include <type_traits>

#include <catch2/catch.hpp>

#include "btdmp/rt/safety.hpp"

using namespace btdmp::rt;

namespace {

constexpr real kDt = real(0.001);
// Rounding slack: a difference of two values of size x is exact only to a few ulps of x, which in
// float is far above the relative tolerances the limits are checked to.
constexpr double kUlp = std::numeric_limits<real>::epsilon();

Limits tight() {
  Limits l;
  l.max_speed = real(0.5);
  l.max_acceleration = real(2);
  l.max_angular_speed = real(1);
  l.max_angular_acceleration = real(4);
  return l;
}

real norm3(const real* v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

Setpoint at_rest(real x, real y, real z) {
  Setpoint s{};
  s.position[0] = x;
  s.position[1] = y;
  s.position[2] = z;
  s.quaternion[0] = 1;
  return s;
}

// The DMP writes the reference into the spare buffer; tests hand it a Setpoint of their own.
std::uint8_t follow(SafetyState& s, const Setpoint& ref, const Limits& l, std::uint8_t dims,
                    bool orientation, real dt) {
  s.reference() = ref;
  return safety_follow(s, l, dims, orientation, dt);
}

const real kOrigin[3] = {0, 0, 0};
const real kIdentity[4] = {1, 0, 0, 0};

}  // namespace

TEST_CASE("within the limits the command is the reference, bit for bit") {
  SafetyState s;
  safety_reset(s, kOrigin, kIdentity, 3);
  Setpoint ref = at_rest(0, 0, 0);
  // A reference moving at 0.1 m/s with 1 m/s^2 acceleration: well inside the limits.
  for (int k = 1; k <= 100; ++k) {
    const real t = k * kDt;
    ref.position[0] = real(0.5) * t * t;
    ref.velocity[0] = t;
    ref.acceleration[0] = 1;
    REQUIRE(follow(s, ref, tight(), 3, true, kDt) == kLimitNone);
    REQUIRE(s.command().position[0] == ref.position[0]);
    REQUIRE(s.command().velocity[0] == ref.velocity[0]);
  }
}

TEST_CASE("a reference that jumps is chased with bounded speed and acceleration, no overshoot") {
  SafetyState s;
  safety_reset(s, kOrigin, kIdentity, 3);
  const Limits l = tight();
  const Setpoint ref = at_rest(real(0.2), 0, 0);  // 0.2 m away, at rest
  real prev_v = 0;
  real max_x = 0;
  int steps = 0;
  for (; steps < 5000; ++steps) {
    const real x_before = s.command().position[0];
    follow(s, ref, l, 3, false, kDt);
    const real v = s.command().velocity[0];
    REQUIRE(std::fabs(v) <= l.max_speed * (1 + 1e-6));
    REQUIRE(std::fabs(v - prev_v) <= l.max_acceleration * kDt * (1 + 1e-6) + 4 * kUlp * l.max_speed);
    REQUIRE(std::fabs(s.command().position[0] - x_before) <=
            l.max_speed * kDt * (1 + 1e-6) + 4 * kUlp * 0.2);
    prev_v = v;
    if (s.command().position[0] > max_x) max_x = s.command().position[0];
    if (s.command().position[0] == ref.position[0] && v == 0) break;
  }
  CHECK(s.command().position[0] == Approx(0.2).margin(1e-9));
  CHECK(max_x <= real(0.2) + real(1e-6));
  // Time-optimal bang-coast-bang over 0.2 m at 0.5 m/s and 2 m/s^2: 0.25 s up, 0.15 s coast, 0.25
  // s down = 0.65 s. The discrete braking curve arrives within a few per cent of that.
  CHECK(steps * kDt == Approx(0.65).epsilon(0.05));
}

TEST_CASE("braking stops within the acceleration limit over the hand-computed distance") {
  SafetyState s;
  safety_reset(s, kOrigin, kIdentity, 3);
  s.command().velocity[1] = real(0.4);
  const Limits l = tight();
  int steps = 0;
  while (s.command().velocity[1] > 0 && steps < 10000) {
    const real v_before = s.command().velocity[1];
    safety_brake(s, l, 3, kDt);
    REQUIRE(v_before - s.command().velocity[1] <=
            l.max_acceleration * kDt * (1 + 1e-6) + 4 * kUlp * 0.4);
    ++steps;
  }
  // v drops by a*dt per step: 200 steps; distance sum_{k=1}^{199} k * a dt^2 = 0.0398 m.
  CHECK(steps == 200);
  CHECK(s.command().position[1] == Approx(0.0398).epsilon(std::is_same_v<real, float> ? 1e-5 : 1e-9));
}

TEST_CASE("the workspace box stops the axis that meets it") {
  SafetyState s;
  safety_reset(s, kOrigin, kIdentity, 3);
  Limits l = tight();
  l.box_max[2] = real(0.05);
  const Setpoint ref = at_rest(0, 0, real(0.3));
  std::uint8_t flags = 0;
  for (int k = 0; k < 3000; ++k) {
    flags |= follow(s, ref, l, 3, false, kDt);
    REQUIRE(s.command().position[2] <= real(0.05));
  }
  CHECK((flags & kLimitBox) != 0);
  CHECK(s.command().position[2] == real(0.05));
  CHECK(s.command().velocity[2] == 0);
}

TEST_CASE("orientation is chased with bounded angular speed and acceleration") {
  SafetyState s;
  safety_reset(s, kOrigin, kIdentity, 3);
  const Limits l = tight();
  Setpoint ref = at_rest(0, 0, 0);
  const real half = real(0.25) * real(3.14159265358979);  // 90 deg about z
  ref.quaternion[0] = std::cos(half);
  ref.quaternion[3] = std::sin(half);
  real prev[3] = {0, 0, 0};
  for (int k = 0; k < 4000; ++k) {
    follow(s, ref, l, 3, true, kDt);
    const real* w = s.command().angular_velocity;
    REQUIRE(norm3(w) <= l.max_angular_speed * (1 + 1e-5));
    const real dw[3] = {w[0] - prev[0], w[1] - prev[1], w[2] - prev[2]};
    REQUIRE(norm3(dw) <= l.max_angular_acceleration * kDt * (1 + 1e-5));
    for (int i = 0; i < 3; ++i) prev[i] = w[i];
  }
  const real dot = s.command().quaternion[0] * ref.quaternion[0] +
                   s.command().quaternion[3] * ref.quaternion[3];
  CHECK(std::fabs(dot) == Approx(1).margin(1e-6));
}

TEST_CASE("limits are validated") {
  Limits l;
  CHECK(limits_valid(l, 3));
  l.max_speed = 0;
  CHECK_FALSE(limits_valid(l, 3));
  l = Limits{};
  l.box_min[1] = l.box_max[1];
  CHECK_FALSE(limits_valid(l, 3));
  l = Limits{};
  l.max_angular_acceleration = std::nan("");
  CHECK_FALSE(limits_valid(l, 3));
}
