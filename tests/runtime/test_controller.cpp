// The control cycle on the reference model: what it commands, how it switches, how it faults.
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include <catch2/catch.hpp>

#include "btdmp/rt/controller.hpp"
#include "btdmp/rt/testing.hpp"
#include "reference_model.hpp"
#include "trace_history.hpp"

using namespace btdmp;
using rt::Fault;
using rt::Status;

namespace {

using Ctl = rt::Controller<test::kReferenceCapacity>;

rt::Config loose_config() {
  rt::Config c;
  c.limits.max_speed = 100;
  c.limits.max_acceleration = 1e4;
  c.limits.max_angular_speed = 100;
  c.limits.max_angular_acceleration = 1e4;
  return c;
}

struct Rig {
  Ctl ctl;
  rt::Inputs in{};
  rt::Outputs out{};

  explicit Rig(const rt::Config& config = loose_config(), bool reactive = false) {
    REQUIRE(ctl.init(test::reference_model(reactive), config) == rt::InitError::Ok);
    for (int i = 0; i < 3; ++i) in.position[i] = test::kReferenceStart[i];
    for (int i = 0; i < 4; ++i) in.quaternion[i] = test::kReferenceStart[3 + i];
    set_features({0, 1, 0, 1, 1, 1});  // only Sequence 3 can run
  }
  void set_features(std::vector<rt::real> f) {
    for (std::size_t i = 0; i < f.size(); ++i) in.features[i] = f[i];
  }
  rt::StepResult step() {
    in.now_us += 1000;
    in.stamp_us = in.now_us;
    return ctl.step(in, out);
  }
};

// Constant-initialised: sits in .bss like a target's controller, no constructor runs.
constinit Ctl g_static_controller;

double dist(const rt::real* a, const rt::real* b, int n) {
  double s = 0;
  for (int i = 0; i < n; ++i) s += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
  return std::sqrt(s);
}

}  // namespace

TEST_CASE("init rejects a bad model and a bad configuration") {
  Ctl ctl;
  rt::Model broken = test::reference_model();
  broken.feature_count = 3;  // conditions read features 3..5
  const rt::InitResult r = ctl.init(broken, loose_config());
  CHECK(r == rt::InitError::BadModel);
  CHECK(r.model == rt::ModelError::UnknownFeature);
  // The first node, in table order, whose condition reads a feature beyond the three.
  std::uint32_t first_bad = 0;
  while (!(broken.nodes[first_bad].kind == rt::NodeKind::Condition &&
           broken.conditions[broken.nodes[first_bad].arg].feature >= 3)) {
    ++first_bad;
  }
  CHECK(r.model.table == rt::Table::Nodes);
  CHECK(r.model.index == first_bad);
  rt::Config c = loose_config();
  c.period_us = 0;
  CHECK(ctl.init(test::reference_model(), c) == rt::InitError::BadConfig);
  c = loose_config();
  c.bt_divisor = 0;
  CHECK(ctl.init(test::reference_model(), c) == rt::InitError::BadConfig);
  c = loose_config();
  c.limits.max_speed = -1;
  CHECK(ctl.init(test::reference_model(), c) == rt::InitError::BadConfig);
}

