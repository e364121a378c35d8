// Config::end_hold_us: the last DMP of an action's chain keeps integrating for the hold before the
// slot reports Success, so a state change seen late still halts a Running action. Expected
// values come from the DMP integrated on its own, from tau / dt, and from ceil(hold / dt) by hand.
#include <cmath>
#include <cstdint>
#include <vector>

#include <catch2/catch.hpp>

#include "btdmp/rt/controller.hpp"
#include "reference_model.hpp"

using namespace btdmp;
using rt::Status;

namespace {

using Ctl = rt::Controller<test::kReferenceCapacity>;

// The reference DMPs last tau = 5 s: 5000 cycles at the default dt of 1 ms.
constexpr int kDmpCycles = 5000;

rt::Config loose_config(std::uint32_t end_hold_us = 0) {
  rt::Config c;
  c.limits.max_speed = 100;
  c.limits.max_acceleration = 1e4;
  c.limits.max_angular_speed = 100;
  c.limits.max_angular_acceleration = 1e4;
  c.end_hold_us = end_hold_us;
  return c;
}

// The shape of a learned tree, on the reference model's tables:
//   ReactiveFallback
//     ReactiveSequence(feature 0, Action A)   A = action 6, or the chain DMP 6, 7, 8
//     ReactiveSequence(feature 1, Action 1)
// Node 4 is Action A, node 6 Action 1.
constexpr rt::Node kNodes[7] = {{rt::NodeKind::ReactiveFallback, 1, 2, 0},
                                {rt::NodeKind::ReactiveSequence, 3, 2, 0},
                                {rt::NodeKind::ReactiveSequence, 5, 2, 0},
                                {rt::NodeKind::Condition, 0, 0, 0},
                                {rt::NodeKind::Action, 0, 0, 6},
                                {rt::NodeKind::Condition, 0, 0, 1},
                                {rt::NodeKind::Action, 0, 0, 1}};
constexpr std::uint16_t kActionNode = 4;
// Actions 0..8 are DMPs 0..8, except that with the chain action 6 plays DMPs 6, 7, 8.
constexpr rt::ActionSpec kChainActions[9] = {{0, 1}, {1, 1}, {2, 1}, {3, 1}, {4, 1},
                                             {5, 1}, {6, 3}, {7, 1}, {8, 1}};

rt::Model tree_model(bool chain) {
  rt::Model m = test::reference_model();
  m.nodes = kNodes;
  m.node_count = 7;
  if (chain) m.actions = kChainActions;
  return m;
}

struct Rig {
  rt::Model model;
  Ctl ctl;
  rt::Inputs in{};
  rt::Outputs out{};
  int cycles = 0;

  explicit Rig(const rt::Config& config, bool chain = false) : model(tree_model(chain)) {
    REQUIRE(ctl.init(model, config) == rt::InitError::Ok);
    for (int i = 0; i < 3; ++i) in.position[i] = test::kReferenceStart[i];
    for (int i = 0; i < 4; ++i) in.quaternion[i] = test::kReferenceStart[3 + i];
    set_features(1, 0);  // the first branch applies
  }
  void set_features(rt::real f0, rt::real f1) {
    in.features[0] = f0;
    in.features[1] = f1;
  }
  void step() {
    in.now_us += 1000;
    in.stamp_us = in.now_us;
    ctl.step(in, out);
    REQUIRE(out.fault == rt::Fault::None);
    ++cycles;
  }
  // Steps until the root reports Success; returns the cycle (1-based) it did.
  int run_to_success(int limit) {
    while (cycles < limit) {
      step();
      if (out.status == Status::Success) return cycles;
    }
    return -1;
  }
};

double dist(const rt::real* a, const rt::real* b, int n) {
  double s = 0;
  for (int i = 0; i < n; ++i) s += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
  return std::sqrt(s);
}

double norm(const rt::real* a, int n) {
  const rt::real zero[3] = {0, 0, 0};
  return dist(a, zero, n);
}

// DMP `id` of the reference model integrated on its own from the reference start at rest.
struct Reference {
  rt::DmpState dmp{};
  rt::DmpDim dims[rt::kMaxPosDims + 3];
  rt::real p[3], v[3], a[3], q[4], w[3], dw[3];

