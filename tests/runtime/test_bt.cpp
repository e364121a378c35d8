// Hand-computed tick tables for every node kind of the behaviour-tree executor.
//
// Every table row is one controller cycle: set the features, optionally let the playing chain end
// ('S'/'F'), tick, let the motion layer start what was requested. Expected strings list every
// node's status after the tick, node 0 first (I Idle, R Running, S Success, F Failure); they were
// worked out by hand from docs/bt-semantics.md. Cn reads feature n (true when > 0.5); An is
// action n. Trees are breadth-first node tables, as generated code emits them.
#include <limits>
#include <utility>

#include "test_bt_rig.hpp"
#include "trace_history.hpp"

namespace bt_test {
namespace {

constexpr Node seq(std::uint16_t first, std::uint16_t count) {
  return {NodeKind::Sequence, first, count, 0};
}
constexpr Node node(NodeKind kind, std::uint16_t first, std::uint16_t count, std::uint32_t arg) {
  return {kind, first, count, arg};
}
constexpr Node cond(std::uint32_t c) {
  return {NodeKind::Condition, 0, 0, c};
}
constexpr Node act(std::uint32_t a) {
  return {NodeKind::Action, 0, 0, a};
}

TEST_CASE("Sequence resumes at the running child and resets its children when done", "[bt]") {
  // 0 Sequence[1 C0, 2 A0, 3 A1]
  const Node tree[] = {seq(1, 3), cond(0), act(0), act(1)};
  Rig rig(tree);
  const Row rows[] = {
      {"1", '.', "RSRI", 0, 0},    // C0 holds, A0 requested and started
      {"0", '.', "RSRI", 0, -1},   // C0 is not re-checked: resume at A0
      {"0", 'S', "RSSR", 1, 1},    // A0 done (slot released), A1 requested in the same tick
      {"0", 'S', "SIII", -1, -1},  // all done: children reset, slot free
      {"0", '.', "FIII", -1, -1},  // fresh start: C0 fails, children reset
      {"1", '.', "RSRI", 0, 0},    // fresh start again
      {"1", 'F', "FIII", -1, -1},  // the chain failed: the Sequence fails
  };
  rig.run(rows);
}

TEST_CASE("Fallback resumes at the running child and succeeds with the first success", "[bt]") {
  // 0 Fallback[1 C0, 2 C1, 3 A0]
  const Node tree[] = {node(NodeKind::Fallback, 1, 3, 0), cond(0), cond(1), act(0)};
  Rig rig(tree);
  const Row rows[] = {
      {"00", '.', "RFFR", 0, 0},    // both conditions fail, A0 runs
      {"10", '.', "RFFR", 0, -1},   // not reactive: C0 is not re-checked
      {"10", 'S', "SIII", -1, -1},  // A0 succeeds: Fallback succeeds, children reset
      {"10", '.', "SIII", -1, -1},  // fresh: C0 holds at once
      {"00", '.', "RFFR", 0, 0},   {"00", 'F', "FIII", -1, -1},  // every child failed
  };
  rig.run(rows);
}

TEST_CASE("ReactiveSequence re-checks its conditions and halts the running action", "[bt]") {
  // 0 ReactiveSequence[1 C0, 2 C1, 3 A0]
  const Node tree[] = {node(NodeKind::ReactiveSequence, 1, 3, 0), cond(0), cond(1), act(0)};
  Rig rig(tree);
  const Row rows[] = {
      {"11", '.', "RSSR", 0, 0},
      {"11", '.', "RSSR", 0, -1},   // conditions ticked again, A0 keeps running
      {"10", '.', "FIII", -1, -1},  // C1 fails: A0 halted, slot released
      {"11", '.', "RSSR", 0, 0},    // A0 starts afresh (new request)
      {"01", '.', "FIII", -1, -1},  // C0 fails: C1 not ticked, A0 halted
      {"11", '.', "RSSR", 0, 0},
      {"11", 'S', "SIII", -1, -1},  // A0 done: the sequence succeeds
  };
  rig.run(rows);
}

TEST_CASE("ReactiveSequence re-ticks a completed action (BehaviorTree.CPP semantics)", "[bt]") {
  // 0 ReactiveSequence[1 A0, 2 A1]: every tick restarts at child 0, so a finished A0 starts again
  // and takes the slot over from A1, which is halted without releasing the slot it lost.
  const Node tree[] = {node(NodeKind::ReactiveSequence, 1, 2, 0), act(0), act(1)};
  Rig rig(tree);
  const Row rows[] = {
      {"", '.', "RRI", 0, 0},
      {"", 'S', "RSR", 1, 1},  // A0 done, A1 requested
      {"", '.', "RRI", 0, 0},  // A0 restarted: A1 halted, slot keeps A0's request
  };
  rig.run(rows);
}

TEST_CASE("ReactiveFallback switches to a higher-priority branch and halts the lower one", "[bt]") {
  // 0 ReactiveFallback[1 Sequence, 2 A1]; 1 Sequence[3 C0, 4 A0]
  const Node tree[] = {node(NodeKind::ReactiveFallback, 1, 2, 0), seq(3, 2), act(1), cond(0),
                       act(0)};
  Rig rig(tree);
  const Row rows[] = {
      {"0", '.', "RFRII", 1, 1},    // branch 0 fails on C0, A1 runs
      {"0", '.', "RFRII", 1, -1},   // branch 0 re-tried every tick
      {"1", '.', "RRISR", 0, 0},    // C0 holds: A0 takes the slot over, A1 halted
      {"1", 'S', "SIIII", -1, -1},  // A0 done: branch 0 succeeds, so does the root
      {"0", '.', "RFRII", 1, 1},
  };
  rig.run(rows);
}

TEST_CASE("ReactiveFallback success of an earlier child halts the running action", "[bt]") {
  // 0 ReactiveFallback[1 C0, 2 A0]
  const Node tree[] = {node(NodeKind::ReactiveFallback, 1, 2, 0), cond(0), act(0)};
  Rig rig(tree);
  const Row rows[] = {
      {"0", '.', "RFR", 0, 0},
      {"0", '.', "RFR", 0, -1},
      {"1", '.', "SII", -1, -1},  // C0 holds: A0 halted and the slot released
      {"0", '.', "RFR", 0, 0},
  };
  rig.run(rows);
}

TEST_CASE("SequenceWithMemory does not re-tick succeeded children after a failure", "[bt]") {
  // 0 SequenceWithMemory[1 A0, 2 C0, 3 A1]
  const Node tree[] = {node(NodeKind::SequenceWithMemory, 1, 3, 0), act(0), cond(0), act(1)};
  Rig rig(tree);
  const Row rows[] = {
      {"0", '.', "RRII", 0, 0},
      {"0", 'S', "FSII", -1, -1},  // A0 done, C0 fails: cursor stays at C0, A0 keeps Success
      {"0", '.', "FSII", -1, -1},  // resumes at C0: A0 is not started again
      {"1", '.', "RSSI", -1, -1},  // C0 succeeded from Idle, A1 follows: yield (BT.CPP 4.5+)
      {"1", '.', "RSSR", 1, 1},    // A1 starts on the next tick
      {"1", 'S', "SIII", -1, -1},  // done: memory cleared, children reset
      {"1", '.', "RRII", 0, 0},    // next activation starts at A0 again
  };
  rig.run(rows);

  SECTION("a plain Sequence in the same situation starts over") {
    const Node plain[] = {seq(1, 3), act(0), cond(0), act(1)};
    Rig p(plain);
    const Row plain_rows[] = {
        {"0", '.', "RRII", 0, 0},
        {"0", 'S', "FIII", -1, -1},
        {"0", '.', "RRII", 0, 0},  // A0 played again
    };
    p.run(plain_rows);
  }
}

TEST_CASE("SequenceWithMemory yields after a child that succeeded from Idle (BT.CPP 4.5+)",
          "[bt]") {
  // 0 SequenceWithMemory[1 C0, 2 C0]: the last child completes the node in the same tick.
  const Node tree[] = {node(NodeKind::SequenceWithMemory, 1, 2, 0), cond(0), cond(0)};
  Rig rig(tree);
  const Row rows[] = {
      {"1", '.', "RSI", -1, -1},  // child 1 succeeded, child 2 follows: Running
      {"1", '.', "SII", -1, -1},  // child 2 succeeds: no child follows, so no yield
  };
  rig.run(rows);
}

TEST_CASE("SequenceWithMemory keeps the cursor of a yield through a halt by its parent", "[bt]") {
  // 0 Parallel(1 of 2)[1 SequenceWithMemory[3 C0, 4 A0], 2 C1]
  const Node tree[] = {node(NodeKind::Parallel, 1, 2, 1),
                       node(NodeKind::SequenceWithMemory, 3, 2, 0), cond(1), cond(0), act(0)};
  Rig rig(tree);
  const Row rows[] = {
      {"11", '.', "SIIII", -1, -1},  // C0 done, yield; C1 succeeds the Parallel, which halts it
      {"00", '.', "RRFIR", 0, 0},    // resumes at A0: C0 is not checked again
  };
  rig.run(rows);
}

// 0 Parallel(M = 2 of 3)[1 Retry(5), 2 Retry(5), 3 A0]; 4 C0 under 1, 5 C1 under 2. A Retry over
// a failing condition stays Running (it retries next tick), which gives Running children without
// competing for the single motion slot.
constexpr Node kParallelTree[] = {node(NodeKind::Parallel, 1, 3, 2),
                                  node(NodeKind::RetryUntilSuccessful, 4, 1, 5),
                                  node(NodeKind::RetryUntilSuccessful, 5, 1, 5),
                                  act(0),
                                  cond(0),
                                  cond(1)};

TEST_CASE("Parallel succeeds once M children succeeded and halts the rest", "[bt]") {
  Rig rig(kParallelTree);
  const Row rows[] = {
      {"00", '.', "RRRRII", 0, 0},
      {"10", '.', "RSRRII", 0, -1},   // child 1 succeeded (1 of 2)
      {"01", '.', "SIIIII", -1, -1},  // child 1 not re-ticked; child 2 makes 2: A0 halted
  };
  rig.run(rows);
}

TEST_CASE("Parallel counts an action's success and halts the remaining children", "[bt]") {
  Rig rig(kParallelTree);
  const Row rows[] = {
      {"00", '.', "RRRRII", 0, 0},
      {"00", 'S', "RRRSII", -1, -1},  // A0 done: 1 of 2
      {"01", '.', "SIIIII", -1, -1},  // child 2 succeeds; child 1 (Running) halted
  };
  rig.run(rows);
}

TEST_CASE("Parallel fails once M successes became impossible", "[bt]") {
  Rig rig(kParallelTree);
  const Row rows[] = {
      {"00", '.', "RRRRII", 0, 0},    // both retries: attempt 1 failed
      {"00", 'F', "RRRFII", -1, -1},  // A0 failed: 1 failure, N - M = 1 tolerated
      {"00", '.', "RRRFII", -1, -1},  // attempt 3; A0 is not re-ticked
      {"00", '.', "RRRFII", -1, -1},  // attempt 4
      {"00", '.', "FIIIII", -1, -1},  // child 1's 5th attempt fails: 2 failures, child 2 halted
  };
  rig.run(rows);
}

TEST_CASE("Parallel does not re-tick completed children", "[bt]") {
  // 0 Parallel(M = 1 of 2)[1 C0, 2 A0]: C0 failing once is tolerated and never re-checked.
  const Node tree[] = {node(NodeKind::Parallel, 1, 2, 1), cond(0), act(0)};
  Rig rig(tree);
  const Row rows[] = {
      {"0", '.', "RFR", 0, 0},
      {"1", '.', "RFR", 0, -1},
      {"1", 'S', "SII", -1, -1},
  };
  rig.run(rows);
}

TEST_CASE("Parallel stops ticking once the outcome is decided", "[bt]") {
  // 0 Parallel(M = 3 of 3)[1 C0, 2 C1, 3 C2]
  const Node tree[] = {node(NodeKind::Parallel, 1, 3, 3), cond(0), cond(1), cond(2)};
  Rig rig(tree);
  const Row rows[] = {
      {"111", '.', "SIII", -1, -1},
      {"101", '.', "FIII", -1, -1},
  };
  rig.run(rows);
  // The trace of the second tick shows C2 (node 3) was never ticked: C1's failure decided it.
  const std::vector<TraceEvent> ev = rig.events();
  std::vector<std::pair<int, char>> second;
  for (const TraceEvent& e : ev) {
    if (e.cycle == 1) {
      second.emplace_back(e.id, to_char(static_cast<Status>(e.value)));
    }
  }
  const std::vector<std::pair<int, char>> expected = {
      {1, 'S'}, {2, 'F'}, {1, 'I'}, {2, 'I'}, {0, 'F'}};
  CHECK(second == expected);
}

TEST_CASE("Inverter swaps Success and Failure and passes Running", "[bt]") {
  SECTION("over an action") {
    const Node tree[] = {node(NodeKind::Inverter, 1, 1, 0), act(0)};
    Rig rig(tree);
    const Row rows[] = {
        {"", '.', "RR", 0, 0},
        {"", 'S', "FI", -1, -1},
        {"", '.', "RR", 0, 0},
        {"", 'F', "SI", -1, -1},
    };
    rig.run(rows);
  }
  SECTION("over a condition") {
    const Node tree[] = {node(NodeKind::Inverter, 1, 1, 0), cond(0)};
    Rig rig(tree);
    const Row rows[] = {
        {"1", '.', "FI", -1, -1},
        {"0", '.', "SI", -1, -1},
    };
    rig.run(rows);
  }
}

TEST_CASE("RetryUntilSuccessful makes n attempts, one per tick, then fails", "[bt]") {
  // 0 Retry(3)[1 Sequence[2 C0, 3 A0]]
  const Node tree[] = {node(NodeKind::RetryUntilSuccessful, 1, 1, 3), seq(2, 2), cond(0), act(0)};
  Rig rig(tree);
  const Row rows[] = {
      {"1", '.', "RRSR", 0, 0},    // attempt 1 running
      {"1", 'F', "RIII", -1, -1},  // attempt 1 failed: child reset, retried next tick
      {"0", '.', "RIII", -1, -1},  // attempt 2 fails on C0
      {"0", '.', "FIII", -1, -1},  // attempt 3 fails: give up
      {"1", '.', "RRSR", 0, 0},    // a fresh activation has 3 attempts again
      {"1", 'S', "SIII", -1, -1},
  };
  rig.run(rows);

  SECTION("success on a later attempt; the count restarts with the next activation") {
    const Node simple[] = {node(NodeKind::RetryUntilSuccessful, 1, 1, 3), cond(0)};
    Rig r(simple);
    const Row simple_rows[] = {
        {"0", '.', "RI", -1, -1}, {"1", '.', "SI", -1, -1}, {"0", '.', "RI", -1, -1},
        {"0", '.', "RI", -1, -1}, {"0", '.', "FI", -1, -1},
    };
    r.run(simple_rows);
  }
}

// 0 Timeout(30 ms)[1 Sequence[2 A0, 3 A1]]; the rig ticks every 10 ms.
constexpr Node kTimeoutTree[] = {node(NodeKind::Timeout, 1, 1, 30), seq(2, 2), act(0), act(1)};
constexpr Row kTimeoutRows[] = {
    {"", '.', "RRRI", 0, 0},    // t = 0: deadline t = 30
    {"", 'S', "RRSR", 1, 1},    // t = 10
    {"", '.', "RRSR", 1, -1},   // t = 20
    {"", '.', "FIII", -1, -1},  // t = 30: expired, the subtree halted, A1's slot released
    {"", '.', "RRRI", 0, 0},    // t = 40: fresh activation, deadline t = 70
    {"", 'S', "RRSR", 1, 1},    // t = 50
    {"", 'S', "SIII", -1, -1},  // t = 60: done in time
};

TEST_CASE("Timeout fails after its milliseconds and halts its child", "[bt]") {
  Rig rig(kTimeoutTree);
  rig.run(kTimeoutRows);
}

TEST_CASE("Timeout works across the 2^32 ms clock wrap", "[bt]") {
  Rig rig(kTimeoutTree);
  rig.now_ms = 0xFFFFFFFFu - 14u;  // the third tick wraps past zero
  rig.run(kTimeoutRows);
}

TEST_CASE("Timeout of 0 ms never expires (as in BehaviorTree.CPP)", "[bt]") {
  const Node tree[] = {node(NodeKind::Timeout, 1, 1, 0), act(0)};
  Rig rig(tree);
  rig.set_features("");
  CHECK(rig.step() == Status::Running);
  for (int i = 0; i < 100; ++i) {
    REQUIRE(rig.step() == Status::Running);
  }
  rig.finish(Status::Success);
  CHECK(rig.step() == Status::Success);
}

TEST_CASE("Condition compares its feature", "[bt]") {
  const ConditionSpec conditions[] = {{0, CompareOp::IsTrue, real(0)},
                                      {1, CompareOp::LessEq, real(0.25)},
                                      {1, CompareOp::Greater, real(0.25)}};
  const real nan = std::numeric_limits<real>::quiet_NaN();
  struct Case {
    std::uint32_t condition;
    real value;
    Status expected;
  };
  const Case cases[] = {
      {0, real(1), Status::Success},    {0, real(0.51), Status::Success},
      {0, real(0.5), Status::Failure},  {0, real(0), Status::Failure},
      {0, real(-3), Status::Failure},   {0, nan, Status::Failure},
      {1, real(-1), Status::Success},   {1, real(0.25), Status::Success},
      {1, real(0.26), Status::Failure}, {1, nan, Status::Failure},
      {2, real(0.25), Status::Failure}, {2, real(0.26), Status::Success},
      {2, real(-1), Status::Failure},   {2, nan, Status::Failure},
  };
  for (const Case& c : cases) {
    INFO("condition " << c.condition << ", value " << c.value);
    const Node tree[] = {cond(c.condition)};
    Rig rig(tree, conditions, 3);
    rig.set_feature(c.condition == 0 ? 0 : 1, c.value);
    CHECK(rig.step() == c.expected);
    CHECK(rig.requested() == -1);
  }
}

}  // namespace
}  // namespace bt_test

