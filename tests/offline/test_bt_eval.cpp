// One static tick of a BtNode: which action a state selects, per node kind.
#include <catch2/catch.hpp>

#include "btdmp/learn/bt_eval.hpp"
#include "support_bt_nodes.hpp"

using namespace btdmp::learn;
using namespace btdmp::learn::test;

namespace {

const std::vector<std::string> kFeatures = {"p", "q", "x"};

Selection run(const BtNode& t, double p, double q, double x = 0) {
  const double v[3] = {p, q, x};
  return BtEvaluator(t, kFeatures).evaluate(v);
}

}  // namespace

TEST_CASE("conditions compare one feature", "[bt_eval]") {
  CHECK(run(cond("p"), 1, 0).status == Status::Success);
  CHECK(run(cond("p"), 0.5, 0).status == Status::Failure);  // IsTrue is > 0.5
  CHECK(run(cond("x", CompareOp::LessEq, 2), 0, 0, 2).status == Status::Success);
  CHECK(run(cond("x", CompareOp::LessEq, 2), 0, 0, 2.01).status == Status::Failure);
  CHECK(run(cond("x", CompareOp::Greater, 2), 0, 0, 2).status == Status::Failure);
  CHECK(run(cond("x", CompareOp::Greater, 2), 0, 0, 3).status == Status::Success);
}

TEST_CASE("a priority fallback of sequences selects the first branch whose conditions hold",
          "[bt_eval]") {
  const BtNode t = with(BtKind::ReactiveFallback,
                        {with(BtKind::Sequence, {cond("p"), cond("q")}),  // goal: Success
                         with(BtKind::ReactiveSequence, {cond("p"), act("A")}),
                         with(BtKind::ReactiveSequence, {cond("q"), act("B")})});
  CHECK(run(t, 1, 1).status == Status::Success);
  CHECK(run(t, 1, 1).action.empty());
  CHECK(run(t, 1, 0).action == "A");
  CHECK(run(t, 1, 0).status == Status::Running);
  CHECK(run(t, 0, 1).action == "B");
  CHECK(run(t, 0, 0).status == Status::Failure);
  const double v[3] = {1, 1, 0};
  const BtEvaluator e(t, kFeatures);
  CHECK(e.label(v, "GOAL") == "GOAL");
  const double none[3] = {0, 0, 0};
  CHECK(e.label(none, "GOAL").empty());
}

TEST_CASE("sequence variants and fallbacks stop at the first running action", "[bt_eval]") {
  for (BtKind k : {BtKind::Sequence, BtKind::ReactiveSequence, BtKind::SequenceWithMemory}) {
    const BtNode t = with(k, {act("A"), act("B")});
    CHECK(run(t, 0, 0).action == "A");
  }
  for (BtKind k : {BtKind::Fallback, BtKind::ReactiveFallback}) {
    const BtNode t = with(k, {cond("p"), act("B"), act("C")});
    CHECK(run(t, 0, 0).action == "B");
    CHECK(run(t, 1, 0).status == Status::Success);
  }
}

TEST_CASE("decorators", "[bt_eval]") {
  const BtNode inv = with(BtKind::Inverter, {cond("p")});
  CHECK(run(inv, 1, 0).status == Status::Failure);
  CHECK(run(inv, 0, 0).status == Status::Success);
  CHECK(run(with(BtKind::Inverter, {act("A")}), 0, 0).status == Status::Running);
  // A failed attempt with attempts left: the next one is the next tick's (rt::tick's Retry).
  CHECK(run(with(BtKind::RetryUntilSuccessful, {cond("p")}, 3), 0, 0).status == Status::Running);
  CHECK(run(with(BtKind::RetryUntilSuccessful, {cond("p")}, 3), 0, 0).action.empty());
  CHECK(run(with(BtKind::RetryUntilSuccessful, {cond("p")}, 1), 0, 0).status == Status::Failure);
  CHECK(run(with(BtKind::RetryUntilSuccessful, {cond("p")}, 3), 1, 0).status == Status::Success);
  CHECK(run(with(BtKind::Timeout, {act("A")}, 100), 0, 0).action == "A");
}

TEST_CASE("parallel: M of N", "[bt_eval]") {
  // Two conditions and an action: succeeds when >= M succeed, fails when > N - M fail.
  const auto par = [](std::uint32_t m) {
    return with(BtKind::Parallel, {cond("p"), cond("q"), act("A")}, m);
  };
  CHECK(run(par(2), 1, 1).status == Status::Success);
  CHECK(run(par(2), 1, 0).status == Status::Running);  // 1 ok, 1 failed, 1 running
  CHECK(run(par(2), 1, 0).action == "A");
  CHECK(run(par(2), 0, 0).status == Status::Failure);  // 2 failed > 3 - 2
  CHECK(run(par(3), 1, 0).status == Status::Failure);  // 1 failed > 0
  CHECK(run(par(1), 0, 1).status == Status::Success);
}

TEST_CASE("unknown features are an error, scores count labels", "[bt_eval]") {
  CHECK_THROWS_WITH(BtEvaluator(cond("zz"), kFeatures), Catch::Contains("'zz'"));
  const BtNode t = with(BtKind::ReactiveFallback,
                        {with(BtKind::ReactiveSequence, {cond("p"), act("A")}), act("B")});
  Dataset d;
  d.features = {"q", "p"};  // matched by name, in any order
  d.add_row({0, 1}, "A");
  d.add_row({1, 0}, "B");
  d.add_row({1, 1}, "B");
  const DatasetScore s = score_on_dataset(t, d);
  CHECK(s.rows == 3);
  CHECK(s.correct == 2);
  CHECK(s.accuracy == Approx(2.0 / 3.0));
  CHECK(s.nodes == 5);
  CHECK(s.wrong_rows == std::vector<std::size_t>{2});
}