TEST_CASE("the command is the DMP integrated from the measured start, when limits do not bind") {
  Rig rig;
  // The same DMP integrated on its own from the same state.
  const rt::Model& m = test::reference_model();
  rt::DmpState dmp{};
  rt::DmpDim dims[rt::kMaxPosDims + 3];
  rt::real p0[3], q0[4];
  for (int i = 0; i < 3; ++i) p0[i] = rig.in.position[i];
  for (int i = 0; i < 4; ++i) q0[i] = rig.in.quaternion[i];
  const rt::real zero[3] = {0, 0, 0};
  REQUIRE(rt::dmp_start(dmp, dims, rt::kMaxPosDims + 3, m.dmps[6], m.params,
                        rt::DmpStart{p0, zero, q0, zero, nullptr, 1},
                        rt::real(0.001)) == rt::DmpError::Ok);
  for (int k = 0; k < 3000; ++k) {
    rig.step();
    REQUIRE(rig.out.fault == Fault::None);
    REQUIRE(rig.out.status == Status::Running);
    REQUIRE(rig.out.active_action == 6);
    REQUIRE(rig.out.active_dmp == 6);
    REQUIRE(rig.out.active_node == 16);  // Sequence 3's first Action
    rt::dmp_step(dmp);
    rt::real p[3], v[3], a[3], q[4], w[3], dw[3];
    rt::dmp_read(dmp, rt::DmpOutput{p, v, a, q, w, dw});
    REQUIRE(rig.out.limited == rt::kLimitNone);
    for (int i = 0; i < 3; ++i) REQUIRE(rig.out.position[i] == p[i]);
    for (int i = 0; i < 3; ++i) REQUIRE(rig.out.velocity[i] == v[i]);
    REQUIRE(std::fabs(rig.out.quaternion[0] * q[0] + rig.out.quaternion[1] * q[1] +
                      rig.out.quaternion[2] * q[2] + rig.out.quaternion[3] * q[3]) ==
            Approx(1).margin(1e-6));
  }
}

TEST_CASE("a sequence plays its actions in order, each starting where the last ended") {
  Rig rig;
  std::vector<int> order;
  rt::real last_p[3] = {};
  rt::real last_v[3] = {};
  double worst_jump = 0;
  int cycles = 0;
  for (; cycles < 20000 && rig.out.status != Status::Success; ++cycles) {
    rig.step();
    REQUIRE(rig.out.fault == Fault::None);
    const int a = rig.out.active_action;
    if (a != rt::kNoAction && (order.empty() || order.back() != a)) order.push_back(a);
    if (cycles > 0) worst_jump = std::max(worst_jump, dist(rig.out.position, last_p, 3));
    for (int i = 0; i < 3; ++i) {
      last_p[i] = rig.out.position[i];
      last_v[i] = rig.out.velocity[i];
    }
  }
  CHECK(order == std::vector<int>{6, 7, 8});
  CHECK(rig.out.status == Status::Success);
  // Three 5 s DMPs at 1 ms, each started on the cycle after the previous one ended.
  CHECK(cycles == Approx(15000).margin(10));
  // The setpoint moves continuously: no step larger than a fast arm covers in 1 ms.
  CHECK(worst_jump < 2e-3);
  (void)last_v;
}

TEST_CASE("a reactive root preempts the running action smoothly") {
  Rig rig(loose_config(), true);
  for (int k = 0; k < 1500; ++k) rig.step();
  REQUIRE(rig.out.active_action == 6);
  const rt::Outputs before = rig.out;
  rig.set_features({1, 1, 0, 1, 1, 1});  // Sequence 1 now applies and has priority
  rig.step();
  CHECK(rig.out.active_action == 0);
  CHECK(rig.out.active_node == 6);
  // Same velocity (the new DMP starts from the current state) and a position step of one cycle.
  CHECK(dist(rig.out.position, before.position, 3) <=
        dist(before.velocity, rt::Outputs{}.velocity, 3) * 0.001 * 1.5 + 1e-9);
  CHECK(dist(rig.out.velocity, before.velocity, 3) < 0.05);
}

TEST_CASE("the tree is ticked every bt_divisor cycles") {
  rt::Config c = loose_config();
  c.bt_divisor = 10;
  Rig rig(c, true);
  for (int k = 0; k < 105; ++k) rig.step();  // ticks at cycles 0, 10, ..., 100
  REQUIRE(rig.out.active_action == 6);
  rig.set_features({1, 1, 0, 1, 1, 1});
  int waited = 0;
  while (rig.out.active_action != 0 && waited < 20) {
    rig.step();
    ++waited;
  }
  CHECK(waited ==
        6);  // cycles 105..109 keep the old action; cycle 110, the 6th, ticks and switches
}