  explicit Reference(int id) {
    const rt::Model& m = test::reference_model();
    rt::real p0[3], q0[4];
    for (int i = 0; i < 3; ++i) p0[i] = static_cast<rt::real>(test::kReferenceStart[i]);
    for (int i = 0; i < 4; ++i) q0[i] = static_cast<rt::real>(test::kReferenceStart[3 + i]);
    const rt::real zero[3] = {0, 0, 0};
    REQUIRE(rt::dmp_start(dmp, dims, rt::kMaxPosDims + 3, m.dmps[id], m.params,
                          rt::DmpStart{p0, zero, q0, zero, nullptr, 1},
                          rt::real(0.001)) == rt::DmpError::Ok);
  }
  void step() {
    rt::dmp_step(dmp);
    rt::dmp_read(dmp, rt::DmpOutput{p, v, a, q, w, dw});
  }
};

}  // namespace

TEST_CASE("end_hold_us: init rejects a hold above the cap; cycles are ceil(hold / period)") {
  Ctl ctl;
  const rt::Model m = tree_model(false);
  CHECK(ctl.init(m, loose_config(rt::kMaxEndHoldUs)) == rt::InitError::Ok);
  CHECK(ctl.core().hold_cycles == 10000);  // 10 s at 1 ms
  CHECK(ctl.init(m, loose_config(rt::kMaxEndHoldUs + 1)) == rt::InitError::BadConfig);
  CHECK(ctl.init(m, loose_config(0xFFFF'FFFFu)) == rt::InitError::BadConfig);
  rt::Config c = loose_config(rt::kMaxEndHoldUs);
  c.period_us = 1;  // the longest hold at the shortest period: 1e7 cycles
  CHECK(ctl.init(m, c) == rt::InitError::Ok);
  CHECK(ctl.core().hold_cycles == 10'000'000);
  // ceil(hold / period): whole multiples hold exactly that many cycles, the rest round up.
  CHECK(ctl.init(m, loose_config(0)) == rt::InitError::Ok);
  CHECK(ctl.core().hold_cycles == 0);
  CHECK(ctl.init(m, loose_config(100000)) == rt::InitError::Ok);
  CHECK(ctl.core().hold_cycles == 100);
  CHECK(ctl.init(m, loose_config(2500)) == rt::InitError::Ok);
  CHECK(ctl.core().hold_cycles == 3);
  CHECK(ctl.init(m, loose_config(1100)) == rt::InitError::Ok);
  CHECK(ctl.core().hold_cycles == 2);
  CHECK(ctl.init(m, loose_config(1)) == rt::InitError::Ok);
  CHECK(ctl.core().hold_cycles == 1);
  c = loose_config(50000);
  c.period_us = 33333;  // 30 Hz: 1.5 periods, 2 cycles
  CHECK(ctl.init(m, c) == rt::InitError::Ok);
  CHECK(ctl.core().hold_cycles == 2);
  c = loose_config(100000);
  c.period_us = 200;  // 5 kHz: 500 cycles
  CHECK(ctl.init(m, c) == rt::InitError::Ok);
  CHECK(ctl.core().hold_cycles == 500);
  c.period_us = rt::kMaxPeriodUs + 1;
  CHECK(ctl.init(m, c) == rt::InitError::BadConfig);
  c.period_us = 0;
  CHECK(ctl.init(m, c) == rt::InitError::BadConfig);
}

TEST_CASE("end_hold_us = 0: Success the cycle after the DMP's duration, then a restart") {
  Rig rig(loose_config(0));
  Reference ref(6);
  for (int k = 1; k <= kDmpCycles; ++k) {
    rig.step();
    ref.step();
    REQUIRE(rig.out.status == Status::Running);
    for (int i = 0; i < 3; ++i) REQUIRE(rig.out.position[i] == ref.p[i]);
    for (int i = 0; i < 3; ++i) REQUIRE(rig.out.velocity[i] == ref.v[i]);
    // The DMP ends on cycle tau / dt: the slot reports Success and the action stops playing.
    REQUIRE(rig.out.active_action == (k < kDmpCycles ? 6 : rt::kNoAction));
    REQUIRE(rig.ctl.core().slot.progress == (k < kDmpCycles ? Status::Running : Status::Success));
  }
  // The tree reads the slot's Success on the next tick.
  rig.step();
  CHECK(rig.out.status == Status::Success);
  CHECK(rig.out.active_action == rt::kNoAction);
  // Conditions unchanged: the next tick restarts the action (a new chain from the command).
  rig.step();
  CHECK(rig.out.status == Status::Running);
  CHECK(rig.out.active_action == 6);
  CHECK(rig.ctl.core().dmp.steps == 1);
}

TEST_CASE("end_hold_us: Success ceil(hold / dt) cycles later, the DMP converging meanwhile") {
  const std::uint32_t hold_us = GENERATE(100000u, 2500u, 2000000u, rt::kMaxEndHoldUs);
  const int hold_cycles = static_cast<int>(std::ceil(hold_us / 1000.0));  // 100, 3, 2000, 10000
  Rig plain(loose_config(0));
  const int plain_success = plain.run_to_success(20000);
  CHECK(plain_success == kDmpCycles + 1);

  Rig rig(loose_config(hold_us));
  Reference ref(6);
  const rt::Model& m = test::reference_model();
  const rt::real* goal = rt::dmp_goal(m, 6);
  double goal_dist_prev = 0;
  double speed_at_end = 0;
  double goal_dist_at_end = 0;
  const int last = kDmpCycles + hold_cycles;
  for (int k = 1; k < last; ++k) {
    rig.step();
    ref.step();
    // The hold keeps integrating the same DMP: the command is still that DMP, bit for bit.
    REQUIRE(rig.out.active_action == 6);
    REQUIRE(rig.out.active_node == kActionNode);
    for (int i = 0; i < 3; ++i) REQUIRE(rig.out.position[i] == ref.p[i]);
    for (int i = 0; i < 3; ++i) REQUIRE(rig.out.velocity[i] == ref.v[i]);
    // ... and the Action stays Running, the slot too.
    REQUIRE(rig.out.status == Status::Running);
    REQUIRE(rig.ctl.core().nodes[kActionNode].status == Status::Running);
    const double goal_dist = dist(rig.out.position, goal, 3);
    if (k == kDmpCycles) {
      speed_at_end = norm(rig.out.velocity, 3);
      goal_dist_at_end = goal_dist;
    }
    if (k > kDmpCycles) {
      REQUIRE(rig.ctl.core().dmp.steps == static_cast<std::uint32_t>(k));  // past tau
      REQUIRE(rig.ctl.core().slot.progress == Status::Running);
      // Converging: not moving away from the goal (a float rounding of slack).
      if (hold_cycles >= 100) REQUIRE(goal_dist <= goal_dist_prev + 1e-6);
    }
    goal_dist_prev = goal_dist;
  }
  // The last cycle of the hold: still the DMP's sample, then the slot reports Success.
  rig.step();
  ref.step();
  for (int i = 0; i < 3; ++i) CHECK(rig.out.position[i] == ref.p[i]);
  CHECK(rig.out.active_action == rt::kNoAction);
  CHECK(rig.ctl.core().slot.progress == Status::Success);
  CHECK(rig.out.status == Status::Running);
  rig.step();
  CHECK(rig.out.status == Status::Success);
  CHECK(rig.cycles - plain_success == hold_cycles);
  if (hold_cycles >= 2000) {
    // Past tau the slow mode is the phase: s = exp(-alpha t / tau) (the spring's time constant
    // tau / sqrt(K) = 0.25 s is 5 times faster), and with it the forcing and the distance to the
    // goal. After a hold of T: a factor exp(-alpha T / tau) = 0.20 for 2 s, 3.4e-4 for 10 s.
    const double fade = std::exp(-4.0 * hold_cycles * 0.001 / 5.0);
    CHECK(speed_at_end > 1e-3);
    CHECK(goal_dist_prev < 1.5 * fade * goal_dist_at_end);
    CHECK(norm(ref.v, 3) < 1.5 * fade * speed_at_end);
    if (hold_cycles >= 10000) {
      CHECK(goal_dist_prev < 1e-5);  // at rest on the goal
      CHECK(norm(ref.v, 3) < 1e-5);
    }
  }
}

TEST_CASE("end_hold_us: a condition change during the hold halts the action and switches") {
  constexpr std::uint32_t kHoldUs = 100000;  // 100 cycles
  // The state change is seen 50 cycles after the chain ended (perception latency).
  constexpr int kSeen = kDmpCycles + 50;
  SECTION("with the hold: the next branch starts from the commanded state") {
    Rig rig(loose_config(kHoldUs));
    while (rig.cycles < kSeen - 1) {
      rig.step();
      REQUIRE(rig.out.active_action == 6);  // one start, no restart
    }
    REQUIRE(rig.out.status == Status::Running);
    const rt::Outputs before = rig.out;
    rig.set_features(0, 1);
    rig.step();
    CHECK(rig.out.status == Status::Running);
    CHECK(rig.out.active_action == 1);
    CHECK(rig.out.active_node == 6);
    CHECK(rig.ctl.core().nodes[kActionNode].status == Status::Idle);  // halted
    CHECK(rig.ctl.core().dmp.steps == 1);                             // DMP 1 from its start
    // No jump: the new DMP starts from the command, at the command's velocity (which the hold
    // has almost brought to rest), and moves one period from there.
    const double v_before = norm(before.velocity, 3);
    CHECK(dist(rig.out.position, before.position, 3) <= (v_before + 1e-3) * 0.001 * 1.5 + 1e-9);
    CHECK(dist(rig.out.velocity, before.velocity, 3) < 0.05);
    // Action 6 appeared once: no restart.
    for (int k = 0; k < 200; ++k) {
      rig.step();
      REQUIRE(rig.out.active_action == 1);
    }
  }
  SECTION("without it: the chain already succeeded and restarted before the change is seen") {
    Rig rig(loose_config(0));
    int starts = 0;
    std::uint16_t last = rt::kNoAction;
    while (rig.cycles < kSeen - 1) {
      rig.step();
      starts += rig.out.active_action == 6 && last != 6;
      last = rig.out.active_action;
    }
    CHECK(starts == 2);                         // the "re-scoop": action 6 again, from its own goal
    CHECK(rig.ctl.core().dmp.steps == 50 - 2);  // Success at 5001, restart at 5002
  }
}

TEST_CASE("end_hold_us: intermediate DMPs of a chain hand over at their duration") {
  constexpr std::uint32_t kHoldUs = 100000;  // 100 cycles
  Rig plain(loose_config(0), true);
  Rig rig(loose_config(kHoldUs), true);
  std::vector<int> plain_switch, hold_switch;  // cycles on which active_dmp changed
  std::uint16_t plain_dmp = rt::kNoAction, hold_dmp = rt::kNoAction;
  int plain_success = -1;
  for (int k = 1; k <= 3 * kDmpCycles + 200; ++k) {
    rig.step();
    if (rig.out.active_dmp != hold_dmp) {
      hold_dmp = rig.out.active_dmp;
      hold_switch.push_back(k);
    }
    if (plain_success < 0) {
      plain.step();
      if (plain.out.active_dmp != plain_dmp) {
        plain_dmp = plain.out.active_dmp;
        plain_switch.push_back(k);
      }
      if (plain.out.status == Status::Success) plain_success = k;
      // Until the chain's end, the hold changes nothing.
      if (k <= 3 * kDmpCycles) {
        for (int i = 0; i < 3; ++i) REQUIRE(rig.out.position[i] == plain.out.position[i]);
        for (int i = 0; i < 3; ++i) REQUIRE(rig.out.velocity[i] == plain.out.velocity[i]);
      }
      if (k < 3 * kDmpCycles) REQUIRE(rig.out.active_dmp == plain.out.active_dmp);
    }
    if (k >= 3 * kDmpCycles && k < 3 * kDmpCycles + 100) {
      REQUIRE(rig.out.active_dmp == 8);  // holding on the last DMP
      REQUIRE(rig.out.status == Status::Running);
    }
  }
  REQUIRE(plain_switch.size() == 4);
  REQUIRE(hold_switch.size() >= 4);
  // DMP 6 from cycle 1; DMP 7 takes over on the cycle DMP 6 ends (5000), DMP 8 on 10000.
  CHECK(hold_switch[0] == 1);
  CHECK(hold_switch[1] == kDmpCycles);
  CHECK(hold_switch[2] == 2 * kDmpCycles);
  CHECK(std::vector<int>(plain_switch.begin(), plain_switch.begin() + 3) ==
        std::vector<int>(hold_switch.begin(), hold_switch.begin() + 3));
  // The chain's end: without the hold DMP 8 stops on the cycle it ends (15000) and the root
  // succeeds on the next tick; with it, both 100 cycles later.
  CHECK(plain_success == 3 * kDmpCycles + 1);
  CHECK(plain_switch[3] == 3 * kDmpCycles);  // kNoAction
  CHECK(hold_switch[3] == 3 * kDmpCycles + 100);
}
