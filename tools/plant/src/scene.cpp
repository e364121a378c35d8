// The scoop scene in ODE: the world, the stations and bins, the shovel, the ball and the duck
// (Plant::Impl, see plant_impl.hpp).
#include <ode/ode.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "plant_impl.hpp"

namespace btdmp::plant {

namespace {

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

}  // namespace

GeomInfo* Plant::Impl::info(Kind k) {
  infos.push_back({k});
  return &infos.back();
}

void Plant::Impl::tag(dGeomID g, Kind k, bool is_static) {
  dGeomSetData(g, info(k));
  dGeomSetCategoryBits(g, is_static ? kStaticBits : kBodyBits);
  dGeomSetCollideBits(g, is_static ? kBodyBits : (kStaticBits | kBodyBits));
}

dGeomID Plant::Impl::static_box(const Vec3& centre, const Vec3& size, Kind k) {
  dGeomID g = dCreateBox(space, size.x(), size.y(), size.z());
  dGeomSetPosition(g, centre.x(), centre.y(), centre.z());
  tag(g, k, true);
  return g;
}

void Plant::Impl::build_world() {
  world = dWorldCreate();
  dWorldSetGravity(world, 0, 0, -9.81);
  dWorldSetERP(world, 0.2);
  dWorldSetCFM(world, 1e-5);
  dWorldSetContactSurfaceLayer(world, 0.0);
  dWorldSetContactMaxCorrectingVel(world, 0.5);
  space = dSimpleSpaceCreate(nullptr);
  contact_group = dJointGroupCreate(0);
}

namespace {

struct BlockSpec {
  Vec3 centre, size;
};

// S0: a U open towards -y; the back stop's face is 4.5 cm beyond the nominal ball centre.
std::array<BlockSpec, 3> s0_blocks() {
  const double x = scene::kStationX;
  return {{{Vec3(x, scene::kS0Y + 0.05, 0.0075), Vec3(0.16, 0.01, 0.015)},
           {Vec3(x - 0.077, scene::kS0Y + 0.0125, 0.0075), Vec3(0.01, 0.085, 0.015)},
           {Vec3(x + 0.077, scene::kS0Y + 0.0125, 0.0075), Vec3(0.01, 0.085, 0.015)}}};
}

// Where a ball put down at `p` comes to rest against S0: a person cannot place it inside the
// station's blocks, so a start that would overlap one (the realistic profile's +-2 cm reaches
// 8 mm into the back stop, and ODE then fires the ball out of the station) is moved
// horizontally, away from the block, until it just touches it (1 mm clear). Starts clear of
// every block, which includes every start of the ideal profile's +-1 cm, are kept exactly.
Vec3 clear_of_s0(Vec3 p) {
  const double r = scene::kBallRadius;
  for (const BlockSpec& b : s0_blocks()) {
    const Vec3 lo = b.centre - 0.5 * b.size, hi = b.centre + 0.5 * b.size;
    const double dz = std::max(0.0, p.z() - hi.z());
    if (dz >= r) continue;
    const double reach = std::sqrt(r * r - dz * dz) + 0.001;  // horizontal contact distance
    const Vec3 near(std::clamp(p.x(), lo.x(), hi.x()), std::clamp(p.y(), lo.y(), hi.y()), p.z());
    Vec3 away = p - near;
    away.z() = 0;
    const double d = away.norm();
    if (d >= reach || d == 0.0) continue;  // clear, or centred above the block (not a start)
    p += (reach - d) / d * away;
  }
  return p;
}

}  // namespace

void Plant::Impl::build_stations() {
  dGeomID table = dCreatePlane(space, 0, 0, 1, 0);
  tag(table, Kind::Table, true);

  for (const BlockSpec& b : s0_blocks()) static_box(b.centre, b.size, Kind::S0Block);
  const double x = scene::kStationX;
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

void Plant::Impl::build_shovel() {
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

void Plant::Impl::set_shovel_pose(const Pose& tracked) {
  const Vec3 origin = tracked.p - tracked.q * tracked_b;
  dBodySetPosition(shovel, origin.x(), origin.y(), origin.z());
  const dQuaternion q = {tracked.q.w(), tracked.q.x(), tracked.q.y(), tracked.q.z()};
  dBodySetQuaternion(shovel, q);
  dBodySetLinearVel(shovel, 0, 0, 0);
  dBodySetAngularVel(shovel, 0, 0, 0);
  cmd = Command{tracked, Twist{}};
}

void Plant::Impl::build_ball() {
  ball = dBodyCreate(world);
  dMass m;
  const double r = scene::kBallRadius, mass = scene::kBallMass;
  const double inertia = 0.6 * mass * r * r;  // thick-walled shell
  dMassSetParameters(&m, mass, 0, 0, 0, inertia, inertia, inertia, 0, 0, 0);
  dBodySetMass(ball, &m);
  dGeomID g = dCreateSphere(space, r);
  dGeomSetBody(g, ball);
  tag(g, Kind::Ball, false);
  place(ball, clear_of_s0(config.scene.ball));
}

// The duck: body, head and beak spheres on one body (spheres keep the contact count low: one
// contact per sphere and box).
void Plant::Impl::build_duck() {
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

void Plant::Impl::place(dBodyID b, const Vec3& p) {
  dBodySetPosition(b, p.x(), p.y(), p.z());
  const dQuaternion q = {1, 0, 0, 0};
  dBodySetQuaternion(b, q);
  dBodySetLinearVel(b, 0, 0, 0);
  dBodySetAngularVel(b, 0, 0, 0);
}

void Plant::Impl::place_duck(const Vec3& p) {
  place(duck, p);
  dBodyEnable(duck);
  for (dGeomID g : duck_geoms) {
    dGeomEnable(g);
  }
  duck_present = true;
}

void Plant::Impl::park_duck() {
  place(duck, kParking.vec());
  dBodyDisable(duck);
  for (dGeomID g : duck_geoms) {
    dGeomDisable(g);
  }
  duck_present = false;
}

}  // namespace btdmp::plant