// The ring by hand: after k pushes into 4 slots it holds the last min(k, 4) events, oldest
// first, and dropped() counts the k - 4 overwritten ones; clear() empties it.
TEST_CASE("TraceLog keeps the newest events and counts the overwritten ones", "[trace]") {
  using btdmp::rt::Trace;
  using btdmp::rt::TraceEvent;
  using btdmp::rt::TraceKind;
  const auto ev = [](std::uint32_t k) {
    return TraceEvent{100 + k, TraceKind::NodeStatus, static_cast<std::uint8_t>(k % 4),
                      static_cast<std::uint16_t>(k)};
  };
  Trace<4> t;
  CHECK(t.log.size() == 0);
  CHECK(t.log.dropped() == 0);
  for (std::uint32_t k = 1; k <= 10; ++k) {
    t.log.push(ev(k - 1));  // events 0 .. k-1 pushed
    const std::uint32_t held = k < 4 ? k : 4;
    REQUIRE(t.log.size() == held);
    REQUIRE(t.log.dropped() == k - held);
    REQUIRE(t.log.pushed == k);
    for (std::uint32_t i = 0; i < held; ++i) {
      const TraceEvent& e = t.log.at(static_cast<std::uint16_t>(i));
      const TraceEvent want = ev(k - held + i);
      CHECK((e.cycle == want.cycle && e.kind == want.kind && e.value == want.value &&
             e.id == want.id));
    }
  }
  t.log.clear();
  CHECK(t.log.size() == 0);
  CHECK(t.log.dropped() == 0);
  t.log.push(ev(42));
  REQUIRE(t.log.size() == 1);
  CHECK(t.log.at(0).id == 42);
  // The count wraps at 2^32 as dropped did: size() stays the capacity, dropped() the difference.
  for (std::uint32_t k = 0; k < 4; ++k) t.log.push(ev(k));  // full: 5 pushed, 1 dropped
  t.log.pushed = 0xFFFFFFFFu;                               // as if 2^32 - 1 were pushed
  t.log.push(ev(7));
  t.log.push(ev(8));
  CHECK(t.log.pushed == 1u);
  CHECK(t.log.size() == 4);
  CHECK(t.log.dropped() == 1u - 4u);  // 2^32 + 1 - 4, modulo 2^32
  CHECK(t.log.at(3).id == 8);
  CHECK(t.log.at(2).id == 7);
  // A log without storage takes nothing.
  Trace<0> none;
  none.log.push(ev(1));
  CHECK(none.log.size() == 0);
  CHECK(none.log.pushed == 0);
}

