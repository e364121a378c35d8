// The scoop-and-place plant: an ODE 0.16 world with a shovel held by a Cartesian impedance
// controller, a tennis ball, the start station S0, the goal bins S1 and S2, an optional obstacle
// in front of S1 and a rubber duck. A simulator drives it at 1 kHz:
//
//   plant.command({pose, twist});   // where the tracked point of the shovel should be
//   plant.step();                   // 1 ms of physics
//   plant.measured_pose();          // what the tracker sees (ArUco-like noise, camera rate)
//   plant.features();               // S0, S1, S2, OBS, SHOVEL as the sensors report them
//
// Geometry, gains and contact settings are documented in docs/plant.md. Coordinates are metres in
// the table frame: z up, the table top at z = 0, the stations on the line x = 0.5, the task moving
// along +y (S0 at y = -0.3, S1 at y = 0, S2 at y = 0.3).
//
// A Plant is deterministic: the same configuration, seed and command sequence give bit-identical
// states. ODE (built without thread-local storage) keeps global state, so drive plants from one
// thread at a time.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string_view>

#include <Eigen/Geometry>

namespace btdmp::plant {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;

struct Pose {
  Vec3 p = Vec3::Zero();
  Quat q = Quat::Identity();
};

struct Twist {
  Vec3 v = Vec3::Zero();  // linear velocity (m/s, world frame)
  Vec3 w = Vec3::Zero();  // angular velocity (rad/s, world frame)
};

// What the simulator asks of the shovel: a pose of the tracked point and, optionally, the velocity
// it moves with (feed-forward; the damping then acts on the velocity error).
struct Command {
  Pose pose;
  Twist velocity;  // zero = no feed-forward
};

// ---- Condition features ------------------------------------------------------------------------

enum class Feature : std::uint8_t { S0, S1, S2, OBS, SHOVEL };
inline constexpr int kFeatureCount = 5;
// Column names in demonstration CSVs, in Feature order.
inline constexpr std::array<std::string_view, kFeatureCount> kFeatureNames = {"S0", "S1", "S2",
                                                                              "OBS", "SHOVEL"};

struct Features {
  std::array<bool, kFeatureCount> value{};
  bool operator[](Feature f) const { return value[static_cast<int>(f)]; }
  bool& operator[](Feature f) { return value[static_cast<int>(f)]; }
  bool operator==(const Features&) const = default;
};

// ---- Configuration -----------------------------------------------------------------------------

// Cartesian impedance at the tracked point, of the order of a Franka Panda in Cartesian impedance
// mode; gravity is compensated. Rotational damping is 2 zeta sqrt(kr I) per body axis.
struct ImpedanceGains {
  double kp = 1000.0;          // N/m
  double kd = 50.0;            // N s/m
  double kr = 80.0;            // N m/rad
  double zeta_r = 1.0;         // rotational damping ratio
  double force_limit = 80.0;   // N, saturation of the commanded force (the arm's limit)
  double torque_limit = 12.0;  // N m
};

// The camera: features and the measured pose are sampled once per frame, carry noise, and are
// delivered `*_latency_frames` frames late. Between frames the last delivered value is held.
struct SensorConfig {
  double frame_period = 1.0 / 30.0;  // s; 0 = a frame every step
  double flip_prob = 0.0;            // probability that a feature reads inverted in a frame
  int feature_latency_frames = 0;
  int pose_latency_frames = 0;
  double pos_sigma = 0.0;  // m, per axis, Gaussian (ArUco: 0.001-0.003)
  double rot_sigma = 0.0;  // rad, per axis of a rotation vector (ArUco: 0.01-0.02)
};

// Where O1-O3 start (tracked point): tip at (0.5, -0.43, 0.05), 13 cm behind the ball at S0,
// pitched 12 deg.
Pose home_pose();

struct SceneConfig {
  Vec3 ball = {0.5, -0.30, 0.0335};  // ball centre at start (resting on the table at S0)
  bool obstacle = false;             // obstacle in front of S1 from the start
  bool duck_in_s1 = false;           // the duck sits in S1 from the start
  Pose shovel = home_pose();         // initial pose of the tracked point (at rest)
};

struct PlantConfig {
  std::uint64_t seed = 1;  // sensor noise; also passed to dRandSetSeed
  ImpedanceGains gains;
  SensorConfig sensors;
  SceneConfig scene;
};

// A point as constant data (Eigen vectors cannot be constexpr, and constexpr constants have no
// static-initialisation order to get wrong).
struct Point {
  double x, y, z;
  Vec3 vec() const { return {x, y, z}; }
};

// ---- Geometry (shovel frame) -------------------------------------------------------------------

// The shovel frame S: origin on the top face of the blade at the middle of its back edge, +y along
// the blade towards the tip, +z the blade normal, +x to the side. With the identity orientation the
// shovel lies flat and points along world +y; pitch (rotation about world -x) tilts the tip down.
namespace shovel {
inline constexpr double kBladeLength = 0.14;  // along y
inline constexpr double kBladeWidth = 0.12;   // along x
inline constexpr double kBladeThickness = 0.004;
inline constexpr double kLipHeight = 0.012;
inline constexpr double kLipThickness = 0.003;
inline constexpr double kWallHeight = 0.054;  // back wall above the blade's top face
inline constexpr double kWallThickness = 0.004;
inline constexpr double kHandleLength = 0.20;
inline constexpr double kHandleSide = 0.025;
inline constexpr double kHandleHeight = 0.035;  // handle axis above the blade's top face
// The tracked point (marker and controlled point): on the handle axis, 0.15 m behind the back wall.
inline constexpr Point kTrackedPoint{0.0, -kWallThickness - 0.15, kHandleHeight};
// The tip: bottom of the blade's leading edge, on the centre line.
inline constexpr Point kTip{0.0, kBladeLength, -kBladeThickness};
}  // namespace shovel

// Orientation of the shovel pitched by `pitch` radians (positive = tip down).
Quat pitch_quat(double pitch);
// Pose of the tracked point for a given pose of the tip (orientation shared), and back.
Pose tracked_from_tip(const Pose& tip);
Pose tip_from_tracked(const Pose& tracked);

// ---- Scene layout (table frame, metres) --------------------------------------------------------

// An axis-aligned box; occupancy counts objects whose centre lies inside.
struct Box {
  Point lo, hi;
  bool contains(const Vec3& p) const {
    return p.x() >= lo.x && p.x() <= hi.x && p.y() >= lo.y && p.y() <= hi.y && p.z() >= lo.z &&
           p.z() <= hi.z;
  }
  Vec3 centre() const { return 0.5 * (lo.vec() + hi.vec()); }
  Vec3 size() const { return hi.vec() - lo.vec(); }
};

namespace scene {
inline constexpr double kBallRadius = 0.0335;
inline constexpr double kBallMass = 0.058;
inline constexpr double kStationX = 0.5;
inline constexpr double kS0Y = -0.30;  // nominal ball centre at S0
inline constexpr double kS1Y = 0.0;    // bin centres
inline constexpr double kS2Y = 0.30;
inline constexpr double kBinSide = 0.15;  // outer size, square
inline constexpr double kBinHeight = 0.06;
inline constexpr double kBinWall = 0.005;
// The obstacle: a box standing in front of S1 (towards S0), across the carry path.
inline constexpr Box kObstacle{{0.42, -0.15, 0.0}, {0.58, -0.11, 0.18}};
// Occupancy volumes.
inline constexpr Box kS0Volume{{0.42, -0.36, 0.0}, {0.58, -0.245, 0.075}};
inline constexpr Box kS1Volume{{0.425, -0.075, 0.0}, {0.575, 0.075, 0.07}};
inline constexpr Box kS2Volume{{0.425, 0.225, 0.0}, {0.575, 0.375, 0.07}};
// Where a knocked-off ball comes to rest by default: on the table in front of S0's open side,
// where the sweep recovery starts.
inline constexpr Point kDropSpot{0.5, -0.46, kBallRadius};
}  // namespace scene

// ---- Disturbances ------------------------------------------------------------------------------

enum class Disturbance : std::uint8_t {
  S1Occupied,  // drop the duck into S1
  S1Free,      // remove every object from S1
  Obstacle,    // place the obstacle
  ObstacleFree,
  BallDrop,  // knock the ball off the shovel; it comes to rest at the drop spot
};
// Names as in `btdmp sim --disturb KIND@SECONDS`: S1-occupied, S1-free, OBS, OBS-free, ball-drop.
std::optional<Disturbance> parse_disturbance(std::string_view name);
std::string_view disturbance_name(Disturbance d);

// ---- The plant ---------------------------------------------------------------------------------

// Contacts worth reporting as failure reasons.
struct ContactLog {
  bool shovel_hit_obstacle = false;
  bool shovel_hit_bin = false;  // S1 or S2 walls
};

class Plant {
 public:
  static constexpr double kDt = 0.001;  // s, one dWorldStep

