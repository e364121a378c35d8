// The plant: geometry helpers, the impedance controller, sensors (truth, noise, latency),
// disturbances and determinism. Expected values come from the scene's layout and from physics
// (a gravity-compensated body floats; a spring settles at its set-point), never from the code.
#include <catch2/catch.hpp>

#include <cmath>

#include "btdmp/plant/plant.hpp"

using namespace btdmp::plant;

namespace {

constexpr double kPi = 3.14159265358979323846;

PlantConfig exact_config() {
  PlantConfig c;
  c.sensors.frame_period = 0.0;  // a frame every step, no noise, no latency
  return c;
}

void run(Plant& p, double seconds) {
  const auto n = static_cast<int>(std::lround(seconds / Plant::kDt));
  for (int i = 0; i < n; ++i) {
    p.step();
  }
}

Features make(bool s0, bool s1, bool s2, bool obs, bool shovel) {
  Features f;
  f[Feature::S0] = s0;
  f[Feature::S1] = s1;
  f[Feature::S2] = s2;
  f[Feature::OBS] = obs;
  f[Feature::SHOVEL] = shovel;
  return f;
}

// Shovel lying flat, tip at (0.5, y, z); the tracked point is 0.294 m behind the tip and
// 0.039 m above it (0.15 + 0.004 + 0.14 back, 0.035 + 0.004 up).
Pose flat_shovel(double y, double z) {
  return {Vec3(0.5, y - 0.294, z + 0.039), Quat::Identity()};
}

}  // namespace

TEST_CASE("the tip and the tracked point are related by the shovel's geometry") {
  // Tip down by 12 deg: the tracked point (0, -0.294, 0.039) from the tip, rotated about -x.
  const double a = 12.0 * kPi / 180.0;
  const Pose tip{Vec3(0.5, -0.43, 0.05), pitch_quat(a)};
  const Pose tracked = tracked_from_tip(tip);
  CHECK(tracked.p.x() == Approx(0.5));
  CHECK(tracked.p.y() == Approx(-0.43 - 0.294 * std::cos(a) + 0.039 * std::sin(a)));
  CHECK(tracked.p.z() == Approx(0.05 + 0.294 * std::sin(a) + 0.039 * std::cos(a)));
  const Pose back = tip_from_tracked(tracked);
  CHECK((back.p - tip.p).norm() < 1e-12);
  // Positive pitch tips the blade's forward axis (+y) down.
  CHECK((pitch_quat(a) * Vec3::UnitY()).z() == Approx(-std::sin(a)));
  CHECK(home_pose().p.y() == Approx(tracked.p.y()));
}

TEST_CASE("gravity compensation matches the shovel's mass: with no stiffness it floats") {
  PlantConfig c = exact_config();
  c.gains.kp = c.gains.kd = c.gains.kr = 0.0;
  c.scene.shovel = flat_shovel(-0.6, 0.25);
  Plant p(c);
  const Pose start = p.true_pose();
  run(p, 1.0);
  // Falling freely for 1 s would drop it 4.9 m; compensated, it does not move.
  CHECK((p.true_pose().p - start.p).norm() < 1e-9);
}

TEST_CASE("the impedance controller settles at the commanded pose and lags a moving one") {
  PlantConfig c = exact_config();
  c.scene.shovel = flat_shovel(-0.6, 0.25);
  Plant p(c);
  Command cmd;
  cmd.pose = {c.scene.shovel.p + Vec3(0.0, 0.02, 0.01), pitch_quat(0.1)};
  p.command(cmd);
  run(p, 1.5);
  // Gravity is compensated and nothing touches the shovel: no steady-state error.
  CHECK((p.true_pose().p - cmd.pose.p).norm() < 1e-5);
  CHECK(p.true_pose().q.angularDistance(cmd.pose.q) < 1e-4);

  // A set-point moving at 0.1 m/s without feed-forward: a spring-damper lags by kd v / kp = 5 mm.
  Command moving = cmd;
  const double v = 0.1;
  for (int i = 0; i < 1000; ++i) {
    moving.pose.p.x() = cmd.pose.p.x() + v * p.time();
    p.command(moving);
    p.step();
  }
  const double lag = moving.pose.p.x() - p.true_pose().p.x();
  CHECK(lag == Approx(50.0 / 1000.0 * v).epsilon(0.05));
}

