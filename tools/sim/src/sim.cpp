// One trial: the runtime controller against the ODE plant at 1 kHz (docs/sim.md).
#include "btdmp/sim/sim.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <optional>

#include "btdmp/gen/tables.hpp"
#include "btdmp/plant/rng.hpp"
#include "btdmp/rt/controller.hpp"

namespace btdmp::sim {
namespace {

constexpr double kBallAtRest = 0.05;  // m/s, as ball_outcome judges it

// Where each model feature comes from: a plant feature, or DROPPED.
struct FeatureSource {
  bool dropped = false;
  plant::Feature plant_feature = plant::Feature::S0;
};

std::vector<FeatureSource> map_features(const std::vector<std::string>& names) {
  if (names.size() > rt::kMaxFeatures) {
    throw SimError("model has " + std::to_string(names.size()) +
                   " features; the runtime reads at most " + std::to_string(rt::kMaxFeatures));
  }
  std::vector<FeatureSource> map;
  for (const std::string& name : names) {
    if (name == kDroppedFeature) {
      map.push_back({true, plant::Feature::S0});
      continue;
    }
    const auto* it = std::find(plant::kFeatureNames.begin(), plant::kFeatureNames.end(), name);
    if (it == plant::kFeatureNames.end()) {
      throw SimError("model feature '" + name +
                     "' is not provided by the plant (S0 S1 S2 OBS SHOVEL, or DROPPED)");
    }
    map.push_back({false, static_cast<plant::Feature>(it - plant::kFeatureNames.begin())});
  }
  return map;
}

// The plant commands the tracked point's position and orientation; nothing else fits.
void check_pose(const rt::Model& model) {
  if (model.dmp_count == 0) throw SimError("model has no DMP");
  const rt::DmpSpec& d = model.dmps[0];
  if (d.pos_dims != 3 || !d.has_orientation) {
    throw SimError("model commands " + std::to_string(d.pos_dims) + " position dimensions" +
                   (d.has_orientation ? " with" : " without") +
                   " orientation; the plant needs 3 with orientation");
  }
}

// DROPPED, from what a camera sees of the ball: it lies on the table (centre at most 2 mm above
// resting height), outside S0, S1 and S2, and not on the shovel. Latched, so that a recovery
// branch is not halted the moment its motion starts moving the ball; cleared when S0 reports
// an object again.
class DroppedDetector {
 public:
  void update(const plant::Plant& p) {
    if (p.features()[plant::Feature::S0]) {
      latched_ = false;
      return;
    }
    const plant::Vec3 b = p.ball_position();
    const bool on_table = b.z() <= plant::scene::kBallRadius + 0.002;
    const bool in_station = plant::scene::kS0Volume.contains(b) ||
                            plant::scene::kS1Volume.contains(b) ||
                            plant::scene::kS2Volume.contains(b);
    latched_ = latched_ || (on_table && !in_station && !p.ball_on_shovel());
  }
  bool value() const { return latched_; }

 private:
  bool latched_ = false;
};

plant::PlantConfig plant_config(const TrialConfig& c) {
  const plant::Script script = plant::nominal_script(c.scenario);
  plant::Rng rng(c.seed);
  const double dx = rng.uniform(-c.ball_jitter, c.ball_jitter);
  const double dy = rng.uniform(-c.ball_jitter, c.ball_jitter);
  plant::PlantConfig pc;
  pc.seed = c.seed;
  pc.sensors = plant::profile_sensors(c.profile, c.seed);  // ideal: the teacher's 1 mm, 0.01 rad
  pc.sensors.flip_prob = c.flip_prob;
  pc.scene.ball = script.ball_start + plant::Vec3(dx, dy, 0.0);
  pc.scene.obstacle = script.obstacle;
  pc.scene.duck_in_s1 = script.duck_in_s1;
  pc.scene.shovel = plant::tracked_from_tip(script.start_tip);
  return pc;
}

std::uint64_t micros(double seconds) {
  return static_cast<std::uint64_t>(std::llround(seconds * 1e6));
}

// The controller's clock and the camera's stamps, in µs. The stamp is when the frame now
// delivered was captured (latency frames before the latest capture).
class Clock {
 public:
  explicit Clock(const plant::SensorConfig& s)
      : frame_us_(micros(std::max(s.frame_period, plant::Plant::kDt))),
        latency_(static_cast<std::uint64_t>(std::max(s.feature_latency_frames, 0))) {}
  void after_step(const plant::Plant& p) {
    if (p.new_frame()) last_frame_us_ = micros(p.time());
  }
  std::uint64_t stamp() const {
    const std::uint64_t back = latency_ * frame_us_;
    return last_frame_us_ > back ? last_frame_us_ - back : 0;
  }
  // Frames are up to a period plus the latency old; one more period of margin.
  std::uint32_t watchdog() const { return static_cast<std::uint32_t>((latency_ + 2) * frame_us_); }