  explicit Plant(const PlantConfig& config);
  ~Plant();
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  // The command is held until the next call.
  void command(const Command& c);
  // Advances one step: scheduled disturbances due, controller, contacts, dWorldStep, sensors.
  void step();

  double time() const;
  std::uint64_t steps() const;

  // State of the shovel's tracked point (exact, like the arm's own encoders).
  Pose true_pose() const;
  Twist true_twist() const;
  Pose tip_pose() const;
  const Command& last_command() const;

  // What the camera reports (latest delivered frame). new_frame() is true right after the step
  // in which a frame was captured.
  const Pose& measured_pose() const;
  const Features& features() const;
  bool new_frame() const;
  Features true_features() const;

  // Disturbances now, or scheduled at an absolute time (applied at the first step with
  // time() >= at).
  void apply(Disturbance d);
  void schedule(Disturbance d, double at);
  // Knock the ball off now and put it to rest at `spot` (centre), not touching the shovel.
  void drop_ball(const Vec3& spot = scene::kDropSpot.vec());

  // Objects.
  Vec3 ball_position() const;
  Vec3 ball_velocity() const;
  bool ball_on_shovel() const;
  std::optional<Vec3> duck_position() const;  // nullopt when the duck is not in the scene
  bool obstacle_present() const;
  const ContactLog& contacts() const;

  // Messages ODE printed (e.g. "LCP internal error") since the process started; the plant
  // silences them and counts them instead, so tests can require none.
  static std::uint64_t ode_message_count();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace btdmp::plant
