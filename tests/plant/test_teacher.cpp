// The scripted teacher: success over 100 seeds per scenario (the bar is 99), determinism,
// the condition sequence each scenario must show by its design, and the CSV format of
// docs/plant.md.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "btdmp/plant/teacher.hpp"

using namespace btdmp::plant;

namespace {

TeacherConfig with_seed(std::uint64_t seed) {
  TeacherConfig c;
  c.seed = seed;
  return c;
}

TeacherConfig exact(std::uint64_t seed) {
  TeacherConfig c = with_seed(seed);
  c.sensors.pos_sigma = c.sensors.rot_sigma = 0.0;
  return c;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string field;
  while (std::getline(ss, field, ',')) {
    out.push_back(field);
  }
  return out;
}

}  // namespace

TEST_CASE("the teacher succeeds in at least 99 of 100 seeds per scenario") {
  for (Scenario s : kScenarios) {
    int ok = 0;
    std::string failures;
    for (std::uint64_t seed = 1; seed <= 100; ++seed) {
      const Demo d = run_teacher(s, with_seed(seed));
      ok += d.success ? 1 : 0;
      if (!d.success) {
        failures += " seed " + std::to_string(seed) + ": " + d.failure + ";";
      }
    }
    INFO(scenario_name(s) << ": " << ok << "/100" << failures);
    CHECK(ok >= 99);
  }
  CHECK(Plant::ode_message_count() == 0);
}

TEST_CASE("the same seed records a bit-identical demonstration, another seed a different one") {
  const Demo a = run_teacher(Scenario::O1, with_seed(5));
  const Demo b = run_teacher(Scenario::O1, with_seed(5));
  const Demo c = run_teacher(Scenario::O1, with_seed(6));
  REQUIRE(a.samples.size() == b.samples.size());
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    CHECK(a.samples[i].t == b.samples[i].t);
    CHECK(a.samples[i].pose.p == b.samples[i].pose.p);
    CHECK(a.samples[i].pose.q.coeffs() == b.samples[i].pose.q.coeffs());
    CHECK(a.samples[i].features == b.samples[i].features);
  }
  CHECK(demo_csv(a, all_features()) == demo_csv(b, all_features()));
  CHECK(demo_csv(a, all_features()) != demo_csv(c, all_features()));
}

TEST_CASE("each scenario shows the conditions its design implies, without flicker") {
  // From the scene: O1 and O3 take the ball from S0 onto the shovel, tip it off (for a moment it
  // is nowhere: falling) and it lands in S1; O2 the same into S2 with the duck in S1 throughout;
  // O3 has the obstacle throughout; the sweep pushes a ball lying on the table into S0 without
  // ever lifting it. Each state appears once, in this order (vectors are S0 S1 S2 OBS SHOVEL).
  struct Expect {
    Scenario s;
    std::vector<std::string> sequence;
  };
  const Expect expects[] = {{Scenario::O1, {"10000", "00001", "00000", "01000"}},
                            {Scenario::O2, {"11000", "01001", "01000", "01100"}},
                            {Scenario::O3, {"10010", "00011", "00010", "01010"}},
                            {Scenario::Sweep, {"00000", "10000"}}};
  for (const auto& e : expects) {
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
      const Demo d = run_teacher(e.s, exact(seed));
      INFO(scenario_name(e.s) << " seed " << seed);
      REQUIRE(d.success);
      std::vector<std::string> seen;
      for (const auto& smp : d.samples) {
        std::string v;
        for (bool b : smp.features.value) {
          v += b ? '1' : '0';
        }
        if (seen.empty() || seen.back() != v) {
          seen.push_back(v);
        }
      }
      CHECK(seen == e.sequence);
    }
  }
}

TEST_CASE("the recorded pose is the tracked point as the tracker sees it") {
  const Demo d = run_teacher(Scenario::O2, exact(11));
  REQUIRE(d.success);
  // Noise off: the measured pose is the true one.
  for (std::size_t i = 0; i < d.samples.size(); ++i) {
    CHECK((d.samples[i].pose.p - d.true_poses[i].p).norm() < 1e-12);
  }
  // It starts at rest at the home pose: tip (0.5, -0.43, 0.05) pitched 12 deg; the tracked point
  // is (0, -0.294, 0.039) from the tip in the shovel frame.
  const double a = 12.0 * 3.14159265358979323846 / 180.0;
  const Vec3 home(0.5, -0.43 - 0.294 * std::cos(a) + 0.039 * std::sin(a),
                  0.05 + 0.294 * std::sin(a) + 0.039 * std::cos(a));
  CHECK((d.samples.front().pose.p - home).norm() < 1e-9);
  // The impedance controller lags the teacher's command, by millimetres, not centimetres.
  double worst = 0.0;
  for (std::size_t i = 0; i < d.samples.size(); ++i) {
    worst = std::max(worst, (d.commanded_poses[i].p - d.true_poses[i].p).norm());
  }
  CHECK(worst > 2e-4);
  CHECK(worst < 0.01);
}

