// The scripted teacher: scenario scripts, the minimum-jerk tip path, the recording loop, the
// success judgement and the CSV writer.
#include "btdmp/plant/teacher.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "pose_math.hpp"

namespace btdmp::plant {

std::optional<Scenario> parse_scenario(std::string_view name) {
  for (Scenario s : kScenarios) {
    if (scenario_name(s) == name) {
      return s;
    }
  }
  return std::nullopt;
}

std::string_view scenario_name(Scenario s) {
  switch (s) {
    case Scenario::O1:
      return "O1";
    case Scenario::O2:
      return "O2";
    case Scenario::O3:
      return "O3";
    case Scenario::Sweep:
      return "sweep";
  }
  return "?";
}

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kX = scene::kStationX;

ViaPoint via(double y, double z, double pitch_deg, double duration, bool contact = false) {
  return {Vec3(kX, y, z), pitch_deg * kDeg, duration, contact};
}

// A pause: stay where the previous via-point left the tip.
ViaPoint hold(const ViaPoint& previous, double duration) {
  ViaPoint v = previous;
  v.duration = duration;
  return v;
}

// Scoop from S0 (common to O1-O3): press the tip on the table behind the ball, slide under it
// against S0's back stop, then raise while tilting back so that the ball rolls to the back wall.
// The tilt-back needs the tip 10 cm up so that the handle's end clears the table.
std::vector<ViaPoint> scoop() {
  return {
      via(-0.385, -0.003, 12, 1.0, true),  // tip 3 mm into the table, 8.5 cm behind the ball
      via(-0.263, -0.003, 1, 1.5, true),   // slide: tip 8 mm short of the back stop
      via(-0.27, 0.11, -20, 1.0),          // raise and tilt back: the ball rolls to the wall
  };
}

// Tip over a bin, then tip the blade down 30 deg so that the ball rolls off into the bin.
void place(std::vector<ViaPoint>& v, double carry_z, double carry_time, double y, double dump_z,
           double dump_time, const ViaPoint& retract) {
  v.push_back(via(-0.27, carry_z, -20, carry_z > 0.2 ? 1.3 : 1.0));  // lift
  v.push_back(via(y, carry_z, -20, carry_time));                     // carry
  v.push_back(via(y, dump_z, 30, dump_time));                        // tip the ball out
  v.push_back(hold(v.back(), 1.5));
  v.push_back(retract);
  v.push_back(hold(v.back(), 1.0));  // settle
}

}  // namespace

Script nominal_script(Scenario s) {
  Script sc{s,       tip_from_tracked(home_pose()),
            scoop(), {kX, scene::kS0Y, scene::kBallRadius},
            false,   false};
  switch (s) {
    case Scenario::O1:
      place(sc.via, 0.17, 2.5, -0.03, 0.12, 1.2, via(-0.15, 0.20, 0, 1.0));
      break;
    case Scenario::O2:
      // Over the occupied S1 the person carries high, as in O3: the blade passes over the
      // obstacle when it stands too, so O2's motion serves also with S1 occupied and the
      // obstacle in place. It comes down while tipping, 6 cm short of S2's centre as O3 is of S1's
      // (from this height the ball flies farther: at 0.27 it overshot S2 in most seeds).
      sc.duck_in_s1 = true;
      place(sc.via, 0.30, 3.25, 0.24, 0.16, 1.4, via(0.15, 0.20, 0, 1.0));
      break;
    case Scenario::O3:
      // Over the obstacle: carry 13 cm higher, then come down while tipping.
      sc.obstacle = true;
      place(sc.via, 0.30, 2.5, -0.06, 0.16, 1.4, via(-0.10, 0.32, 0, 1.0));
      break;
    case Scenario::Sweep:
      // The ball lies on the table in front of S0's open side (where a dropped ball is put). The
      // person holds the blade nearly upright behind it and pushes it into S0 against the stop.
      sc.start_tip = {Vec3(kX, -0.22, 0.17), pitch_quat(-20 * kDeg)};
      sc.ball_start = scene::kDropSpot.vec();
      sc.via = {
          via(-0.24, 0.30, -20, 0.8),   // up first: clear of the obstacle and the bins
          via(-0.56, 0.12, 75, 1.6),    // back over the ball, blade upright
          via(-0.56, 0.008, 75, 0.8),   // down behind it, tip 8 mm above the table
          via(-0.335, 0.008, 75, 2.5),  // push it into S0
          via(-0.45, 0.06, 75, 1.0),    // back off
      };
      {
        const Pose home = tip_from_tracked(home_pose());
        sc.via.push_back({home.p, 12 * kDeg, 1.0, false});  // ready to scoop again
      }
      sc.via.push_back(hold(sc.via.back(), 1.0));
      break;
  }
  return sc;
}