TEST_CASE("with noise off the sensors report the truth of the scene") {
  struct Case {
    const char* what;
    Vec3 ball;
    bool obstacle, duck;
    Features expected;
  };
  const double r = scene::kBallRadius, floor = scene::kBinWall;
  const Case cases[] = {
      {"ball at S0", {0.5, -0.30, r}, false, false, make(true, false, false, false, false)},
      {"ball in S1", {0.5, 0.0, floor + r}, false, false, make(false, true, false, false, false)},
      {"ball in S2", {0.5, 0.3, floor + r}, false, false, make(false, false, true, false, false)},
      {"ball on the table", {0.5, -0.46, r}, false, false, make(false, false, false, false, false)},
      {"obstacle placed", {0.5, -0.30, r}, true, false, make(true, false, false, true, false)},
      {"duck in S1", {0.5, -0.30, r}, false, true, make(true, true, false, false, false)},
      {"duck in S1, ball in S2",
       {0.5, 0.3, floor + r},
       false,
       true,
       make(false, true, true, false, false)},
  };
  for (const auto& k : cases) {
    SECTION(k.what) {
      PlantConfig c = exact_config();
      c.scene.ball = k.ball;
      c.scene.obstacle = k.obstacle;
      c.scene.duck_in_s1 = k.duck;
      Plant p(c);
      run(p, 0.5);
      CHECK(p.features() == k.expected);
      CHECK(p.true_features() == k.expected);
      CHECK((p.ball_position() - k.ball).norm() < 1e-3);  // resting where it was put
    }
  }
  CHECK(Plant::ode_message_count() == 0);
}

TEST_CASE("a ball resting on the lifted blade reads as SHOVEL, and no station") {
  PlantConfig c = exact_config();
  c.scene.shovel = flat_shovel(-0.5, 0.15);
  // On the blade's top face (tip at z = 0.15 is its bottom: top face 4 mm higher), mid-blade.
  c.scene.ball = {0.5, -0.5 - 0.07, 0.15 + shovel::kBladeThickness + scene::kBallRadius};
  Plant p(c);
  p.command({c.scene.shovel, {}});
  run(p, 1.0);
  CHECK(p.features() == make(false, false, false, false, true));
  CHECK(p.ball_on_shovel());
  // The ball stays on the blade: still above it, within a few millimetres.
  CHECK(p.ball_position().z() > 0.15);
}

TEST_CASE("the measured pose is exact with zero noise and scattered by sigma otherwise") {
  PlantConfig c = exact_config();
  c.scene.shovel = flat_shovel(-0.6, 0.25);
  Plant exact(c);
  exact.step();
  CHECK(exact.measured_pose().p == exact.true_pose().p);
  CHECK(exact.measured_pose().q.coeffs() == exact.true_pose().q.coeffs());

  c.sensors.pos_sigma = 0.002;
  c.sensors.rot_sigma = 0.015;
  Plant noisy(c);
  const int n = 4000;
  double sp = 0, sr = 0;
  for (int i = 0; i < n; ++i) {
    noisy.step();
    const Pose m = noisy.measured_pose(), t = noisy.true_pose();
    sp += (m.p - t.p).squaredNorm();
    const double angle = m.q.angularDistance(t.q);
    sr += angle * angle;
  }
  // Per-axis Gaussian: E|e|^2 = 3 sigma^2 for both the position and the rotation vector.
  CHECK(std::sqrt(sp / (3 * n)) == Approx(0.002).epsilon(0.05));
  CHECK(std::sqrt(sr / (3 * n)) == Approx(0.015).epsilon(0.05));
}