// TraceLog::push_repeat (what a skipped tick pushes), by hand: a run of ticks at a fixed
// spacing is one event, anything else starts a new one.
TEST_CASE("push_repeat extends a run of skipped ticks and starts a new one otherwise",
          "[trace][memo]") {
  using btdmp::rt::Trace;
  using btdmp::rt::TraceEvent;
  using btdmp::rt::TraceKind;
  const auto is = [](const TraceEvent& e, std::uint32_t cycle, std::uint8_t stride,
                     std::uint16_t count) {
    return e.kind == TraceKind::TickRepeat && e.cycle == cycle && e.value == stride &&
           e.id == count;
  };
  Trace<4> t;
  t.log.push_repeat(7);  // empty log: a new run of one
  REQUIRE(t.log.size() == 1);
  CHECK(is(t.log.at(0), 7, 0, 1));
  t.log.push_repeat(8);  // the next cycle: the spacing is 1
  t.log.push_repeat(9);
  REQUIRE(t.log.size() == 1);
  CHECK(is(t.log.at(0), 7, 1, 3));
  t.log.push_repeat(11);  // 9 -> 11 breaks the spacing: a new run
  REQUIRE(t.log.size() == 2);
  CHECK(is(t.log.at(1), 11, 0, 1));
  t.log.push_repeat(13);  // every other cycle (bt_divisor 2)
  t.log.push_repeat(15);
  CHECK(is(t.log.at(1), 11, 2, 3));
  t.log.push(TraceEvent{16, TraceKind::ActionSwitch, 0, 3});  // another event ends the run
  t.log.push_repeat(17);
  REQUIRE(t.log.size() == 4);
  CHECK(is(t.log.at(3), 17, 0, 1));
  t.log.push_repeat(17 + 256);  // more than 255 cycles apart: not a spacing, a new run
  REQUIRE(t.log.size() == 4);   // the ring wrapped: the oldest event went
  CHECK(t.log.dropped() == 1);
  CHECK(is(t.log.at(2), 17, 0, 1));
  CHECK(is(t.log.at(3), 17 + 256, 0, 1));
  t.log.push_repeat(17 + 257);  // the newest event sits at the ring's end: still found
  CHECK(is(t.log.at(3), 17 + 256, 1, 2));
  // A full run (65535 ticks) starts a new one; the count never wraps to 0.
  Trace<2> full;
  for (std::uint32_t c = 0; c < 65536; ++c) full.log.push_repeat(c);
  REQUIRE(full.log.size() == 2);
  CHECK(is(full.log.at(0), 0, 1, 65535));
  CHECK(is(full.log.at(1), 65535, 0, 1));
  // Across the cycle counter's wrap the spacing holds (unsigned difference).
  Trace<2> wrap;
  wrap.log.push_repeat(0xFFFFFFFFu);
  wrap.log.push_repeat(0);
  CHECK(is(wrap.log.at(0), 0xFFFFFFFFu, 1, 2));
  // A log without storage takes nothing.
  Trace<0> none;
  none.log.push_repeat(1);
  CHECK(none.log.size() == 0);
}

