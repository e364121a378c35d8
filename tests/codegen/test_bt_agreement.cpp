// Property: the learner's one-tick evaluator (learn::BtEvaluator, offline/src/bt_eval.cpp) and
// the runtime (rt::tick on the tables gen::flatten makes) agree, from a fresh tree, on the root
// status and on the action that gets the motion slot - over random trees of every node kind and
// random states; and, for the kinds whose fresh tick has a twist (SequenceWithMemory, a Retry of
// several attempts, Parallel), on examples with values worked out by hand.
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "btdmp/gen/bt_export.hpp"
#include "btdmp/gen/tables.hpp"
#include "btdmp/learn/bt_eval.hpp"
#include "btdmp/rt/bt.hpp"
#include "codegen_fixtures.hpp"

namespace {

using namespace btdmp;
using learn::BtKind;
using learn::BtNode;
using learn::CompareOp;

const std::vector<std::string> kFeatureNames = {"f0", "f1", "f2", "f3"};

// "A0".."A3" (built by hand: g++ 12 -O3 warns falsely on "A" + std::to_string).
std::string action_id(int a) {
  std::string id = "A";
  id += static_cast<char>('0' + a);
  return id;
}

// Every kind: reactive and plain sequences/fallbacks, SequenceWithMemory, Parallel(M of N) with
// any M, Inverter, Timeout and RetryUntilSuccessful with 1-3 attempts.
BtNode random_tree(std::mt19937& rng, int depth, int& budget) {
  std::uniform_int_distribution<int> pick(0, 99);
  --budget;
  if (depth >= 5 || budget < 3 || pick(rng) < 30) {
    if (pick(rng) < 65) {
      const CompareOp ops[] = {CompareOp::IsTrue, CompareOp::LessEq, CompareOp::Greater};
      // Thresholds and features on a 0.25 grid: ties happen, and float rounding is exact.
      return test::cond(kFeatureNames[pick(rng) % 4], ops[pick(rng) % 3], 0.25 * (pick(rng) % 5));
    }
    return test::act(action_id(pick(rng) % 4));
  }
  const int r = pick(rng) % 9;
  if (r >= 6) {
    const BtKind decorators[] = {BtKind::Inverter, BtKind::Timeout, BtKind::RetryUntilSuccessful};
    const std::uint32_t args[] = {0, 100, 1 + static_cast<std::uint32_t>(pick(rng) % 3)};
    return test::inner(decorators[r - 6], {random_tree(rng, depth + 1, budget)}, args[r - 6]);
  }
  const BtKind kinds[] = {BtKind::Sequence,           BtKind::Fallback,
                          BtKind::ReactiveSequence,   BtKind::ReactiveFallback,
                          BtKind::SequenceWithMemory, BtKind::Parallel};
  std::vector<BtNode> children;
  const int n = 1 + pick(rng) % 4;
  for (int i = 0; i < n && budget > 0; ++i) children.push_back(random_tree(rng, depth + 1, budget));
  if (children.empty()) children.push_back(test::act("A0"));
  const auto count = static_cast<std::uint32_t>(children.size());
  const std::uint32_t threshold = 1 + static_cast<std::uint32_t>(pick(rng)) % count;  // M of N
  return test::inner(kinds[r], std::move(children), kinds[r] == BtKind::Parallel ? threshold : 0);
}

// Holds a node whose fresh tick is more than its children's results in order.
bool has_twist(const BtNode& n) {
  if (n.kind == BtKind::Parallel || n.kind == BtKind::SequenceWithMemory ||
      (n.kind == BtKind::RetryUntilSuccessful && n.arg > 1)) {
    return true;
  }
  for (const BtNode& c : n.children) {
    if (has_twist(c)) return true;
  }
  return false;
}

learn::LearnedModel model_of(BtNode tree) {
  learn::LearnedModel m;
  m.features = kFeatureNames;
  m.dmps = {test::small_dmp("d0", 2, 0)};
  for (int a = 0; a < 4; ++a) {
    learn::ActionChain chain;
    chain.id = action_id(a);
    chain.dmps = {"d0"};
    m.actions.push_back(chain);
  }
  m.bt = std::move(tree);
  return m;
}

struct Outcome {
  rt::Status status;
  std::string action;  // the slot owner / selected action, empty = none
  bool operator==(const Outcome&) const = default;
};

// One tick of a fresh runtime tree; the action is the slot owner after the tick.
Outcome runtime_tick(const gen::Tables& tables, const double* x) {
  const gen::RuntimeTables rt_tables(tables);
  const rt::Model& m = rt_tables.model();
  std::vector<rt::NodeState> states(m.node_count);
  rt::reset(m, states.data());
  std::vector<rt::real> features(x, x + m.feature_count);
  rt::ActionSlot slot{};
  const rt::TickContext ctx{features.data(), 0, 0, &slot, nullptr};
  const rt::Status s = rt::tick(m, states.data(), ctx);
  REQUIRE(s != rt::Status::Idle);
  return {s, slot.requested == rt::kNoAction ? "" : tables.action_ids[slot.requested]};
}

Outcome learner_tick(const learn::LearnedModel& m, const double* x) {
  const learn::BtEvaluator eval(*m.bt, m.features);
  const learn::Selection s = eval.evaluate(x);
  return {s.status, s.action};
}

}  // namespace