TEST_CASE("features arrive at the camera rate, late by the configured frames, flipped on demand") {
  SECTION("frame period") {
    PlantConfig c;
    c.sensors.frame_period = 0.010;
    Plant p(c);
    int frames = 0;
    for (int i = 0; i < 1000; ++i) {
      p.step();
      frames += p.new_frame() ? 1 : 0;
    }
    CHECK(frames == 100);
  }
  SECTION("latency") {
    PlantConfig c;
    c.sensors.frame_period = 0.010;
    c.sensors.feature_latency_frames = 3;
    Plant p(c);
    run(p, 0.1);
    REQUIRE_FALSE(p.features()[Feature::OBS]);
    p.apply(Disturbance::Obstacle);
    int frames_until_seen = 0;
    while (!p.features()[Feature::OBS]) {
      p.step();
      frames_until_seen += p.new_frame() ? 1 : 0;
    }
    // Captured at the next frame, delivered three frames after that.
    CHECK(frames_until_seen == 4);
  }
  SECTION("flip probability 1 inverts every reading, 0.3 about 30 % of them") {
    PlantConfig c = exact_config();
    c.sensors.flip_prob = 1.0;
    Plant always(c);
    always.step();
    CHECK(always.features() == make(false, true, true, true, true));

    c.sensors.flip_prob = 0.3;
    Plant some(c);
    int flipped = 0, total = 0;
    for (int i = 0; i < 2000; ++i) {
      some.step();
      const Features t = some.true_features(), m = some.features();
      for (int f = 0; f < kFeatureCount; ++f) {
        flipped += t.value[f] != m.value[f] ? 1 : 0;
      }
      total += kFeatureCount;
    }
    CHECK(static_cast<double>(flipped) / total == Approx(0.3).margin(0.02));
  }
}

TEST_CASE("disturbances change the scene as named") {
  CHECK(parse_disturbance("S1-occupied") == Disturbance::S1Occupied);
  CHECK(parse_disturbance("S1-free") == Disturbance::S1Free);
  CHECK(parse_disturbance("OBS") == Disturbance::Obstacle);
  CHECK(parse_disturbance("OBS-free") == Disturbance::ObstacleFree);
  CHECK(parse_disturbance("ball-drop") == Disturbance::BallDrop);
  CHECK_FALSE(parse_disturbance("duck").has_value());
  for (auto d : {Disturbance::S1Occupied, Disturbance::S1Free, Disturbance::Obstacle,
                 Disturbance::ObstacleFree, Disturbance::BallDrop}) {
    CHECK(parse_disturbance(disturbance_name(d)) == d);
  }

  PlantConfig c = exact_config();
  Plant p(c);
  p.schedule(Disturbance::S1Occupied, 0.2);
  p.schedule(Disturbance::Obstacle, 0.1);
  p.schedule(Disturbance::S1Free, 1.5);
  p.schedule(Disturbance::ObstacleFree, 1.6);
  p.schedule(Disturbance::BallDrop, 1.7);
  run(p, 0.099);
  CHECK_FALSE(p.obstacle_present());
  run(p, 0.002);
  CHECK(p.obstacle_present());
  CHECK_FALSE(p.duck_position().has_value());
  run(p, 1.0);  // the duck fell into S1 and rests there
  REQUIRE(p.duck_position().has_value());
  CHECK(scene::kS1Volume.contains(*p.duck_position()));
  CHECK(p.features() == make(true, true, false, true, false));
  run(p, 0.5);  // S1 emptied at 1.5 s, obstacle removed at 1.6 s
  CHECK_FALSE(p.duck_position().has_value());
  CHECK(p.features() == make(true, false, false, false, false));
  run(p, 0.3);  // ball knocked off at 1.7 s: it rests at the drop spot, outside every station
  CHECK((p.ball_position() - scene::kDropSpot.vec()).norm() < 1e-3);
  CHECK(p.features() == make(false, false, false, false, false));
  CHECK(Plant::ode_message_count() == 0);
}

