// The ODE world of the scoop scene: bodies and static geometry, the contact model, the shovel's
// Cartesian impedance controller, the camera (features and measured pose) and disturbances.
#include "btdmp/plant/plant.hpp"

#include <ode/ode.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <mutex>
#include <numbers>
#include <vector>

#include "pose_math.hpp"

namespace btdmp::plant {

// ---- Shovel-frame geometry helpers --------------------------------------------------------------

Quat pitch_quat(double pitch) {
  return Quat(Eigen::AngleAxisd(-pitch, Vec3::UnitX()));
}

Pose tracked_from_tip(const Pose& tip) {
  return {tip.p + tip.q * (shovel::kTrackedPoint.vec() - shovel::kTip.vec()), tip.q};
}

Pose tip_from_tracked(const Pose& tracked) {
  return {tracked.p + tracked.q * (shovel::kTip.vec() - shovel::kTrackedPoint.vec()), tracked.q};
}

Pose home_pose() {
  return tracked_from_tip(
      {Vec3(scene::kStationX, -0.43, 0.05), pitch_quat(12.0 * std::numbers::pi / 180.0)});
}

std::optional<Disturbance> parse_disturbance(std::string_view name) {
  for (auto d : {Disturbance::S1Occupied, Disturbance::S1Free, Disturbance::Obstacle,
                 Disturbance::ObstacleFree, Disturbance::BallDrop}) {
    if (disturbance_name(d) == name) {
      return d;
    }
  }
  return std::nullopt;
}

std::string_view disturbance_name(Disturbance d) {
  switch (d) {
    case Disturbance::S1Occupied:
      return "S1-occupied";
    case Disturbance::S1Free:
      return "S1-free";
    case Disturbance::Obstacle:
      return "OBS";
    case Disturbance::ObstacleFree:
      return "OBS-free";
    case Disturbance::BallDrop:
      return "ball-drop";
  }
  return "?";
}

namespace {

// ---- ODE process state --------------------------------------------------------------------------

std::atomic<std::uint64_t> g_ode_messages{0};
double g_step_time = 0.0;  // time of the step being taken, for the debug log

void count_message(int num, const char* msg, va_list ap) {
  if (++g_ode_messages <= 5 && std::getenv("BTDMP_PLANT_ODE_LOG")) {
    std::fprintf(stderr, "ODE message %d at t=%.3f: ", num, g_step_time);
    std::vfprintf(stderr, msg, ap);
    std::fprintf(stderr, "\n");
  }
}

void init_ode_once() {
  static std::once_flag once;
  std::call_once(once, [] {
    dInitODE2(0);
    dSetMessageHandler(count_message);
  });
}

// ---- Contact model ------------------------------------------------------------------------------

enum class Kind : std::uint8_t { Table, S0Block, Bin, Obstacle, Shovel, Ball, Duck };

struct GeomInfo {
  Kind kind;
};

// Static geometry is in category 1 and collides only with category 2 (bodies), so the space never
// tests two static geoms against each other.
constexpr unsigned long kStaticBits = 1;
constexpr unsigned long kBodyBits = 2;

constexpr int kMaxContacts = 8;
constexpr double kRolling = 0.0015;         // m, rolling friction (plant-facts.md)
constexpr double kRollingMinNormalZ = 0.5;  // cos 60 deg: rolling only on floor-like contacts
constexpr double kSoftErp = 0.2;
constexpr double kSoftCfm = 1e-4;
// Holding hysteresis: an object over the blade becomes held after this long without touching a
// support, and stops being held (while still over the blade) after touching one this long.
constexpr std::int64_t kGripSteps = 50;
constexpr std::int64_t kReleaseSteps = 100;

bool is_object(Kind k) {
  return k == Kind::Ball || k == Kind::Duck;
}
// What an object can rest on other than the shovel. S0's U-block only guides: a ball on the blade
// leaning on the back stop is on the shovel.
bool is_support(Kind k) {
  return k == Kind::Table || k == Kind::Bin || k == Kind::Obstacle;
}

// Whether the shovel holds an object. The hysteresis keeps a ball that rattles against something
// for a moment from making the SHOVEL reading flicker.
struct Grip {
  std::int64_t last_support = 0;  // last step with a contact to a support
  std::int64_t support_run = 0;   // first step of the current unbroken run of such steps
  bool held = false;

