// Pruning selection: a BT per level of the cost-complexity path, the most-pruned one that agrees
// with the unpruned tree on every row is kept; every level is reported.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "btdmp/learn/bt_eval.hpp"
#include "btdmp/learn/bt_learn.hpp"
#include "support_datasets.hpp"

using namespace btdmp::learn;

namespace {

// The example of test_cart.cpp (path alphas 0, 4/135, 128/405). Collapsing node b (level 1)
// keeps every row's class: a = 1, b = 1 rows go to B either way (B is their majority, 2 of 3).
// The root alone (level 2) says A everywhere: the five a = 1 rows change, 4 of 9 agree.
using btdmp::learn::test::nine_rows;

}  // namespace

TEST_CASE("the most-pruned level that agrees on every row is selected", "[bt_prune]") {
  const BtLearnResult r = learn_bt(nine_rows());
  const BtLearnReport& rep = r.report;
  REQUIRE(rep.levels.size() == 3);
  CHECK(rep.levels[0].alpha == 0.0);
  CHECK(rep.levels[1].alpha == Approx(4.0 / 135.0));
  CHECK(rep.levels[2].alpha == Approx(128.0 / 405.0));
  CHECK(rep.levels[0].leaves == 3);
  CHECK(rep.levels[1].leaves == 2);
  CHECK(rep.levels[2].leaves == 1);
  CHECK(rep.levels[0].agreement == 1.0);
  CHECK(rep.levels[1].agreement == 1.0);
  CHECK(rep.levels[2].agreement == Approx(4.0 / 9.0));
  CHECK(rep.selected_level == 1);
  CHECK(rep.levels[1].selected);
  CHECK_FALSE(rep.levels[0].selected);
  // Levels 0 and 1 are the same function (a -> B, else A): RF[RSeq(a, B), A] = 5 nodes (B's
  // last row is later, so it goes first). Level 2: RF[A] = 2 nodes.
  CHECK(rep.levels[0].bt_nodes == std::optional<std::size_t>(5));
  CHECK(rep.levels[1].bt_nodes == std::optional<std::size_t>(5));
  CHECK(rep.levels[2].bt_nodes == std::optional<std::size_t>(2));
  CHECK(r.decision_tree.leaf_count() == 2);
  REQUIRE(r.tree.children.size() == 2);
  CHECK(r.tree.children[0].children[1].action == "B");
  // The A row among a = 1, b = 1 is outvoted: 8 of 9 rows select their label.
  CHECK(rep.accuracy == Approx(8.0 / 9.0));
  REQUIRE(rep.conflicts.size() == 1);
  CHECK(rep.conflicts[0].rows == std::vector<std::size_t>{5, 7, 8});
}

TEST_CASE("the report serialises every level", "[bt_prune]") {
  const BtLearnResult r = learn_bt(nine_rows());
  nlohmann::json j;
  to_json(j, r.report);
  REQUIRE(j["pruning"].size() == 3);
  CHECK(j["pruning"][1]["selected"] == true);
  CHECK(j["pruning"][2]["bt_nodes"] == 2);
  CHECK(j["pruning"][2]["agreement"].get<double>() == Approx(4.0 / 9.0));
  CHECK(j["selected_level"] == 1);
  CHECK(j["decision_tree"]["leaves"] == 3);
  CHECK(j["conflicts"][0]["resolved"] == "B");
  CHECK(j["conflicts"][0]["counts"]["A"] == 1);
  CHECK(j["equations"].size() == 2);
  CHECK(j["bt_nodes"] == 5);
  CHECK(j.contains("seconds"));
}

TEST_CASE("without pruning only the full tree is built", "[bt_prune]") {
  BtLearnOptions o;
  o.prune = false;
  const BtLearnResult r = learn_bt(nine_rows(), o);
  REQUIRE(r.report.levels.size() == 1);
  CHECK(r.report.selected_level == 0);
  CHECK(r.decision_tree.leaf_count() == 3);
}

TEST_CASE("a pruned level that predicts the goal everywhere is reported without a BT",
          "[bt_prune]") {
  // GOAL is the majority (3 of 5): the root alone would only ever say GOAL.
  Dataset d;
  d.features = {"a", "b"};
  d.add_row({1, 0}, "push");
  d.add_row({0, 1}, "pull");
  d.add_row({0, 0}, "GOAL");
  d.add_row({0, 0}, "GOAL");
  d.add_row({0, 0}, "GOAL");
  const BtLearnResult r = learn_bt(d);
  const auto& last = r.report.levels.back();
  CHECK(last.leaves == 1);
  CHECK_FALSE(last.bt_nodes.has_value());
  CHECK(last.agreement == 0.0);
  CHECK(r.report.accuracy == 1.0);
  CHECK(r.report.levels[r.report.selected_level].agreement == 1.0);
}