TEST_CASE("the same configuration and commands give bit-identical states") {
  auto trace = [](std::uint64_t seed) {
    PlantConfig c;
    c.seed = seed;
    c.sensors.pos_sigma = 0.002;
    c.sensors.rot_sigma = 0.015;
    c.sensors.flip_prob = 0.05;
    c.scene.duck_in_s1 = true;
    Plant p(c);
    std::vector<double> out;
    Command cmd{home_pose(), {}};
    for (int i = 0; i < 2000; ++i) {
      cmd.pose.p.y() = home_pose().p.y() + 0.05 * std::sin(0.003 * i);  // push against the ball
      cmd.pose.p.z() = home_pose().p.z() - 0.06 * std::sin(0.0015 * i);
      p.command(cmd);
      p.step();
      const Pose m = p.measured_pose();
      out.insert(out.end(), {m.p.x(), m.p.y(), m.p.z(), m.q.w(), p.ball_position().x(),
                             p.ball_position().y(), p.ball_position().z()});
      for (bool f : p.features().value) {
        out.push_back(f ? 1.0 : 0.0);
      }
    }
    return out;
  };
  const auto a = trace(7), b = trace(7), other = trace(8);
  CHECK(a == b);
  CHECK(a != other);
}

TEST_CASE("with latency the frames before t = 0 are captures of their own, not copies") {
  // Latency 3 frames, flips 50 %: the features delivered at t = 0 and the two frames after it
  // are the pipeline's pre-start frames. Copies of frame 0 would make the three readings equal
  // in every seed; independent captures differ in a feature with probability 1/2 per pair.
  int differ = 0, pairs = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    PlantConfig c;
    c.seed = seed;
    c.sensors.frame_period = 0.010;
    c.sensors.feature_latency_frames = 3;
    c.sensors.flip_prob = 0.5;
    Plant p(c);
    Features previous = p.features();
    for (int frame = 0; frame < 2;) {
      p.step();
      if (!p.new_frame()) continue;
      ++frame;
      for (int f = 0; f < kFeatureCount; ++f) {
        differ += p.features().value[f] != previous.value[f] ? 1 : 0;
        ++pairs;
      }
      previous = p.features();
    }
  }
  // 400 pairs, half expected to differ: 200 +- 3 sigma (30).
  CHECK(pairs == 400);
  CHECK(differ > 150);
  CHECK(differ < 250);
}

// S0's back stop: 1 cm thick, 1.5 cm tall, its face at y = kS0Y + 0.045 = -0.255. A ball
// (r = 3.35 cm) resting on the table touches the stop's top edge at a horizontal distance of
// sqrt(r^2 - (r - 0.015)^2) = 2.79 cm from the face, i.e. its centre at y = -0.2829 or below.
TEST_CASE("a ball start inside S0's back stop rests against it and stays in S0") {
  const double r = scene::kBallRadius;
  const double touch = -0.255 - std::sqrt(r * r - (r - 0.015) * (r - 0.015));
  for (const double y : {-0.2805, -0.275}) {  // 2.4 and 7.9 mm into the stop
    PlantConfig c = exact_config();
    c.scene.shovel = flat_shovel(-0.6, 0.25);
    c.scene.ball = Vec3(0.49, y, r);
    Plant p(c);
    INFO("start y = " << y);
    CHECK(p.ball_position().y() == Approx(touch - 0.001).margin(1e-9));  // 1 mm clear
    CHECK(p.ball_position().x() == Approx(0.49));
    run(p, 1.0);
    CHECK(p.true_features()[Feature::S0]);
    CHECK(std::abs(p.ball_position().y() - (touch - 0.001)) < 0.003);
  }
  // A start clear of the stop, as every ideal-profile start (+-1 cm) is, is kept exactly.
  PlantConfig c = exact_config();
  c.scene.ball = Vec3(0.51, scene::kS0Y + 0.01, r);
  const Plant p(c);
  CHECK(p.ball_position() == c.scene.ball);
}
