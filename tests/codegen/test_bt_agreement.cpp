// Property: the learner's one-tick evaluator (learn::BtEvaluator, offline/src/bt_eval.cpp) and
// the runtime (rt::tick on the tables gen::flatten makes) agree, from a fresh tree, on the root
// status and on the action that gets the motion slot - over random trees of the node kinds the
// learner emits and random states. Where they cannot agree (Parallel, SequenceWithMemory, a
// Retry of several attempts) an example shows the difference, with values worked out by hand.
#include <random>
#include <vector>

#include <catch2/catch.hpp>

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

// Learned-tree kinds: reactive and plain sequences/fallbacks, Inverter, and the decorators a
// fresh tick passes through (Timeout, a one-attempt Retry).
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
  const int r = pick(rng) % 7;
  if (r >= 4) {
    const BtKind decorators[] = {BtKind::Inverter, BtKind::Timeout, BtKind::RetryUntilSuccessful};
    const std::uint32_t args[] = {0, 100, 1};
    return test::inner(decorators[r - 4], {random_tree(rng, depth + 1, budget)}, args[r - 4]);
  }
  const BtKind kinds[] = {BtKind::Sequence, BtKind::Fallback, BtKind::ReactiveSequence,
                          BtKind::ReactiveFallback};
  std::vector<BtNode> children;
  const int n = 1 + pick(rng) % 4;
  for (int i = 0; i < n && budget > 0; ++i) children.push_back(random_tree(rng, depth + 1, budget));
  if (children.empty()) children.push_back(test::act("A0"));
  return test::inner(kinds[r], std::move(children));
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

TEST_CASE("bt agreement: the learner's evaluator and rt::tick agree on learned-kind trees",
          "[bt_agreement]") {
  std::mt19937 rng(11u);
  std::uniform_int_distribution<int> grid(0, 4);
  int running = 0;
  for (int trial = 0; trial < 400; ++trial) {
    int budget = 24;
    const learn::LearnedModel m = model_of(random_tree(rng, 1, budget));
    const gen::Tables tables = gen::flatten(m);
    for (int s = 0; s < 20; ++s) {
      double x[4];
      for (double& v : x) v = 0.25 * grid(rng);
      const Outcome want = learner_tick(m, x);
      const Outcome got = runtime_tick(tables, x);
      INFO("trial " << trial << " state " << x[0] << ' ' << x[1] << ' ' << x[2] << ' ' << x[3]);
      INFO("learner " << rt::to_string(want.status) << " '" << want.action << "', runtime "
                      << rt::to_string(got.status) << " '" << got.action << "'");
      REQUIRE(got == want);
      running += got.status == rt::Status::Running && !got.action.empty();
    }
  }
  CHECK(running > 1000);  // most comparisons select an action, not just a status
}

// The kinds the learner does not emit, where one fresh tick differs (docs/bt-semantics.md).
TEST_CASE("bt agreement: where a fresh tick differs from the learner's evaluator",
          "[bt_agreement]") {
  const double x[4] = {1, 0, 0, 0};  // f0 true, f1 false
  SECTION("SequenceWithMemory yields after a condition that succeeded") {
    const learn::LearnedModel m = model_of(test::inner(
        BtKind::SequenceWithMemory, {test::cond("f0", CompareOp::IsTrue), test::act("A1")}));
    CHECK(learner_tick(m, x) == Outcome{rt::Status::Running, "A1"});
    CHECK(runtime_tick(gen::flatten(m), x) == Outcome{rt::Status::Running, ""});
  }
  SECTION("a Retry of 2 attempts over a failing condition retries on the next tick") {
    const learn::LearnedModel m = model_of(
        test::inner(BtKind::RetryUntilSuccessful, {test::cond("f1", CompareOp::IsTrue)}, 2));
    CHECK(learner_tick(m, x) == Outcome{rt::Status::Failure, ""});
    CHECK(runtime_tick(gen::flatten(m), x) == Outcome{rt::Status::Running, ""});
  }
  SECTION("Parallel: the runtime stops once decided and the later live request owns the slot") {
    const learn::LearnedModel m =
        model_of(test::inner(BtKind::Parallel, {test::act("A1"), test::act("A2")}, 2));
    CHECK(learner_tick(m, x) == Outcome{rt::Status::Running, "A1"});
    CHECK(runtime_tick(gen::flatten(m), x) == Outcome{rt::Status::Running, "A2"});
  }
}