TEST_CASE("stale input holds the last commanded pose at zero velocity, latched until cleared") {
  Rig rig;
  for (int k = 0; k < 500; ++k) rig.step();
  const rt::Outputs moving = rig.out;
  rig.in.now_us += 1000;
  rig.in.stamp_us = rig.in.now_us - 6000;  // older than the 5 ms watchdog
  rig.ctl.step(rig.in, rig.out);
  CHECK(rig.out.fault == Fault::StaleInput);
  CHECK(dist(rig.out.position, moving.position, 3) == 0);
  for (int i = 0; i < 3; ++i) CHECK(rig.out.velocity[i] == 0);
  CHECK(rig.out.active_action == rt::kNoAction);
  rig.step();  // fresh input again: the fault stays until it is cleared
  CHECK(rig.out.fault == Fault::StaleInput);
  CHECK(dist(rig.out.position, moving.position, 3) == 0);
  rig.ctl.clear_fault();
  rig.step();
  CHECK(rig.out.fault == Fault::None);
  CHECK(rig.out.active_action == 6);  // the tree starts over from the held pose
  CHECK(dist(rig.out.position, moving.position, 3) < 1e-3);
  const rt::TraceLog& trace = rig.ctl.trace();
  bool fault_logged = false;
  for (std::uint16_t i = 0; i < trace.size(); ++i) {
    fault_logged |= trace.at(i).kind == rt::TraceKind::Fault &&
                    trace.at(i).value == static_cast<std::uint8_t>(Fault::StaleInput);
  }
  CHECK(fault_logged);
}

TEST_CASE("NaN inputs and a clock that stops put the controller in hold") {
  SECTION("NaN feature") {
    Rig rig;
    rig.step();
    rig.in.features[4] = std::nan("");
    rig.step();
    CHECK(rig.out.fault == Fault::InvalidInput);
  }
  SECTION("NaN position") {
    Rig rig;
    rig.step();
    rig.in.position[1] = std::nan("");
    rig.step();
    CHECK(rig.out.fault == Fault::InvalidInput);
    CHECK(std::isfinite(rig.out.position[1]));
  }
  SECTION("zero quaternion") {
    Rig rig;
    rig.in.quaternion[0] = 0;
    rig.step();
    CHECK(rig.out.fault == Fault::InvalidInput);
  }
  SECTION("clock not advancing") {
    Rig rig;
    rig.step();
    rig.ctl.step(rig.in, rig.out);
    CHECK(rig.out.fault == Fault::ClockNotMonotonic);
  }
  SECTION("stamp from the future") {
    Rig rig;
    rig.in.now_us = 1000;
    rig.in.stamp_us = 2000;
    rig.ctl.step(rig.in, rig.out);
    CHECK(rig.out.fault == Fault::StaleInput);
  }
}

TEST_CASE("tight limits bound the command of a real DMP") {
  rt::Config c = loose_config();
  c.limits.max_speed = rt::real(0.02);
  c.limits.max_acceleration = rt::real(0.1);
  Rig rig(c);
  rt::real prev_p[3], prev_v[3];
  rig.step();
  for (int i = 0; i < 3; ++i) {
    prev_p[i] = rig.out.position[i];
    prev_v[i] = rig.out.velocity[i];
  }
  bool limited = false;
  for (int k = 0; k < 6000; ++k) {
    rig.step();
    const double speed = dist(rig.out.velocity, rt::Outputs{}.velocity, 3);
    REQUIRE(speed <= 0.02 * (1 + 1e-5));
    REQUIRE(dist(rig.out.velocity, prev_v, 3) <= 0.1 * 0.001 * (1 + 1e-5));
    // Plus rounding: positions near 0.5 m hold only a few ulps of 0.5 exactly in float.
    REQUIRE(dist(rig.out.position, prev_p, 3) <=
            0.02 * 0.001 * (1 + 1e-5) + 8 * std::numeric_limits<rt::real>::epsilon());
    limited |= (rig.out.limited & rt::kLimitSpeed) != 0;
    for (int i = 0; i < 3; ++i) {
      prev_p[i] = rig.out.position[i];
      prev_v[i] = rig.out.velocity[i];
    }
  }
  CHECK(limited);
}