// Two ticks stamped with the same cycle (a caller that ticks twice per cycle): a TickRepeat names
// the events it repeats by their stamp, so the second tick must not be repeated, or the repeat
// would stand for both ticks' events. The memo's expanded trace equals the plain one.
TEST_CASE("tick_memo() does not repeat a tick whose cycle stamp another tick shares",
          "[trace][memo]") {
  bt_test::Rig plain("Sequence(C0)");
  bt_test::Rig memo("Sequence(C0)");
  memo.use_memo = true;
  plain.use_trace = memo.use_trace = true;
  const std::uint32_t stamps[] = {5, 5, 6, 7, 8};
  for (const std::uint32_t c : stamps) {
    plain.cycle = memo.cycle = c;
    plain.step();
    memo.step();
  }
  trace_test::TraceHistory a;
  trace_test::TraceHistory b;
  a.sync(plain.trace());
  b.sync(memo.trace());
  // By hand: the first tick takes the Sequence to Failure (3 events); every later one pushes
  // C0 Failure, C0 Idle. The memo skips the ticks at 7 and 8 only.
  REQUIRE(a.events.size() == 3 + 4 * 2);
  CHECK(memo.memo.memo.skipped == 2);
  REQUIRE(b.events.size() == 3 + 2 * 2 + 1);
  CHECK(b.events.back().kind == btdmp::rt::TraceKind::TickRepeat);
  CHECK(b.events.back().cycle == 7);
  CHECK(b.events.back().id == 2);
  CHECK(trace_test::first_difference(a.events, trace_test::expand_repeats(b.events)) == -1);
}