  void touched(std::int64_t now) {
    if (last_support != now && last_support != now - 1) {
      support_run = now;
    }
    last_support = now;
  }

  void update(std::int64_t now, bool over_blade) {
    if (!over_blade) {
      held = false;
    } else if (held) {
      held = !(last_support == now && now - support_run >= kReleaseSteps);
    } else {
      held = now - last_support > kGripSteps;
    }
  }

  void reset(std::int64_t now) {
    last_support = support_run = now;
    held = false;
  }
};

double friction(Kind a, Kind b) {
  auto pair = [&](Kind x, Kind y) { return (a == x && b == y) || (a == y && b == x); };
  if (pair(Kind::Ball, Kind::Table) || pair(Kind::Duck, Kind::Table)) {
    return 0.6;
  }
  if (a == Kind::Shovel || b == Kind::Shovel) {
    return (is_object(a) || is_object(b)) ? 0.5 : 0.3;
  }
  return 0.5;  // objects against stations, bins, the obstacle, each other
}

// ---- Shovel body layout -------------------------------------------------------------------------

struct BoxPart {
  Vec3 centre;  // in the shovel frame S
  Vec3 size;
  double mass;
};

std::vector<BoxPart> shovel_parts() {
  using namespace shovel;
  const double lip_x = 0.5 * kBladeWidth - 0.5 * kLipThickness;
  const double handle_y = -kWallThickness - 0.5 * kHandleLength;
  return {
      {{0, 0.5 * kBladeLength, -0.5 * kBladeThickness},
       {kBladeWidth, kBladeLength, kBladeThickness},
       0.20},
      {{0, -0.5 * kWallThickness, 0.5 * (kWallHeight - kBladeThickness)},
       {kBladeWidth, kWallThickness, kWallHeight + kBladeThickness},
       0.08},
      {{0, handle_y, kHandleHeight}, {kHandleSide, kHandleLength, kHandleSide}, 0.35},
      {{lip_x, 0.5 * kBladeLength, 0.5 * kLipHeight},
       {kLipThickness, kBladeLength, kLipHeight},
       0.02},
      {{-lip_x, 0.5 * kBladeLength, 0.5 * kLipHeight},
       {kLipThickness, kBladeLength, kLipHeight},
       0.02},
  };
}

// Where an object sits when it is out of the scene.
constexpr Point kParking{3.0, 3.0, 1.0};
constexpr Point kDuckDropPoint{scene::kStationX, scene::kS1Y, 0.14};

Vec3 to_vec(const dReal* v) {
  return {v[0], v[1], v[2]};
}

}  // namespace

std::uint64_t Plant::ode_message_count() {
  return g_ode_messages.load();
}

// ---- The plant ----------------------------------------------------------------------------------

struct Plant::Impl {
  PlantConfig config;
  detail::Rng rng;
  dWorldID world = nullptr;
  dSpaceID space = nullptr;
  dJointGroupID contact_group = nullptr;

  dBodyID shovel = nullptr;
  dBodyID ball = nullptr;
  dBodyID duck = nullptr;
  std::vector<dGeomID> duck_geoms;
  dGeomID obstacle = nullptr;
  std::deque<GeomInfo> infos;  // geom user data points here (a deque keeps the addresses)

  Vec3 shovel_com_s = Vec3::Zero();  // centre of mass in the shovel frame
  double shovel_mass = 0.0;
  Vec3 shovel_inertia_diag = Vec3::Zero();  // about the centre of mass, body axes
  Vec3 tracked_b = Vec3::Zero();            // tracked point in body coordinates

  Command cmd;
  std::uint64_t step_count = 0;
  int frame_steps = 1;
  bool frame_now = false;

  bool duck_present = false;
  Grip ball_grip;
  Grip duck_grip;
  ContactLog contact_log;

  struct Scheduled {
    Disturbance kind;
    double at;
  };
  std::vector<Scheduled> schedule;  // sorted by time, stable