TEST_CASE("bt agreement: the learner's evaluator and rt::tick agree on trees of every kind",
          "[bt_agreement]") {
  std::mt19937 rng(11u);
  std::uniform_int_distribution<int> grid(0, 4);
  int running = 0;
  int twisted = 0;  // trees holding a kind whose fresh tick has a twist
  for (int trial = 0; trial < 600; ++trial) {
    int budget = 24;
    const learn::LearnedModel m = model_of(random_tree(rng, 1, budget));
    const gen::Tables tables = gen::flatten(m);
    const std::string text = learn::render_text(*m.bt);
    twisted += has_twist(*m.bt);
    for (int s = 0; s < 20; ++s) {
      double x[4];
      for (double& v : x) v = 0.25 * grid(rng);
      const Outcome want = learner_tick(m, x);
      const Outcome got = runtime_tick(tables, x);
      INFO("trial " << trial << " state " << x[0] << ' ' << x[1] << ' ' << x[2] << ' ' << x[3]);
      INFO(text);
      INFO("learner " << rt::to_string(want.status) << " '" << want.action << "', runtime "
                      << rt::to_string(got.status) << " '" << got.action << "'");
      REQUIRE(got == want);
      running += got.status == rt::Status::Running && !got.action.empty();
    }
  }
  CHECK(running > 1000);  // most comparisons select an action, not just a status
  CHECK(twisted > 200);   // and many trees hold the kinds below
}

// The kinds whose fresh tick has a twist (docs/bt-semantics.md), with the runtime's answer
// worked out by hand; the evaluator must give the same.
TEST_CASE("bt agreement: the fresh-tick twists of SequenceWithMemory, Retry and Parallel",
          "[bt_agreement]") {
  const double x[4] = {1, 0, 0, 0};  // f0 true, f1 false
  const auto both = [&](const learn::LearnedModel& m, const Outcome& want) {
    CHECK(learner_tick(m, x) == want);
    CHECK(runtime_tick(gen::flatten(m), x) == want);
  };
  SECTION("SequenceWithMemory yields after a condition that succeeded: nothing started yet") {
    both(model_of(test::inner(BtKind::SequenceWithMemory,
                              {test::cond("f0", CompareOp::IsTrue), test::act("A1")})),
         Outcome{rt::Status::Running, ""});
  }
  SECTION("a Retry of 2 attempts over a failing condition retries on the next tick") {
    both(model_of(
             test::inner(BtKind::RetryUntilSuccessful, {test::cond("f1", CompareOp::IsTrue)}, 2)),
         Outcome{rt::Status::Running, ""});
  }
  SECTION("a Retry of 1 attempt over a failing condition fails") {
    both(model_of(
             test::inner(BtKind::RetryUntilSuccessful, {test::cond("f1", CompareOp::IsTrue)}, 1)),
         Outcome{rt::Status::Failure, ""});
  }
  SECTION("Parallel undecided: both Actions run and the later request owns the slot") {
    both(model_of(test::inner(BtKind::Parallel, {test::act("A1"), test::act("A2")}, 2)),
         Outcome{rt::Status::Running, "A2"});
  }
  SECTION("Parallel decided by its second child halts the Action its first started") {
    both(model_of(test::inner(BtKind::Parallel,
                              {test::act("A1"), test::cond("f0", CompareOp::IsTrue)}, 1)),
         Outcome{rt::Status::Success, ""});
  }
  SECTION("Parallel that cannot reach M fails as soon as it knows, before its last child") {
    both(model_of(test::inner(BtKind::Parallel,
                              {test::cond("f1", CompareOp::IsTrue), test::act("A2")}, 2)),
         Outcome{rt::Status::Failure, ""});
  }
}
