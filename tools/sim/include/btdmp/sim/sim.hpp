// The simulator: the runtime controller (linked in-process) driving the ODE plant of the scoop
// scene at 1 kHz. One trial = one scenario (O1, O2, O3), one seed, optional scheduled
// disturbances; the result says whether the ball ended in the bin the final scene asks for, why
// not, which actions ran, and how closely the arm tracked the commands. docs/sim.md describes
// the cycle, the end of a trial, the DROPPED feature and the measured figures.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "btdmp/learn/model.hpp"
#include "btdmp/plant/plant.hpp"
#include "btdmp/plant/profile.hpp"
#include "btdmp/plant/teacher.hpp"
#include "btdmp/rt/controller.hpp"

namespace btdmp::gen {
class RuntimeTables;
}

namespace btdmp::sim {

// Bad input to the simulator (a malformed disturbance, a feature the plant lacks, a model the
// runtime rejects). what() is one line naming the problem.
class SimError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The engineered feature the application computes (docs/editing.md, docs/sim.md).
inline constexpr std::string_view kDroppedFeature = "DROPPED";

// What the runtime tables do not carry: index -> name of features and actions.
struct ModelNames {
  std::vector<std::string> features;
  std::vector<std::string> actions;
};

// A learned model ready to run: flattened to the runtime's tables in this build's scalar.
class SimModel {
 public:
  explicit SimModel(const learn::LearnedModel& model);  // throws gen::GenError
  ~SimModel();
  SimModel(const SimModel&) = delete;
  SimModel& operator=(const SimModel&) = delete;
  const rt::Model& model() const;
  const ModelNames& names() const { return names_; }

 private:
  std::unique_ptr<gen::RuntimeTables> tables_;
  ModelNames names_;
};

struct ScheduledDisturbance {
  plant::Disturbance kind;
  double at;  // s of simulated time
  bool operator==(const ScheduledDisturbance&) const = default;
};
// "KIND@SECONDS", e.g. "S1-occupied@1.0". Throws SimError naming the string.
ScheduledDisturbance parse_disturbance_spec(std::string_view spec);

// One control cycle as seen after the plant stepped (for --trace).
struct StepRecord {
  double t;                // s, after the step
  plant::Pose commanded;   // the controller's output for this step
  plant::Pose actual;      // true pose of the tracked point after the step
  plant::Vec3 ball;        // ball centre (for reading a trace, not an input of the controller)
  int action;              // action index playing, -1 when holding
  const double* features;  // the model's features this cycle (ModelNames order); valid in the call
};

struct TrialConfig {
  plant::Scenario scenario = plant::Scenario::O1;  // O1, O2 or O3: the starting scene
  std::uint64_t seed = 1;
  std::vector<ScheduledDisturbance> disturbances;
  double time_limit = 30.0;   // s of simulated time
  double settle = 1.0;        // s the root must stay Success (and the ball at rest) to end
  double ball_jitter = 0.01;  // m, ball start + U(-j, j) in x and y
  double flip_prob = 0.0;     // per frame and feature; pose noise is the teacher's tracker's
  // The tracker's pose noise and feature latency (plant::profile_sensors of the seed); the
  // profile's flips and ball spread are flip_prob and ball_jitter above (apply_profile).
  plant::Profile profile = plant::Profile::Ideal;
  // s: the controller's end hold (rt::Config::end_hold_us): the last DMP of a chain keeps
  // playing this long before the action succeeds, so that a state change the camera reports
  // after the DMP's end still switches the branch. Unset (the default): default_end_hold of the
  // model and the profile. Set: exactly this, 0 = no hold; at most 10 s.
  std::optional<double> end_hold;
  std::function<void(const StepRecord&)> on_step;  // called every cycle when set
  // Called every cycle right after rt::step, with the controller's configuration and exactly what
  // it read and wrote: enough to replay the controller alone (bench/learned_cycle_driver).
  std::function<void(const rt::Config&, const rt::Inputs&, const rt::Outputs&)> on_cycle;
};

// "O1", "O2", "O3"; throws SimError "unknown scenario 'X' (O1, O2, O3)".
plant::Scenario parse_trial_scenario(std::string_view name);

// Sets the profile, and flip_prob and ball_jitter to the profile's (ideal: the defaults above).
void apply_profile(TrialConfig& config, plant::Profile profile);

// The end hold (s) a trial uses unless TrialConfig::end_hold is set: how long a state change
// that happens as an action's last DMP ends can take to reach the tree, so that the action is
// halted by it instead of succeeding on the old view and being started again from its own goal
// (docs/controller.md, "End hold"):
//   max(0.1 s, the model's largest debounce time + the profile's largest feature latency + one
//       camera frame period)
// A change waits up to one frame for the next capture, is delivered the latency later, and then
// must persist for the debounce time. 0.1 s (three frames at 30 Hz) is the floor that the ideal
// profile has always used. Ideal sensors, any model without debounce: 0.1 s; realistic sensors
// (latency up to 2 frames) with a 66 ms debounce: 0.066 + 3 / 30 = 0.166 s.
double default_end_hold(const rt::Model& model, plant::Profile profile);

struct TrialResult {
  std::uint64_t seed = 0;
  bool success = false;
  std::string reason;     // empty on success: timeout, bt-failure, fault:<code>, the ball's outcome
  double duration = 0.0;  // s simulated
  std::vector<std::string> actions;  // every action started, in order (repeats when re-started)
  // Per step while an action plays (not while holding): commanded vs true pose after the step.
  std::vector<double> translation_error;  // |commanded - true| position, m
  std::vector<double> orientation_error;  // angle between commanded and true orientation, rad
  bool operator==(const TrialResult&) const = default;
};

// Runs one trial. Throws SimError when a model feature is neither a plant feature nor DROPPED,
// the model does not command a 3-D position with orientation, or the runtime rejects it.
TrialResult run_trial(const rt::Model& model, const ModelNames& names, const TrialConfig& config);

// ---- The pieces of a trial, shared by run_trial and by `btdmp armsim` (the plant behind CAN) --

// A controller sized from the model it runs (rt::required_capacity), in caller-provided
// storage: no compile-time maximum to zero per trial.
struct HostController {
  rt::ControllerCore core{};
  std::vector<rt::NodeState> nodes;
  rt::Trace<256> trace{};
  rt::FeatureFilterStorage<rt::kMaxFeatures> filter{};