 private:
  std::uint64_t frame_us_;
  std::uint64_t latency_;
  std::uint64_t last_frame_us_ = 0;
};

void fill_inputs(const plant::Plant& p, const std::vector<FeatureSource>& map,
                 const DroppedDetector& dropped, const Clock& clock, rt::Inputs& in) {
  in.now_us = micros(p.time());
  in.stamp_us = clock.stamp();
  const plant::Pose pose = p.true_pose();  // the arm's encoders
  for (int i = 0; i < 3; ++i) in.position[i] = static_cast<rt::real>(pose.p[i]);
  in.quaternion[0] = static_cast<rt::real>(pose.q.w());
  in.quaternion[1] = static_cast<rt::real>(pose.q.x());
  in.quaternion[2] = static_cast<rt::real>(pose.q.y());
  in.quaternion[3] = static_cast<rt::real>(pose.q.z());
  const plant::Features& f = p.features();
  for (std::size_t i = 0; i < map.size(); ++i) {
    const bool v = map[i].dropped ? dropped.value() : f[map[i].plant_feature];
    in.features[i] = v ? rt::real(1) : rt::real(0);
  }
}

// Judges a trial whose tree returned Success: the duck, if in the scene, still rests in S1 (the
// shovel may have knocked it out); the ball rests in the bin the final scene asks for: S2 while
// the duck occupies S1, else S1.
std::string judge(const plant::Plant& p) {
  const auto duck = p.duck_position();
  if (duck && !plant::scene::kS1Volume.contains(*duck)) return "duck knocked out of S1";
  return plant::ball_outcome(p, duck ? plant::scene::kS2Volume : plant::scene::kS1Volume);
}

// Why the loop stopped, or nothing while the trial goes on. `success_since` is the time the root
// status last became Success (negative while it is not).
std::optional<std::string> stop_reason(const plant::Plant& p, const CycleReport& cycle,
                                       const TrialConfig& c, double& success_since) {
  if (!cycle.fault.empty()) return "fault:" + cycle.fault;
  if (cycle.status == rt::Status::Failure) return "bt-failure";
  const double t = p.time();
  if (cycle.status != rt::Status::Success) {
    success_since = -1.0;
  } else if (success_since < 0.0) {
    success_since = t;
  }
  if (success_since >= 0.0 && t - success_since >= c.settle &&
      p.ball_velocity().norm() < kBallAtRest) {
    return judge(p);
  }
  if (t >= c.time_limit) {
    // The root succeeded but the scene never settled: say what the ball did.
    return success_since >= 0.0 ? "timeout: " + judge(p) : std::string("timeout");
  }
  return std::nullopt;
}

void record_error(const plant::Command& cmd, const plant::Plant& p, TrialResult& r) {
  const plant::Pose actual = p.true_pose();
  r.translation_error.push_back((cmd.pose.p - actual.p).norm());
  r.orientation_error.push_back(cmd.pose.q.angularDistance(actual.q));
}

void record_action(std::uint16_t action, std::uint16_t& last, const ModelNames& names,
                   TrialResult& r) {
  if (action != rt::kNoAction && action != last) r.actions.push_back(names.actions.at(action));
  last = action;
}

}  // namespace

SimModel::SimModel(const learn::LearnedModel& model) {
  const gen::Tables t = gen::flatten(model);
  tables_ = std::make_unique<gen::RuntimeTables>(t);
  names_.features = t.features;
  names_.actions = t.action_ids;
}
SimModel::~SimModel() = default;
const rt::Model& SimModel::model() const {
  return tables_->model();
}

ScheduledDisturbance parse_disturbance_spec(std::string_view spec) {
  const std::string msg = "bad --disturb '" + std::string(spec) +
                          "': expected KIND@SECONDS, KIND one of S1-occupied, S1-free, OBS, "
                          "OBS-free, ball-drop, SECONDS >= 0";
  const std::size_t at = spec.rfind('@');
  if (at == std::string_view::npos) throw SimError(msg);
  const auto kind = plant::parse_disturbance(spec.substr(0, at));
  const std::string_view time = spec.substr(at + 1);
  double seconds = -1.0;
  const auto [end, ec] = std::from_chars(time.data(), time.data() + time.size(), seconds);
  if (!kind || time.empty() || ec != std::errc() || end != time.data() + time.size() ||
      !std::isfinite(seconds) || seconds < 0.0) {
    throw SimError(msg);
  }
  return {*kind, seconds};
}

plant::Scenario parse_trial_scenario(std::string_view name) {
  const auto s = plant::parse_scenario(name);
  if (!s || *s == plant::Scenario::Sweep)
    throw SimError("unknown scenario '" + std::string(name) + "' (O1, O2, O3)");
  return *s;
}

void apply_profile(TrialConfig& config, plant::Profile profile) {
  const plant::ProfileSpec spec = plant::profile_spec(profile);
  config.profile = profile;
  config.flip_prob = spec.flip_prob;
  config.ball_jitter = spec.ball_jitter;
}

double default_end_hold(const rt::Model& model, plant::Profile profile) {
  std::uint32_t debounce_us = 0;
  if (model.debounce_us != nullptr) {
    for (std::uint16_t i = 0; i < model.feature_count; ++i)
      debounce_us = std::max(debounce_us, model.debounce_us[i]);
  }
  // The camera of the profile: its frame period does not depend on the seed.
  const double frame = plant::profile_sensors(profile, 0).frame_period;
  const double latency = plant::profile_spec(profile).latency_max_frames * frame;
  return std::max(0.1, debounce_us * 1e-6 + latency + frame);
}

rt::InitResult HostController::init(const rt::Model& model, const rt::Config& config) {
  nodes.assign(model.node_count, rt::NodeState{});
  rt::Capacity cap = rt::required_capacity(model);
  cap.trace = 256;
  const rt::Storage storage{
      nodes.data(), static_cast<std::uint32_t>(nodes.size()), &trace.log, nullptr, nullptr, 0,
      filter.view()};
  return rt::init(core, model, cap, config, storage);
}

void init_controller(HostController& c, const rt::Model& model, const rt::Config& config) {
  if (const rt::InitResult init = c.init(model, config); !init.ok()) {
    if (init.error == rt::InitError::BadModel) {
      throw SimError(std::string("the runtime rejects the model: ") +
                     rt::to_string(init.model.table) + " " + std::to_string(init.model.index) +
                     ": " + gen::describe_error(init.model));
    }
    throw SimError(std::string("the runtime rejects the controller configuration: ") +
                   rt::to_string(init.error));
  }
}

plant::Command command_from(const rt::Outputs& out) {
  plant::Command c;
  c.pose.p = plant::Vec3(out.position[0], out.position[1], out.position[2]);
  c.pose.q = plant::Quat(out.quaternion[0], out.quaternion[1], out.quaternion[2], out.quaternion[3])
                 .normalized();
  c.velocity.v = plant::Vec3(out.velocity[0], out.velocity[1], out.velocity[2]);
  c.velocity.w =
      plant::Vec3(out.angular_velocity[0], out.angular_velocity[1], out.angular_velocity[2]);
  return c;
}

struct SceneImpl {
  SceneImpl(const ModelNames& n, const TrialConfig& config, std::vector<FeatureSource> m)
      : names(n),
        c(config),
        map(std::move(m)),
        pc(plant_config(config)),
        clock(pc.sensors),
        p(pc) {}
  const ModelNames names;
  const TrialConfig c;
  const std::vector<FeatureSource> map;
  const plant::PlantConfig pc;
  Clock clock;
  plant::Plant p;
  rt::Config rc;
  TrialResult r;
  DroppedDetector dropped;
  rt::Inputs in{};
  std::uint16_t last_action = rt::kNoAction;
  double success_since = -1.0;
};

TrialScene::TrialScene(const rt::Model& model, const ModelNames& names, const TrialConfig& c) {
  std::vector<FeatureSource> map = map_features(names.features);
  check_pose(model);
  impl_ = std::make_unique<SceneImpl>(names, c, std::move(map));
  SceneImpl& s = *impl_;
  s.rc.watchdog_us = s.clock.watchdog();
  const double hold = c.end_hold ? *c.end_hold : default_end_hold(model, c.profile);
  if (!(hold >= 0.0 && hold * 1e6 <= double(rt::kMaxEndHoldUs))) {
    throw SimError("end hold " + std::to_string(hold) + " s out of range [0, 10]");
  }
  s.rc.end_hold_us = static_cast<std::uint32_t>(micros(hold));
  for (const ScheduledDisturbance& d : c.disturbances) s.p.schedule(d.kind, d.at);
  s.r.seed = c.seed;
  s.dropped.update(s.p);
}

TrialScene::~TrialScene() = default;

const rt::Config& TrialScene::controller_config() const {
  return impl_->rc;
}

const plant::Plant& TrialScene::plant() const {
  return impl_->p;
}

const rt::Inputs& TrialScene::sample() {
  SceneImpl& s = *impl_;
  fill_inputs(s.p, s.map, s.dropped, s.clock, s.in);
  return s.in;
}

std::optional<std::string> TrialScene::advance(const CycleReport& cycle, int steps) {
  SceneImpl& s = *impl_;
  s.p.command(cycle.command);
  for (int i = 0; i < steps; ++i) {
    s.p.step();
    s.clock.after_step(s.p);
    if (s.p.new_frame()) s.dropped.update(s.p);
  }
  // Tracking counts while a DMP plays: holding still at rest after the goal would dilute it.
  if (cycle.active_action != rt::kNoAction) record_error(cycle.command, s.p, s.r);
  record_action(cycle.active_action, s.last_action, s.names, s.r);
  if (s.c.on_step) {
    double values[rt::kMaxFeatures];
    std::copy(s.in.features, s.in.features + s.map.size(), values);
    const int action = cycle.active_action == rt::kNoAction ? -1 : cycle.active_action;
    s.c.on_step(
        {s.p.time(), cycle.command.pose, s.p.true_pose(), s.p.ball_position(), action, values});
  }
  return stop_reason(s.p, cycle, s.c, s.success_since);
}

TrialResult TrialScene::finish(const std::string& reason) {
  SceneImpl& s = *impl_;
  TrialResult r = s.r;
  r.reason = reason;
  r.duration = s.p.time();
  r.success = r.reason.empty();
  if (!r.success && s.p.contacts().shovel_hit_obstacle &&
      r.reason.find("obstacle") == std::string::npos) {
    r.reason += "; shovel hit the obstacle";
  }
  return r;
}

TrialResult run_trial(const rt::Model& model, const ModelNames& names, const TrialConfig& c) {
  TrialScene scene(model, names, c);
  const rt::Config& rc = scene.controller_config();
  auto controller = std::make_unique<HostController>();
  init_controller(*controller, model, rc);
  rt::Outputs out{};
  CycleReport cycle;
  for (;;) {
    const rt::Inputs& in = scene.sample();
    controller->step(in, out);
    if (c.on_cycle) c.on_cycle(rc, in, out);
    cycle.command = command_from(out);
    cycle.status = out.status;
    cycle.fault = out.fault == rt::Fault::None ? std::string() : rt::short_name(out.fault);
    cycle.active_action = out.active_action;
    if (const auto reason = scene.advance(cycle)) return scene.finish(*reason);
  }
}

ErrorStats error_stats(std::vector<double> v) {
  if (v.empty()) return {};
  const std::size_t n = v.size();
  std::sort(v.begin(), v.end());
  const double median = n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  double mean = 0.0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(n);
  double ss = 0.0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return {median, std::sqrt(ss / static_cast<double>(n))};
}

Summary summarize(const std::vector<TrialResult>& results) {
  Summary s;
  std::vector<double> tr, rot;
  for (const TrialResult& r : results) {
    ++s.trials;
    s.successes += r.success ? 1 : 0;
    tr.insert(tr.end(), r.translation_error.begin(), r.translation_error.end());
    rot.insert(rot.end(), r.orientation_error.begin(), r.orientation_error.end());
  }
  s.success_rate = s.trials > 0 ? static_cast<double>(s.successes) / s.trials : 0.0;
  s.translation = error_stats(std::move(tr));
  s.orientation = error_stats(std::move(rot));
  return s;
}

}  // namespace btdmp::sim