// now_ms is an input of a tick only when the tick reaches a Timeout: with the Timeout's branch
// not taken, the memo skips ticks while the clock moves; once the Timeout runs, a moved clock
// is a changed input and every tick runs (so the deadline is seen). Checked against plain ticks.
TEST_CASE("tick_memo() reads the clock only when the tick reached a Timeout", "[bt][memo]") {
  const char* tree = "Fallback(C0, Timeout:30(A0))";
  bt_test::Rig plain(tree);
  bt_test::Rig memo(tree);
  memo.use_memo = true;
  const auto step_both = [&](const char* features) {
    plain.set_features(features);
    memo.set_features(features);
    const btdmp::rt::Status a = plain.step();  // each step moves now_ms by 10
    REQUIRE(memo.step() == a);
    REQUIRE(memo.statuses() == plain.statuses());
    REQUIRE(memo.requested() == plain.requested());
    return a;
  };
  // C0 holds: the Fallback succeeds at C0. The first tick changes states, the second is a fixed
  // point, the next four are skipped although now_ms moved.
  for (int t = 0; t < 6; ++t) CHECK(step_both("1") == btdmp::rt::Status::Success);
  CHECK(memo.memo.memo.skipped == 4);
  // C0 fails: the Timeout starts A0 (t = 60, deadline 90); the motion starts; then every tick
  // runs because the clock moved, and the deadline fails the Timeout on time.
  CHECK(step_both("0") == btdmp::rt::Status::Running);  // t = 60
  CHECK(step_both("0") == btdmp::rt::Status::Running);  // t = 70: A0 started by the motion layer
  CHECK(step_both("0") == btdmp::rt::Status::Running);  // t = 80
  CHECK(plain.statuses() == "RFRR");
  CHECK(step_both("0") == btdmp::rt::Status::Failure);  // t = 90: expired, A0 halted
  CHECK(plain.statuses() == "FIII");
  CHECK(memo.memo.memo.skipped == 4);
}