namespace {

// Minimum-jerk segments between tip poses; orientation by slerp on the same blend.
class TipPath {
 public:
  TipPath(const Pose& start, const std::vector<ViaPoint>& via) {
    Pose from = start;
    double t0 = 0.0;
    for (const auto& v : via) {
      const Pose to{v.tip, pitch_quat(v.pitch)};
      segments_.push_back({from, to, t0, v.duration});
      t0 += v.duration;
      from = to;
    }
    end_ = from;
    duration_ = t0;
  }

  double duration() const { return duration_; }

  // Pose and velocity of the tip at time t.
  void sample(double t, Pose& pose, Twist& twist) const {
    for (const auto& s : segments_) {
      if (t < s.t0 + s.duration) {
        const double u = std::clamp((t - s.t0) / s.duration, 0.0, 1.0);
        const double b = detail::min_jerk(u), rate = detail::min_jerk_rate(u) / s.duration;
        pose.p = s.from.p + b * (s.to.p - s.from.p);
        pose.q = s.from.q.slerp(b, s.to.q);
        twist.v = rate * (s.to.p - s.from.p);
        twist.w = rate * detail::log_map(s.to.q * s.from.q.conjugate());
        return;
      }
    }
    pose = end_;
    twist = Twist{};
  }

 private:
  struct Segment {
    Pose from, to;
    double t0, duration;
  };
  std::vector<Segment> segments_;
  Pose end_;
  double duration_ = 0.0;
};

// The command for the tracked point that moves the tip along the path.
Command command_for(const Pose& tip, const Twist& tip_twist) {
  const Vec3 arm = tip.q * (shovel::kTrackedPoint.vec() - shovel::kTip.vec());
  return {{tip.p + arm, tip.q}, {tip_twist.v + tip_twist.w.cross(arm), tip_twist.w}};
}

// A person never repeats a motion exactly: jitter timing and placement.
std::vector<ViaPoint> vary(const std::vector<ViaPoint>& nominal, const TeacherConfig& c,
                           detail::Rng& rng) {
  std::vector<ViaPoint> out;
  for (std::size_t i = 0; i < nominal.size(); ++i) {
    ViaPoint v = nominal[i];
    v.duration *= 1.0 + rng.uniform(-c.timing_jitter, c.timing_jitter);
    const bool pause =
        i > 0 && nominal[i].tip == nominal[i - 1].tip && nominal[i].pitch == nominal[i - 1].pitch;
    if (pause) {
      v.tip = out.back().tip;  // a pause stays where the hand is
    } else {
      Vec3 d = rng.uniform3(c.via_jitter);
      if (v.contact) {
        d.z() = 0.0;  // the hand presses the tip onto the table
      }
      v.tip += d;
    }
    out.push_back(v);
  }
  return out;
}

const Box& target_volume(Scenario s) {
  switch (s) {
    case Scenario::O1:
    case Scenario::O3:
      return scene::kS1Volume;
    case Scenario::O2:
      return scene::kS2Volume;
    case Scenario::Sweep:
      return scene::kS0Volume;
  }
  return scene::kS1Volume;
}

std::string judge(Scenario s, const Plant& plant, bool duck_in_s1) {
  std::string failure = ball_outcome(plant, target_volume(s));
  if (failure.empty() && duck_in_s1) {
    const auto duck = plant.duck_position();
    if (!duck || !scene::kS1Volume.contains(*duck)) {
      failure = "duck left S1";
    }
  }
  return failure;
}

void record(Demo& demo, const Plant& plant) {
  DemoSample sample{plant.time(), plant.measured_pose(), plant.features()};
  // Keep the recorded quaternions on one hemisphere so that the series is continuous.
  if (!demo.samples.empty() && sample.pose.q.dot(demo.samples.back().pose.q) < 0.0) {
    sample.pose.q.coeffs() *= -1.0;
  }
  demo.samples.push_back(sample);
  demo.true_poses.push_back(plant.true_pose());
  demo.commanded_poses.push_back(plant.last_command().pose);
}

}  // namespace