TEST_CASE("timing varies by at most 10 % and the frames come at the camera rate") {
  double shortest = 1e9, longest = 0.0;
  const Script nominal = nominal_script(Scenario::O1);
  double nominal_duration = 0.0;
  for (const auto& v : nominal.via) {
    nominal_duration += v.duration;
  }
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const Demo d = run_teacher(Scenario::O1, exact(seed));
    shortest = std::min(shortest, d.duration);
    longest = std::max(longest, d.duration);
    for (std::size_t i = 1; i < d.samples.size(); ++i) {
      CHECK(d.samples[i].t - d.samples[i - 1].t == Approx(0.033));  // 33 steps of 1 ms
    }
  }
  CHECK(shortest >= 0.9 * nominal_duration);
  CHECK(longest <= 1.1 * nominal_duration);
  CHECK(longest > shortest);
}

TEST_CASE("the CSV has the header of docs/plant.md and one row per frame") {
  const Demo d = run_teacher(Scenario::O3, with_seed(2));
  const std::string csv = demo_csv(d, all_features());
  std::stringstream in(csv);
  std::string line;
  REQUIRE(std::getline(in, line));
  CHECK(line == "t,x,y,z,qw,qx,qy,qz,S0,S1,S2,OBS,SHOVEL");
  std::size_t rows = 0;
  double last_t = -1.0;
  while (std::getline(in, line)) {
    const auto f = split(line);
    REQUIRE(f.size() == 13);
    const double t = std::stod(f[0]);
    CHECK(t > last_t);
    last_t = t;
    double n2 = 0.0;
    for (std::size_t k = 4; k < 8; ++k) {
      n2 += std::stod(f[k]) * std::stod(f[k]);
    }
    CHECK(std::sqrt(n2) == Approx(1.0).margin(1e-5));
    for (std::size_t k = 8; k < 13; ++k) {
      CHECK((f[k] == "0" || f[k] == "1"));
    }
    // Values are the samples', to the printed precision.
    CHECK(std::stod(f[2]) == Approx(d.samples[rows].pose.p.y()).margin(1e-6));
    ++rows;
  }
  CHECK(rows == d.samples.size());

  const auto cols = parse_columns("S0,OBS");
  REQUIRE(cols.has_value());
  std::stringstream sub(demo_csv(d, *cols));
  REQUIRE(std::getline(sub, line));
  CHECK(line == "t,x,y,z,qw,qx,qy,qz,S0,OBS");
  CHECK_FALSE(parse_columns("S0,DUCK").has_value());
}

TEST_CASE("the obstacle blocks O1's motion and O3's motion clears it") {
  TeacherConfig c = with_seed(4);
  c.obstacle = true;
  const Demo o1 = run_teacher(Scenario::O1, c);
  CHECK(o1.contacts.shovel_hit_obstacle);
  CHECK_FALSE(o1.success);
  const Demo o3 = run_teacher(Scenario::O3, with_seed(4));
  CHECK_FALSE(o3.contacts.shovel_hit_obstacle);
  CHECK(o3.success);
}

TEST_CASE("O2's high carry clears the obstacle: S1 occupied and the obstacle standing") {
  // O2 carries at tip z 0.30 m, like O3, so that its motion serves also when the obstacle stands
  // in front of the occupied S1 (the paper's "O3 + S1 occupied -> O2").
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    TeacherConfig c = with_seed(seed);
    c.obstacle = true;
    const Demo o2 = run_teacher(Scenario::O2, c);
    INFO("seed " << seed << ": " << o2.failure);
    CHECK_FALSE(o2.contacts.shovel_hit_obstacle);
    CHECK(o2.success);
    // The override did put the obstacle in the scene, throughout.
    bool obstacle_seen = !o2.samples.empty();
    for (const auto& smp : o2.samples) {
      obstacle_seen = obstacle_seen && smp.features[Feature::OBS];
    }
    CHECK(obstacle_seen);
  }
}

TEST_CASE("ball_outcome accepts a ball resting in the target and names what is wrong otherwise") {
  PlantConfig c;
  c.scene.ball = {0.5, 0.0, scene::kBinWall + scene::kBallRadius};  // resting in S1
  Plant p(c);
  for (int i = 0; i < 200; ++i) {
    p.step();
  }
  CHECK(ball_outcome(p, scene::kS1Volume).empty());
  CHECK(ball_outcome(p, scene::kS2Volume).rfind("ball not in S2", 0) == 0);
  CHECK(ball_outcome(p, scene::kS0Volume).rfind("ball not in S0", 0) == 0);
}
