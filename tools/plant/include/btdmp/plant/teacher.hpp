// The scripted teacher: a person with a tracked shovel. For each scenario it moves the tip of the
// shovel through via-points (minimum-jerk position, slerp orientation, random timing and
// placement), drives the plant's impedance controller with the resulting pose of the tracked
// point, and records what a 30 Hz tracker sees: the measured pose of the tracked point and the
// condition features. Via-points and outcomes are documented in docs/plant.md.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "btdmp/plant/plant.hpp"

namespace btdmp::plant {

enum class Scenario : std::uint8_t {
  O1,     // ball from S0 to S1
  O2,     // ball from S0 to S2; the duck sits in S1 from the start
  O3,     // ball from S0 to S1 over the obstacle standing in front of S1
  Sweep,  // ball lying on the table in front of S0, pushed back into S0
};
inline constexpr Scenario kScenarios[] = {Scenario::O1, Scenario::O2, Scenario::O3,
                                          Scenario::Sweep};
std::optional<Scenario> parse_scenario(std::string_view name);  // "O1", "O2", "O3", "sweep"
std::string_view scenario_name(Scenario s);

// One via-point of the tip: reached `duration` seconds after the previous one.
struct ViaPoint {
  Vec3 tip;
  double pitch;     // rad, positive = tip down
  double duration;  // s
  bool contact;     // the tip is pressed on the table here: placement jitter is horizontal only
};

// The nominal motion of a scenario (before random variation) and its start configuration.
struct Script {
  Scenario scenario;
  Pose start_tip;
  std::vector<ViaPoint> via;
  Vec3 ball_start;
  bool obstacle;
  bool duck_in_s1;
};
Script nominal_script(Scenario s);

struct TeacherConfig {
  std::uint64_t seed = 1;
  double timing_jitter = 0.10;  // each segment's duration scaled by 1 + U(-j, j)
  double via_jitter = 0.005;    // m, U(-j, j) per axis (horizontal only on contact via-points)
  double ball_jitter = 0.01;    // m, U(-j, j) in x and y
  // The tracker: ArUco-like pose noise on by default (the low end of ArUco's 1-3 mm and
  // 0.01-0.02 rad, which the learner's default DTW threshold of 3 mm sits above), features exact.
  SensorConfig sensors = {1.0 / 30.0, 0.0, 0, 0, 0.001, 0.01};
  ImpedanceGains gains;
  // Override the scenario's scene, e.g. to see O1's motion run into the obstacle.
  std::optional<bool> obstacle;
  std::optional<bool> duck_in_s1;
};

struct DemoSample {
  double t;
  Pose pose;  // measured pose of the tracked point
  Features features;
};

struct Demo {
  Scenario scenario = Scenario::O1;
  std::uint64_t seed = 0;
  std::vector<DemoSample> samples;
  bool success = false;
  std::string failure;  // empty on success
  Vec3 ball_final = Vec3::Zero();
  double duration = 0.0;
  ContactLog contacts;  // what the shovel touched
  // At every frame, for tests and tracking statistics (not written to the CSV): the true pose of
  // the tracked point and the pose commanded to the impedance controller.
  std::vector<Pose> true_poses;
  std::vector<Pose> commanded_poses;
};

// Runs one demonstration to its end and judges it: the ball must rest in the scenario's target
// (S1, S2, S1, S0), the shovel must not have touched the obstacle, and a duck that sat in S1 must
// still sit there.
Demo run_teacher(Scenario s, const TeacherConfig& config);

// Empty when the ball rests in `target` (e.g. scene::kS1Volume): inside it, not held, slower than
// 5 cm/s, and the shovel never touched the obstacle; otherwise why not. The teacher's success test,
// for a simulator to judge its trials the same way.
std::string ball_outcome(const Plant& plant, const Box& target);

// The demonstration as CSV (docs/plant.md, "Demonstration CSV"): header
// t,x,y,z,qw,qx,qy,qz,<columns>; features as 0/1.
std::string demo_csv(const Demo& demo, const std::vector<Feature>& columns);
std::vector<Feature> all_features();
// Parses "S0,S1,OBS" into features; nullopt on an unknown name.
std::optional<std::vector<Feature>> parse_columns(std::string_view list);

}  // namespace btdmp::plant