  std::deque<Features> feature_queue;
  std::deque<Pose> pose_queue;
  Features delivered_features;
  Pose delivered_pose;

  explicit Impl(const PlantConfig& c) : config(c), rng(c.seed ^ 0x9e3779b97f4a7c15ULL) {}
  ~Impl() {
    if (contact_group) {
      dJointGroupDestroy(contact_group);
    }
    if (space) {
      dSpaceDestroy(space);
    }
    if (world) {
      dWorldDestroy(world);
    }
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  // -- set-up --

  GeomInfo* info(Kind k) {
    infos.push_back({k});
    return &infos.back();
  }

  void tag(dGeomID g, Kind k, bool is_static) {
    dGeomSetData(g, info(k));
    dGeomSetCategoryBits(g, is_static ? kStaticBits : kBodyBits);
    dGeomSetCollideBits(g, is_static ? kBodyBits : (kStaticBits | kBodyBits));
  }

  dGeomID static_box(const Vec3& centre, const Vec3& size, Kind k) {
    dGeomID g = dCreateBox(space, size.x(), size.y(), size.z());
    dGeomSetPosition(g, centre.x(), centre.y(), centre.z());
    tag(g, k, true);
    return g;
  }

  void build_world() {
    world = dWorldCreate();
    dWorldSetGravity(world, 0, 0, -9.81);
    dWorldSetERP(world, 0.2);
    dWorldSetCFM(world, 1e-5);
    dWorldSetContactSurfaceLayer(world, 0.0);
    dWorldSetContactMaxCorrectingVel(world, 0.5);
    space = dSimpleSpaceCreate(nullptr);
    contact_group = dJointGroupCreate(0);
  }

  void build_stations() {
    dGeomID table = dCreatePlane(space, 0, 0, 1, 0);
    tag(table, Kind::Table, true);

    // S0: a U open towards -y; the back stop's face is 4.5 cm beyond the nominal ball centre.
    const double x = scene::kStationX;
    static_box({x, scene::kS0Y + 0.05, 0.0075}, {0.16, 0.01, 0.015}, Kind::S0Block);
    for (double side : {-1.0, 1.0}) {
      static_box({x + side * 0.077, scene::kS0Y + 0.0125, 0.0075}, {0.01, 0.085, 0.015},
                 Kind::S0Block);
    }
    // S1, S2: open bins with 5 mm walls and floor.
    for (double y : {scene::kS1Y, scene::kS2Y}) {
      const double s = scene::kBinSide, w = scene::kBinWall, h = scene::kBinHeight;
      const double off = 0.5 * (s - w);
      static_box({x, y, 0.5 * w}, {s, s, w}, Kind::Bin);
      static_box({x, y - off, 0.5 * h}, {s, w, h}, Kind::Bin);
      static_box({x, y + off, 0.5 * h}, {s, w, h}, Kind::Bin);
      static_box({x - off, y, 0.5 * h}, {w, s - 2 * w, h}, Kind::Bin);
      static_box({x + off, y, 0.5 * h}, {w, s - 2 * w, h}, Kind::Bin);
    }
    const Box& o = scene::kObstacle;
    obstacle = static_box(o.centre(), o.size(), Kind::Obstacle);
    if (!config.scene.obstacle) {
      dGeomDisable(obstacle);
    }
  }

  void build_shovel() {
    shovel = dBodyCreate(world);
    dMass total;
    dMassSetZero(&total);
    const auto parts = shovel_parts();
    for (const auto& part : parts) {
      dMass m;
      dMassSetBoxTotal(&m, part.mass, part.size.x(), part.size.y(), part.size.z());
      dMassTranslate(&m, part.centre.x(), part.centre.y(), part.centre.z());
      dMassAdd(&total, &m);
    }
    // ODE wants the centre of mass at the body origin: shift the mass, offset the geoms.
    shovel_com_s = to_vec(total.c);
    dMassTranslate(&total, -total.c[0], -total.c[1], -total.c[2]);
    dBodySetMass(shovel, &total);
    shovel_mass = total.mass;
    shovel_inertia_diag = {total.I[0], total.I[5], total.I[10]};
    tracked_b = shovel::kTrackedPoint.vec() - shovel_com_s;
    for (const auto& part : parts) {
      dGeomID g = dCreateBox(space, part.size.x(), part.size.y(), part.size.z());
      dGeomSetBody(g, shovel);
      const Vec3 c = part.centre - shovel_com_s;
      dGeomSetOffsetPosition(g, c.x(), c.y(), c.z());
      tag(g, Kind::Shovel, false);
    }
    set_shovel_pose(config.scene.shovel);
  }

  void set_shovel_pose(const Pose& tracked) {
    const Vec3 origin = tracked.p - tracked.q * tracked_b;
    dBodySetPosition(shovel, origin.x(), origin.y(), origin.z());
    const dQuaternion q = {tracked.q.w(), tracked.q.x(), tracked.q.y(), tracked.q.z()};
    dBodySetQuaternion(shovel, q);
    dBodySetLinearVel(shovel, 0, 0, 0);
    dBodySetAngularVel(shovel, 0, 0, 0);
    cmd = Command{tracked, Twist{}};
  }

  void build_ball() {
    ball = dBodyCreate(world);
    dMass m;
    const double r = scene::kBallRadius, mass = scene::kBallMass;
    const double inertia = 0.6 * mass * r * r;  // thick-walled shell
    dMassSetParameters(&m, mass, 0, 0, 0, inertia, inertia, inertia, 0, 0, 0);
    dBodySetMass(ball, &m);
    dGeomID g = dCreateSphere(space, r);
    dGeomSetBody(g, ball);
    tag(g, Kind::Ball, false);
    place(ball, config.scene.ball);
  }

  // The duck: body, head and beak spheres on one body (spheres keep the contact count low: one
  // contact per sphere and box).
  void build_duck() {
    duck = dBodyCreate(world);
    struct Part {
      Vec3 c;
      double r;
      double mass;
    };
    const Part parts[] = {{{0, 0, 0}, 0.025, 0.028},
                          {{0, 0.015, 0.026}, 0.015, 0.007},
                          {{0, 0.031, 0.024}, 0.006, 0.001}};
    dMass total;
    dMassSetZero(&total);
    for (const auto& p : parts) {
      dMass m;
      dMassSetSphereTotal(&m, p.mass, p.r);
      dMassTranslate(&m, p.c.x(), p.c.y(), p.c.z());
      dMassAdd(&total, &m);
    }
    const Vec3 com = to_vec(total.c);
    dMassTranslate(&total, -com.x(), -com.y(), -com.z());
    dBodySetMass(duck, &total);
    // A resting duck is taken out of the solver (ODE's auto-disable) and woken by any contact
    // with a moving body; the duck in S1 otherwise doubles the cost of a step.
    dBodySetAutoDisableFlag(duck, 1);
    for (const auto& p : parts) {
      dGeomID g = dCreateSphere(space, p.r);
      dGeomSetBody(g, duck);
      const Vec3 c = p.c - com;
      dGeomSetOffsetPosition(g, c.x(), c.y(), c.z());
      tag(g, Kind::Duck, false);
      duck_geoms.push_back(g);
    }
    // Resting on S1's floor: the body sphere's bottom on the floor.
    const Vec3 resting{scene::kStationX, scene::kS1Y, scene::kBinWall + 0.025 - com.z()};
    if (config.scene.duck_in_s1) {
      place_duck(resting);
    } else {
      park_duck();
    }
  }

  static void place(dBodyID b, const Vec3& p) {
    dBodySetPosition(b, p.x(), p.y(), p.z());
    const dQuaternion q = {1, 0, 0, 0};
    dBodySetQuaternion(b, q);
    dBodySetLinearVel(b, 0, 0, 0);
    dBodySetAngularVel(b, 0, 0, 0);
  }

  void place_duck(const Vec3& p) {
    place(duck, p);
    dBodyEnable(duck);
    for (dGeomID g : duck_geoms) {
      dGeomEnable(g);
    }
    duck_present = true;
  }

  void park_duck() {
    place(duck, kParking.vec());
    dBodyDisable(duck);
    for (dGeomID g : duck_geoms) {
      dGeomDisable(g);
    }
    duck_present = false;
  }

  // -- contacts --

  static void near_callback(void* data, dGeomID a, dGeomID b) {
    static_cast<Impl*>(data)->collide(a, b);
  }

  void collide(dGeomID a, dGeomID b) {
    dBodyID ba = dGeomGetBody(a), bb = dGeomGetBody(b);
    const Kind ka = static_cast<const GeomInfo*>(dGeomGetData(a))->kind;
    const Kind kb = static_cast<const GeomInfo*>(dGeomGetData(b))->kind;
    dContactGeom geoms[kMaxContacts];
    const int n = dCollide(a, b, kMaxContacts, geoms, sizeof(dContactGeom));
    if (n == 0) {
      return;
    }
    note_contact(ka, kb);
    note_contact(kb, ka);

    const bool soft = is_object(ka) || is_object(kb);
    for (int i = 0; i < n; ++i) {
      dContact c{};
      c.geom = geoms[i];
      c.surface.mode = dContactApprox1;
      c.surface.mu = friction(ka, kb);
      if (soft) {
        c.surface.mode |= dContactSoftERP | dContactSoftCFM;
        c.surface.soft_erp = kSoftErp;
        c.surface.soft_cfm = kSoftCfm;
        // Rolling friction on wall contacts together with the contact model floods the LCP with
        // "s <= 0" errors; on floor-like contacts it is what keeps a ball still.
        if (std::abs(geoms[i].normal[2]) > kRollingMinNormalZ) {
          c.surface.mode |= dContactRolling;
          c.surface.rho = c.surface.rho2 = c.surface.rhoN = kRolling;
        }
      }
      dJointID j = dJointCreateContact(world, contact_group, &c);
      dJointAttach(j, ba, bb);
    }
  }

  void note_contact(Kind self, Kind other) {
    const auto now = static_cast<std::int64_t>(step_count);
    if (self == Kind::Ball && is_support(other)) {
      ball_grip.touched(now);
    }
    if (self == Kind::Duck && is_support(other)) {
      duck_grip.touched(now);
    }
    if (self == Kind::Shovel && other == Kind::Obstacle) {
      contact_log.shovel_hit_obstacle = true;
    }
    if (self == Kind::Shovel && other == Kind::Bin) {
      contact_log.shovel_hit_bin = true;
    }
  }

  // -- controller --

  Pose tracked_pose() const {
    const Vec3 origin = to_vec(dBodyGetPosition(shovel));
    const dReal* q = dBodyGetQuaternion(shovel);
    const Quat rot(q[0], q[1], q[2], q[3]);
    return {origin + rot * tracked_b, rot};
  }

  Twist tracked_twist() const {
    const dReal* q = dBodyGetQuaternion(shovel);
    const Quat rot(q[0], q[1], q[2], q[3]);
    const Vec3 w = to_vec(dBodyGetAngularVel(shovel));
    return {to_vec(dBodyGetLinearVel(shovel)) + w.cross(rot * tracked_b), w};
  }

  // F = Kp (x_d - x) + Kd (v_d - v) at the tracked point, m g at the centre of mass;
  // tau = Kr log(q_d q*) + D (w_d - w) with D = 2 zeta sqrt(Kr I) per body axis.
  void apply_impedance() {
    const ImpedanceGains& g = config.gains;
    const Pose x = tracked_pose();
    const Twist v = tracked_twist();
    Vec3 force = g.kp * (cmd.pose.p - x.p) + g.kd * (cmd.velocity.v - v.v);
    if (force.norm() > g.force_limit) {
      force *= g.force_limit / force.norm();
    }
    dBodyAddForceAtPos(shovel, force.x(), force.y(), force.z(), x.p.x(), x.p.y(), x.p.z());
    dBodyAddForce(shovel, 0, 0, shovel_mass * 9.81);

    const Vec3 err = detail::log_map(cmd.pose.q * x.q.conjugate());
    const Vec3 w_err_body = x.q.conjugate() * (cmd.velocity.w - v.w);
    const Vec3 damping = 2.0 * g.zeta_r * (g.kr * shovel_inertia_diag).cwiseSqrt();
    Vec3 torque = g.kr * err + x.q * damping.cwiseProduct(w_err_body);
    if (torque.norm() > g.torque_limit) {
      torque *= g.torque_limit / torque.norm();
    }
    dBodyAddTorque(shovel, torque.x(), torque.y(), torque.z());
  }

  // -- sensors --

  Vec3 ball_pos() const { return to_vec(dBodyGetPosition(ball)); }

  // The object's centre lies over the blade: within its width (and the lips), along its length,
  // at most 8 cm above its top face.
  bool over_blade(dBodyID body) const {
    const Pose s = shovel_frame_pose();
    const Vec3 local = s.q.conjugate() * (to_vec(dBodyGetPosition(body)) - s.p);
    const double half = 0.5 * shovel::kBladeWidth + 0.006;
    return std::abs(local.x()) <= half && local.y() >= -0.005 &&
           local.y() <= shovel::kBladeLength + 0.01 && local.z() >= 0.0 && local.z() <= 0.08;
  }

  Pose shovel_frame_pose() const {
    const Pose t = tracked_pose();
    return {t.p - t.q * shovel::kTrackedPoint.vec(), t.q};
  }

  bool ball_held() const { return ball_grip.held; }
  bool duck_held() const { return duck_present && duck_grip.held; }

  bool occupied(const Box& volume) const {
    if (volume.contains(ball_pos()) && !ball_held()) {
      return true;
    }
    return duck_present && volume.contains(to_vec(dBodyGetPosition(duck))) && !duck_held();
  }

  Features truth() const {
    Features f;
    f[Feature::S0] = occupied(scene::kS0Volume);
    f[Feature::S1] = occupied(scene::kS1Volume);
    f[Feature::S2] = occupied(scene::kS2Volume);
    f[Feature::OBS] = dGeomIsEnabled(obstacle) != 0;
    f[Feature::SHOVEL] = ball_held() || duck_held();
    return f;
  }

  void capture_frame() {
    const SensorConfig& s = config.sensors;
    Features f = truth();
    for (bool& v : f.value) {
      if (s.flip_prob > 0.0 && rng.uniform() < s.flip_prob) {
        v = !v;
      }
    }
    Pose p = tracked_pose();
    if (s.pos_sigma > 0.0) {
      p.p += rng.normal3(s.pos_sigma);
    }
    if (s.rot_sigma > 0.0) {
      p.q = (detail::exp_map(rng.normal3(s.rot_sigma)) * p.q).normalized();
    }
    push(feature_queue, f, s.feature_latency_frames, delivered_features);
    push(pose_queue, p, s.pose_latency_frames, delivered_pose);
  }

  template <class T>
  static void push(std::deque<T>& queue, const T& value, int latency, T& delivered) {
    if (queue.empty()) {
      queue.assign(static_cast<std::size_t>(std::max(latency, 0)) + 1, value);
    }
    queue.push_back(value);
    queue.pop_front();
    delivered = queue.front();
  }

  // -- disturbances --

  void apply(Disturbance d) {
    switch (d) {
      case Disturbance::S1Occupied:
        place_duck(kDuckDropPoint.vec());
        break;
      case Disturbance::S1Free:
        if (duck_present) {
          park_duck();
        }
        if (scene::kS1Volume.contains(ball_pos())) {
          place(ball, kParking.vec());
        }
        break;
      case Disturbance::Obstacle:
        dGeomEnable(obstacle);
        break;
      case Disturbance::ObstacleFree:
        dGeomDisable(obstacle);
        break;
      case Disturbance::BallDrop:
        drop_ball(scene::kDropSpot.vec());
        break;
    }
  }

  // The ball is taken off the shovel and put to rest at `spot`.
  void drop_ball(const Vec3& spot) {
    place(ball, spot);
    ball_grip.reset(static_cast<std::int64_t>(step_count));
  }

  void run_due_disturbances(double now) {
    while (!schedule.empty() && schedule.front().at <= now + 1e-12) {
      const Disturbance d = schedule.front().kind;
      schedule.erase(schedule.begin());
      apply(d);
    }
  }

  double now() const { return static_cast<double>(step_count) * kDt; }

  // A body coming to rest under rolling friction has velocities that decay geometrically into
  // denormal numbers, which make ODE's LCP report "s <= 0" every step (and run slowly). Velocity
  // components below 1e-12 are physically nothing: set them to zero.
  static void quench(dBodyID b) {
    auto flush = [](const dReal* v, auto set) {
      dReal out[3];
      bool changed = false;
      for (int i = 0; i < 3; ++i) {
        out[i] = std::abs(v[i]) < 1e-12 ? 0.0 : v[i];
        changed = changed || out[i] != v[i];
      }
      if (changed) {
        set(out);
      }
    };
    flush(dBodyGetLinearVel(b), [b](const dReal* v) { dBodySetLinearVel(b, v[0], v[1], v[2]); });
    flush(dBodyGetAngularVel(b), [b](const dReal* v) { dBodySetAngularVel(b, v[0], v[1], v[2]); });
  }

  void step() {
    run_due_disturbances(now());
    apply_impedance();
    dSpaceCollide(space, this, &Impl::near_callback);
    g_step_time = now();
    dWorldStep(world, kDt);
    dJointGroupEmpty(contact_group);
    for (dBodyID b : {shovel, ball, duck}) {
      quench(b);
    }
    const auto now_step = static_cast<std::int64_t>(step_count);
    ball_grip.update(now_step, over_blade(ball));
    duck_grip.update(now_step, duck_present && over_blade(duck));
    ++step_count;
    frame_now = step_count % static_cast<std::uint64_t>(frame_steps) == 0;
    if (frame_now) {
      capture_frame();
    }
  }
};

Plant::Plant(const PlantConfig& config) : impl_(std::make_unique<Impl>(config)) {
  init_ode_once();
  dRandSetSeed(static_cast<unsigned long>(config.seed));
  Impl& m = *impl_;
  const double period = config.sensors.frame_period;
  m.frame_steps = period <= 0.0 ? 1 : std::max(1, static_cast<int>(std::lround(period / kDt)));
  m.build_world();
  m.build_stations();
  m.build_shovel();
  m.build_ball();
  m.build_duck();
  m.capture_frame();  // the frame at t = 0, so that readings exist before the first step
  m.frame_now = true;
}

Plant::~Plant() = default;

void Plant::command(const Command& c) {
  impl_->cmd = c;
}
void Plant::step() {
  impl_->step();
}
double Plant::time() const {
  return impl_->now();
}
std::uint64_t Plant::steps() const {
  return impl_->step_count;
}
Pose Plant::true_pose() const {
  return impl_->tracked_pose();
}
Twist Plant::true_twist() const {
  return impl_->tracked_twist();
}
Pose Plant::tip_pose() const {
  return tip_from_tracked(impl_->tracked_pose());
}
const Command& Plant::last_command() const {
  return impl_->cmd;
}
const Pose& Plant::measured_pose() const {
  return impl_->delivered_pose;
}
const Features& Plant::features() const {
  return impl_->delivered_features;
}
bool Plant::new_frame() const {
  return impl_->frame_now;
}
Features Plant::true_features() const {
  return impl_->truth();
}
void Plant::apply(Disturbance d) {
  impl_->apply(d);
}

void Plant::schedule(Disturbance d, double at) {
  auto& s = impl_->schedule;
  auto it = std::upper_bound(s.begin(), s.end(), at,
                             [](double t, const Impl::Scheduled& e) { return t < e.at; });
  s.insert(it, {d, at});
}

void Plant::drop_ball(const Vec3& spot) {
  impl_->drop_ball(spot);
}
Vec3 Plant::ball_position() const {
  return impl_->ball_pos();
}
Vec3 Plant::ball_velocity() const {
  return to_vec(dBodyGetLinearVel(impl_->ball));
}
bool Plant::ball_on_shovel() const {
  return impl_->ball_held();
}

std::optional<Vec3> Plant::duck_position() const {
  if (!impl_->duck_present) {
    return std::nullopt;
  }
  return to_vec(dBodyGetPosition(impl_->duck));
}

bool Plant::obstacle_present() const {
  return dGeomIsEnabled(impl_->obstacle) != 0;
}
const ContactLog& Plant::contacts() const {
  return impl_->contact_log;
}

}  // namespace btdmp::plant
