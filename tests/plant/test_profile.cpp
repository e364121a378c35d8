// Sensor profiles: ideal is today's teacher exactly, realistic has the figures of the issue
// (3 mm / 0.03 rad, latency 1-2 frames per trial, 1 % flips, ball +-2 cm) and the teacher still
// succeeds under it.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "btdmp/plant/profile.hpp"
#include "btdmp/plant/rng.hpp"
#include "btdmp/plant/teacher.hpp"

using namespace btdmp::plant;

namespace {

bool same_sensors(const SensorConfig& a, const SensorConfig& b) {
  return a.frame_period == b.frame_period && a.flip_prob == b.flip_prob &&
         a.feature_latency_frames == b.feature_latency_frames &&
         a.pose_latency_frames == b.pose_latency_frames && a.pos_sigma == b.pos_sigma &&
         a.rot_sigma == b.rot_sigma;
}

}  // namespace

TEST_CASE("profile: names parse both ways, anything else is rejected") {
  CHECK(parse_profile("ideal") == Profile::Ideal);
  CHECK(parse_profile("realistic") == Profile::Realistic);
  CHECK_FALSE(parse_profile("Realistic").has_value());
  CHECK_FALSE(parse_profile("").has_value());
  CHECK(profile_name(Profile::Ideal) == "ideal");
  CHECK(profile_name(Profile::Realistic) == "realistic");
}

TEST_CASE("profile: ideal is the teacher's defaults, the same demonstration bit for bit") {
  const TeacherConfig t;
  for (std::uint64_t seed : {1, 7, 12345}) {
    const TeacherConfig c = profile_teacher(Profile::Ideal, seed);
    CHECK(c.seed == seed);
    CHECK(same_sensors(c.sensors, t.sensors));
    CHECK(same_sensors(profile_sensors(Profile::Ideal, seed), t.sensors));
    CHECK(c.ball_jitter == t.ball_jitter);
    CHECK(c.timing_jitter == t.timing_jitter);
    CHECK(c.via_jitter == t.via_jitter);
  }
  TeacherConfig plain;
  plain.seed = 3;
  const Demo a = run_teacher(Scenario::O1, plain);
  const Demo b = run_teacher(Scenario::O1, profile_teacher(Profile::Ideal, 3));
  CHECK(demo_csv(a, all_features()) == demo_csv(b, all_features()));
}

TEST_CASE("profile: realistic has the issue's figures, the latency 1 or 2 frames per trial") {
  const ProfileSpec r = profile_spec(Profile::Realistic);
  CHECK(r.pos_sigma == 0.003);
  CHECK(r.rot_sigma == 0.03);
  CHECK(r.flip_prob == 0.01);
  CHECK(r.latency_min_frames == 1);
  CHECK(r.latency_max_frames == 2);
  CHECK(r.ball_jitter == 0.02);
  int ones = 0, twos = 0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    const SensorConfig s = profile_sensors(Profile::Realistic, seed);
    CHECK(s.pos_sigma == 0.003);
    CHECK(s.rot_sigma == 0.03);
    CHECK(s.flip_prob == 0.01);
    CHECK(s.frame_period == TeacherConfig{}.sensors.frame_period);
    ones += s.feature_latency_frames == 1 ? 1 : 0;
    twos += s.feature_latency_frames == 2 ? 1 : 0;
    // Drawn from the seed alone: the same trial gets the same latency.
    CHECK(profile_sensors(Profile::Realistic, seed).feature_latency_frames ==
          s.feature_latency_frames);
  }
  CHECK(ones + twos == 200);
  // Uniform over two values: 100 +- 3 binomial sigmas (7.1).
  CHECK(ones > 78);
  CHECK(twos > 78);
  // Independent of the plant's sensor stream (seed ^ the golden ratio, plant_impl.hpp): the
  // latency must not follow from that stream's first number, which decides the first frame's
  // first flip. Over 2000 seeds the two agree about half the time (1000 +- 3 sigmas of 22.4).
  int agree = 0;
  for (std::uint64_t seed = 1; seed <= 2000; ++seed) {
    Rng sensors(seed ^ 0x9e3779b97f4a7c15ULL);
    const bool low = sensors.uniform() < 0.5;
    agree += low == (profile_sensors(Profile::Realistic, seed).feature_latency_frames == 1);
  }
  CHECK(agree > 933);
  CHECK(agree < 1067);
  // Seed 1, the committed realistic demos' seed, keeps its latency of 1 frame.
  CHECK(profile_sensors(Profile::Realistic, 1).feature_latency_frames == 1);
  const TeacherConfig c = profile_teacher(Profile::Realistic, 5);
  CHECK(c.seed == 5);
  CHECK(c.ball_jitter == 0.02);
}

TEST_CASE("profile: the realistic tracker's error is 3 mm per axis") {
  const Demo d = run_teacher(Scenario::O2, profile_teacher(Profile::Realistic, 11));
  REQUIRE(d.success);
  double sum2 = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < d.samples.size(); ++i) {
    const Vec3 e = d.samples[i].pose.p - d.true_poses[i].p;
    sum2 += e.squaredNorm();
    n += 3;
  }
  // Over ~3 x 300 Gaussian draws the sample sigma is within a few percent of 3 mm.
  const double sigma = std::sqrt(sum2 / static_cast<double>(n));
  CHECK(sigma == Approx(0.003).epsilon(0.1));
}

TEST_CASE("profile: the teacher succeeds in at least 99 of 100 seeds per scenario, realistic") {
  for (Scenario s : kScenarios) {
    int ok = 0;
    std::string failures;
    for (std::uint64_t seed = 1; seed <= 100; ++seed) {
      const Demo d = run_teacher(s, profile_teacher(Profile::Realistic, seed));
      ok += d.success ? 1 : 0;
      if (!d.success) failures += " seed " + std::to_string(seed) + ": " + d.failure + ";";
    }
    INFO(scenario_name(s) << ": " << ok << "/100" << failures);
    CHECK(ok >= 99);
  }
}
