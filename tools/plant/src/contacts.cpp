// The contact model: which geoms touch, with what friction and softness, and what the contacts
// tell (supports touched, the shovel hitting the obstacle or a bin).
#include <ode/ode.h>

#include <cmath>

#include "plant_impl.hpp"

namespace btdmp::plant {

namespace {

constexpr int kMaxContacts = 8;
constexpr double kRolling = 0.0015;  // m, rolling friction (docs/plant.md, "Contacts and world")
constexpr double kRollingMinNormalZ = 0.5;  // cos 60 deg: rolling only on floor-like contacts
constexpr double kSoftErp = 0.2;
constexpr double kSoftCfm = 1e-4;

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

}  // namespace

void Plant::Impl::near_callback(void* data, dGeomID a, dGeomID b) {
  static_cast<Impl*>(data)->collide(a, b);
}

void Plant::Impl::collide(dGeomID a, dGeomID b) {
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

void Plant::Impl::note_contact(Kind self, Kind other) {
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

}  // namespace btdmp::plant