  rt::InitResult init(const rt::Model& model, const rt::Config& config);
  rt::StepResult step(const rt::Inputs& in, rt::Outputs& out) { return rt::step(core, in, out); }
};
// Initialises `c`; throws SimError naming what the runtime rejects.
void init_controller(HostController& c, const rt::Model& model, const rt::Config& config);

// The plant command an output asks for: pose, and its velocities as feed-forward.
plant::Command command_from(const rt::Outputs& out);
// What the end rules read of the controller after a cycle.
struct CycleReport {
  plant::Command command;  // applied to the plant for the cycle
  rt::Status status = rt::Status::Idle;
  std::string fault;  // empty = none; else its code ("stale-input", ...)
  std::uint16_t active_action = rt::kNoAction;
};

struct SceneImpl;

// The scene of one trial, stepped by whoever runs the controller: the plant with its disturbance
// schedule, the model's features mapped by name onto plant features (and DROPPED), the camera's
// clock, the end rules and the success judge. run_trial drives it with an in-process controller,
// `btdmp armsim` with the frames of a controller on CAN.
class TrialScene {
 public:
  // Throws SimError like run_trial.
  TrialScene(const rt::Model& model, const ModelNames& names, const TrialConfig& config);
  ~TrialScene();
  TrialScene(const TrialScene&) = delete;
  TrialScene& operator=(const TrialScene&) = delete;

  // The controller configuration of the trial: 1 kHz, the camera's watchdog, the end hold.
  const rt::Config& controller_config() const;
  // The controller's inputs now: the arm's encoders, the model's features, the plant clock and
  // the camera's stamp.
  const rt::Inputs& sample();
  // Commands the plant, steps it `steps` times (1 ms each), records the cycle; returns why the
  // trial ends, or nothing while it goes on.
  std::optional<std::string> advance(const CycleReport& cycle, int steps = 1);
  // The result of a trial that ended for `reason` (empty = judged a success).
  TrialResult finish(const std::string& reason);
  const plant::Plant& plant() const;

 private:
  std::unique_ptr<SceneImpl> impl_;
};

struct ErrorStats {
  double median = 0.0;
  double std = 0.0;  // population standard deviation (divides by n)
  bool operator==(const ErrorStats&) const = default;
};
ErrorStats error_stats(std::vector<double> values);  // zeros for an empty series

struct Summary {
  int trials = 0;
  int successes = 0;
  double success_rate = 0.0;
  ErrorStats translation, orientation;  // over every step of every trial
};
Summary summarize(const std::vector<TrialResult>& results);

}  // namespace btdmp::sim