std::string ball_outcome(const Plant& plant, const Box& target) {
  const Vec3 b = plant.ball_position();
  char where[96];
  std::snprintf(where, sizeof where, " (ball at %.3f, %.3f, %.3f)", b.x(), b.y(), b.z());
  const char* name = &target == &scene::kS0Volume   ? "S0"
                     : &target == &scene::kS1Volume ? "S1"
                     : &target == &scene::kS2Volume ? "S2"
                                                    : "the target";
  if (!target.contains(b) || plant.ball_on_shovel()) {
    return std::string("ball not in ") + name + where;
  }
  if (plant.ball_velocity().norm() > 0.05) {
    return std::string("ball still moving") + where;
  }
  if (plant.contacts().shovel_hit_obstacle) {
    return "shovel hit the obstacle";
  }
  return "";
}

Demo run_teacher(Scenario s, const TeacherConfig& config) {
  detail::Rng rng(config.seed);
  const Script script = nominal_script(s);
  const std::vector<ViaPoint> via = vary(script.via, config, rng);
  const Vec3 ball_offset(rng.uniform(-config.ball_jitter, config.ball_jitter),
                         rng.uniform(-config.ball_jitter, config.ball_jitter), 0.0);

  PlantConfig pc;
  pc.seed = config.seed;
  pc.gains = config.gains;
  pc.sensors = config.sensors;
  pc.scene.ball = script.ball_start + ball_offset;
  pc.scene.obstacle = config.obstacle.value_or(script.obstacle);
  pc.scene.duck_in_s1 = config.duck_in_s1.value_or(script.duck_in_s1);
  pc.scene.shovel = tracked_from_tip(script.start_tip);
  Plant plant(pc);

  const TipPath path(script.start_tip, via);
  Demo demo;
  demo.scenario = s;
  demo.seed = config.seed;
  demo.duration = path.duration();
  record(demo, plant);  // the frame at t = 0
  const auto total_steps = static_cast<std::uint64_t>(std::lround(path.duration() / Plant::kDt));
  Pose tip;
  Twist tip_twist;
  while (plant.steps() < total_steps) {
    path.sample(plant.time(), tip, tip_twist);
    plant.command(command_for(tip, tip_twist));
    plant.step();
    if (plant.new_frame()) {
      record(demo, plant);
    }
  }
  demo.failure = judge(s, plant, pc.scene.duck_in_s1);
  demo.contacts = plant.contacts();
  demo.success = demo.failure.empty();
  demo.ball_final = plant.ball_position();
  return demo;
}

std::vector<Feature> all_features() {
  return {Feature::S0, Feature::S1, Feature::S2, Feature::OBS, Feature::SHOVEL};
}

std::optional<std::vector<Feature>> parse_columns(std::string_view list) {
  std::vector<Feature> out;
  while (!list.empty()) {
    const auto comma = list.find(',');
    const std::string_view name = list.substr(0, comma);
    bool found = false;
    for (int i = 0; i < kFeatureCount; ++i) {
      if (kFeatureNames[static_cast<std::size_t>(i)] == name) {
        out.push_back(static_cast<Feature>(i));
        found = true;
      }
    }
    if (!found) {
      return std::nullopt;
    }
    list = comma == std::string_view::npos ? std::string_view{} : list.substr(comma + 1);
  }
  return out;
}

std::string demo_csv(const Demo& demo, const std::vector<Feature>& columns) {
  std::ostringstream out;
  out << "t,x,y,z,qw,qx,qy,qz";
  for (Feature f : columns) {
    out << ',' << kFeatureNames[static_cast<std::size_t>(f)];
  }
  out << '\n';
  char line[160];
  for (const auto& s : demo.samples) {
    const Pose& p = s.pose;
    std::snprintf(line, sizeof line, "%.3f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f", s.t, p.p.x(),
                  p.p.y(), p.p.z(), p.q.w(), p.q.x(), p.q.y(), p.q.z());
    out << line;
    for (Feature f : columns) {
      out << ',' << (s.features[f] ? '1' : '0');
    }
    out << '\n';
  }
  return out.str();
}

}  // namespace btdmp::plant