TEST_CASE("a constinit controller initialises and runs like any other") {
  Rig rig;
  REQUIRE(g_static_controller.init(test::reference_model(), loose_config()) == rt::InitError::Ok);
  rt::Outputs out{};
  for (int k = 0; k < 50; ++k) {
    rig.step();
    CHECK(g_static_controller.step(rig.in, out) == rt::StepResult::Running);
    REQUIRE(out.position[0] == rig.out.position[0]);
  }
}

TEST_CASE("step returns what the caller branches on: Running, Success, Fault") {
  Rig rig;
  CHECK(rig.step() == rt::StepResult::Running);
  REQUIRE(rig.out.active_action == 6);  // Sequence 3's first action
  // Report the three actions of Sequence 3 done: the sequence, then the root, succeed.
  for (int a = 0; a < 2; ++a) {
    rt::ControllerTestHook::finish_action(rig.ctl, Status::Success);
    CHECK(rig.step() == rt::StepResult::Running);  // the next action of the Sequence starts
  }
  rt::ControllerTestHook::finish_action(rig.ctl, Status::Success);
  CHECK(rig.step() == rt::StepResult::Success);  // the last one: Sequence, then root, succeed
  CHECK(rig.out.status == Status::Success);
  rig.in.features[0] = std::numeric_limits<rt::real>::quiet_NaN();
  CHECK(rig.step() == rt::StepResult::Fault);
  CHECK(rig.out.fault == Fault::InvalidInput);
}

TEST_CASE("the cycle counter's wrap changes nothing: same outputs as a counter from 0") {
  rt::Config c = loose_config();
  c.bt_divisor = 3;  // 2^32 is no multiple of 3: a modulo schedule would skip or double a tick
  Rig from_zero(c, true);  // reactive root: a branch that starts to hold takes over
  Rig near_wrap(c, true);
  rt::ControllerTestHook::set_cycle(near_wrap.ctl, 0xFFFF'FFFFu - 700);
  for (int k = 0; k < 3000; ++k) {
    // Switch branches across the wrap so that ticks matter: Sequence 1 takes over at 1200.
    if (k == 1200) {
      from_zero.set_features({1, 1, 0, 1, 1, 1});
      near_wrap.set_features({1, 1, 0, 1, 1, 1});
    }
    const rt::StepResult a = from_zero.step();
    const rt::StepResult b = near_wrap.step();
    REQUIRE(a == b);
    REQUIRE(from_zero.out.active_action == near_wrap.out.active_action);
    for (int i = 0; i < 3; ++i) REQUIRE(from_zero.out.position[i] == near_wrap.out.position[i]);
    for (int i = 0; i < 4; ++i) REQUIRE(from_zero.out.quaternion[i] == near_wrap.out.quaternion[i]);
  }
  CHECK(near_wrap.ctl.core().cycle == 3000u - 701u);  // it did wrap
  CHECK(from_zero.out.active_action == 0);            // and Sequence 1 took over in both
}

TEST_CASE("Timeout runs on the controller's own millisecond clock, also at a period of 300 us") {
  // Timeout(5 ms)(Action 0): the action's 5 s DMP keeps it Running, so the Timeout decides.
  const rt::Node nodes[2] = {{rt::NodeKind::Timeout, 1, 1, 5}, {rt::NodeKind::Action, 0, 0, 0}};
  rt::Model m = test::reference_model();
  m.nodes = nodes;
  m.node_count = 2;
  rt::Config c = loose_config();
  c.period_us = 300;
  Ctl ctl;
  REQUIRE(ctl.init(m, c) == rt::InitError::Ok);
  rt::Inputs in{};
  for (int i = 0; i < 3; ++i) in.position[i] = test::kReferenceStart[i];
  for (int i = 0; i < 4; ++i) in.quaternion[i] = test::kReferenceStart[3 + i];
  in.now_us = 1'000'000'000'123;  // any epoch: the tree's clock starts at the first cycle
  rt::Outputs out{};
  // Cycle k (from 0) sees 0.3 k ms: the deadline holds from k = ceil(5 / 0.3) = 17.
  for (int k = 0; k <= 17; ++k) {
    in.stamp_us = in.now_us;
    const rt::StepResult r = ctl.step(in, out);
    CHECK(r == (k < 17 ? rt::StepResult::Running : rt::StepResult::Failure));
    in.now_us += 300;
  }
}

namespace {

// A controller with no tick memo: every tick runs the whole tree (host Storage without `memo`).
struct PlainController {
  rt::ControllerCore core{};
  rt::NodeState nodes[test::kReferenceCapacity.nodes]{};
  rt::Trace<test::kReferenceCapacity.trace> trace{};
  rt::FeatureFilterStorage<test::kReferenceCapacity.features> filter{};
  rt::InitResult init(const rt::Model& m, const rt::Config& c) {
    return rt::init(core, m, test::kReferenceCapacity, c,
                    rt::Storage{nodes, test::kReferenceCapacity.nodes, &trace.log, nullptr, nullptr,
                                0, filter.view()});
  }
};

}  // namespace

TEST_CASE("init refuses node storage smaller than the tree; exactly the tree's size is enough") {
  PlainController p;
  const rt::Model& m = test::reference_model();
  REQUIRE(m.node_count <= test::kReferenceCapacity.nodes);
  const auto with_nodes = [&](rt::NodeState* nodes, std::uint32_t capacity) {
    return rt::init(
        p.core, m, test::kReferenceCapacity, loose_config(),
        rt::Storage{nodes, capacity, &p.trace.log, nullptr, nullptr, 0, p.filter.view()});
  };
  CHECK(with_nodes(p.nodes, m.node_count - 1) == rt::InitError::BadStorage);
  CHECK(with_nodes(nullptr, m.node_count) == rt::InitError::BadStorage);
  CHECK(with_nodes(p.nodes, 0) == rt::InitError::BadStorage);
  CHECK(with_nodes(p.nodes, m.node_count).ok());
}

// Controller<C> ticks with its memo; the same controller without one must give the same outputs
// and step results every cycle and the same trace (the memo's TickRepeat events expanded), while
// features flip now and then (both roots, short DMPs so that actions finish, switch and repeat).
TEST_CASE("the controller's tick memo changes no output and no trace event", "[memo]") {
  for (const bool reactive : {false, true}) {
    rt::Config c = loose_config();
    c.tau_scale = rt::real(0.01);  // 50 ms DMPs: many starts and finishes
    c.bt_divisor = reactive ? 1 : 2;
    Ctl memo;
    PlainController plain;
    const rt::Model& m = test::reference_model(reactive);
    REQUIRE(memo.init(m, c) == rt::InitError::Ok);
    REQUIRE(plain.init(m, c) == rt::InitError::Ok);
    rt::Inputs in{};
    for (int i = 0; i < 3; ++i) in.position[i] = test::kReferenceStart[i];
    for (int i = 0; i < 4; ++i) in.quaternion[i] = test::kReferenceStart[3 + i];
    std::uint32_t seed = 12345u;
    auto next = [&seed] { return seed = seed * 1664525u + 1013904223u; };
    int switches = 0;
    std::uint16_t last_action = rt::kNoAction;
    trace_test::TraceHistory memo_events;
    trace_test::TraceHistory plain_events;
    for (int k = 0; k < 20000; ++k) {
      if (next() % 200 == 0) {
        const std::uint32_t f = next() % 6;
        in.features[f] = in.features[f] > rt::real(0.5) ? 0 : 1;
      }
      in.now_us += 1000;
      in.stamp_us = in.now_us;
      rt::Outputs a{};
      rt::Outputs b{};
      const rt::StepResult ra = memo.step(in, a);
      const rt::StepResult rb = rt::step(plain.core, in, b);
      INFO("reactive " << reactive << " cycle " << k);
      REQUIRE(ra == rb);
      REQUIRE(std::memcmp(&a, &b, sizeof a) == 0);
      memo_events.sync(memo.trace());
      plain_events.sync(plain.trace.log);
      switches += a.active_action != last_action;
      last_action = a.active_action;
      if (ra == rt::StepResult::Fault) {  // e.g. NoProgress: clear both and go on
        memo.clear_fault();
        rt::clear_fault(plain.core);
      }
      if (ra == rt::StepResult::Success || ra == rt::StepResult::Failure) {
        in.features[next() % 6] = 1;  // keep something applicable
      }
    }
    const std::vector<rt::TraceEvent> expanded = trace_test::expand_repeats(memo_events.events);
    const long diff = trace_test::first_difference(plain_events.events, expanded);
    INFO("reactive " << reactive << ": first differing event " << diff << " of "
                     << plain_events.events.size());
    CHECK(diff == -1);
    // The memo's log is the shorter: one TickRepeat per run of skipped ticks.
    CHECK(memo_events.events.size() * 2 < plain_events.events.size());
    // It did skip ticks (most: features change every 200 cycles on average).
    CHECK(memo.core().memo->skipped > 10000u / c.bt_divisor);
    CHECK(switches > 100);  // and actions did start, finish and switch meanwhile (468 / 704 seen)
  }
}

namespace {
// The reference capacity with room for every DMP's start constants (init() precomputes them).
constexpr rt::Capacity prepared_capacity() {
  rt::Capacity c = test::kReferenceCapacity;
  c.dmps = 9;
  return c;
}
}  // namespace

// A controller that precomputes every DMP's start constants at init and one that computes them
// at each start (capacity without room) give the same outputs bit for bit, through many starts
// from moving states (actions switch mid-motion), at two periods and tau scales.
TEST_CASE("start constants precomputed at init change no output", "[dmp][prepare]") {
  const rt::Model& m = test::reference_model(true);
  REQUIRE(m.dmp_count <= prepared_capacity().dmps);
  for (const std::uint32_t period : {1000u, 300u}) {
    rt::Config c = loose_config();
    c.period_us = period;
    c.tau_scale = period == 1000 ? rt::real(0.02) : rt::real(0.05);
    rt::Controller<prepared_capacity()> fast;
    Ctl plain;
    REQUIRE(fast.init(m, c) == rt::InitError::Ok);
    REQUIRE(plain.init(m, c) == rt::InitError::Ok);
    CHECK(fast.core().dmp_constants != nullptr);
    CHECK(plain.core().dmp_constants == nullptr);  // C.dmps = 0: computed at each start
    rt::Inputs in{};
    for (int i = 0; i < 3; ++i) in.position[i] = test::kReferenceStart[i];
    for (int i = 0; i < 4; ++i) in.quaternion[i] = test::kReferenceStart[3 + i];
    std::uint32_t seed = 99u;
    auto next = [&seed] { return seed = seed * 1664525u + 1013904223u; };
    const rt::real features[6] = {0, 1, 0, 1, 1, 1};
    for (int i = 0; i < 6; ++i) in.features[i] = features[i];
    int starts = 0;
    std::uint16_t last_dmp = rt::kNoAction;
    for (int k = 0; k < 20000; ++k) {
      if (next() % 150 == 0) {
        const std::uint32_t f = next() % 6;
        in.features[f] = in.features[f] > rt::real(0.5) ? 0 : 1;
      }
      in.now_us += period;
      in.stamp_us = in.now_us;
      rt::Outputs a{};
      rt::Outputs b{};
      REQUIRE(fast.step(in, a) == plain.step(in, b));
      INFO("period " << period << " cycle " << k);
      REQUIRE(std::memcmp(&a, &b, sizeof a) == 0);
      starts += a.active_dmp != rt::kNoAction && a.active_dmp != last_dmp;
      last_dmp = a.active_dmp;
      if (a.fault != Fault::None) {
        fast.clear_fault();
        plain.clear_fault();
      }
      if (a.status == Status::Success || a.status == Status::Failure) {
        in.features[next() % 6] = 1;  // keep something applicable
      }
    }
    CHECK(starts > 20);  // DMP starts compared (54 and 25 seen)
  }
}
