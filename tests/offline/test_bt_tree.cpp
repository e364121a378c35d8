// BtNode: BehaviorTree.CPP names, sizes, and the model.json form with its error messages.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "btdmp/learn/bt_tree.hpp"
#include "support_bt_nodes.hpp"

using namespace btdmp::learn;
using btdmp::learn::test::with;
using nlohmann::json;

namespace {

BtNode leaf(BtKind k, const char* s) {
  BtNode n;
  n.kind = k;
  if (k == BtKind::Action) {
    n.action = s;
  }
  if (k == BtKind::Condition) {
    n.feature = s;
  }
  return n;
}

// One node of every kind: 18 nodes, depth 5.
BtNode every_kind() {
  BtNode le = leaf(BtKind::Condition, "x");
  le.op = CompareOp::LessEq;
  le.threshold = 0.1 + 0.2;
  BtNode gt = leaf(BtKind::Condition, "y");
  gt.op = CompareOp::Greater;
  gt.threshold = -2.5;
  BtNode root = with(
      BtKind::ReactiveFallback,
      {with(BtKind::Sequence, {leaf(BtKind::Condition, "S1"), le}),
       with(BtKind::ReactiveSequence, {gt, leaf(BtKind::Action, "a")}),
       with(BtKind::Parallel, {leaf(BtKind::Action, "b"), leaf(BtKind::Action, "c")}, 1),
       with(BtKind::SequenceWithMemory,
            {with(BtKind::Inverter, {leaf(BtKind::Condition, "S0")}),
             with(BtKind::RetryUntilSuccessful, {leaf(BtKind::Action, "d")}, 3),
             with(BtKind::Timeout, {with(BtKind::Fallback, {leaf(BtKind::Action, "e")})}, 1500)})});
  root.name = "policy";
  return root;
}

std::string error_of(const json& j) {
  try {
    (void)j.get<BtNode>();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  FAIL("no std::invalid_argument thrown for " << j.dump());
  return {};
}

}  // namespace

TEST_CASE("kind names are BehaviorTree.CPP v4's and read back", "[bt_tree]") {
  const std::vector<std::pair<BtKind, std::string>> names = {
      {BtKind::Sequence, "Sequence"},
      {BtKind::Fallback, "Fallback"},
      {BtKind::Parallel, "Parallel"},
      {BtKind::ReactiveSequence, "ReactiveSequence"},
      {BtKind::ReactiveFallback, "ReactiveFallback"},
      {BtKind::SequenceWithMemory, "SequenceWithMemory"},
      {BtKind::Inverter, "Inverter"},
      {BtKind::RetryUntilSuccessful, "RetryUntilSuccessful"},
      {BtKind::Timeout, "Timeout"},
      {BtKind::Condition, "Condition"},
      {BtKind::Action, "Action"}};
  for (const auto& [k, s] : names) {
    CHECK(to_string(k) == s);
    CHECK(bt_kind_from_string(s) == k);
  }
  CHECK_THROWS_WITH(bt_kind_from_string("Sequense"),
                    Catch::Contains("unknown behaviour-tree node kind 'Sequense'"));
}

TEST_CASE("count_nodes and tree_depth", "[bt_tree]") {
  const BtNode t = every_kind();
  CHECK(count_nodes(t) == 18);
  CHECK(tree_depth(t) == 5);  // root > SequenceWithMemory > Timeout > Fallback > Action
  CHECK(count_nodes(leaf(BtKind::Action, "a")) == 1);
  CHECK(tree_depth(leaf(BtKind::Action, "a")) == 1);
}

TEST_CASE("JSON round trip keeps every field, thresholds exactly", "[bt_tree]") {
  const BtNode t = every_kind();
  json j;
  to_json(j, t);
  CHECK(j["kind"] == "ReactiveFallback");
  CHECK(j["name"] == "policy");
  CHECK(j["children"][0]["children"][0] ==
        json{{"kind", "Condition"}, {"feature", "S1"}, {"op", "IsTrue"}});
  CHECK(j["children"][2]["success_count"] == 1);
  CHECK(j["children"][3]["children"][1]["num_attempts"] == 3);
  CHECK(j["children"][3]["children"][2]["msec"] == 1500);
  const BtNode back = json::parse(j.dump()).get<BtNode>();
  json again;
  to_json(again, back);
  CHECK(again == j);
  CHECK(back.children[0].children[1].threshold == 0.1 + 0.2);
}

TEST_CASE("bad JSON: each error names the node path and the field", "[bt_tree]") {
  CHECK_THAT(error_of(json::array()), Catch::Contains("bt node /: must be an object"));
  CHECK_THAT(error_of(json::object()), Catch::Contains("missing field 'kind'"));
  CHECK_THAT(error_of({{"kind", 3}}), Catch::Contains("field 'kind' must be a string"));
  CHECK_THAT(error_of({{"kind", "Sequence"}, {"children", {{{"kind", "Nope"}}}}}),
             Catch::Contains("bt node /children/0: field 'kind': unknown behaviour-tree node kind "
                             "'Nope'"));
  CHECK_THAT(error_of({{"kind", "Condition"}, {"op", "IsTrue"}}),
             Catch::Contains("missing field 'feature'"));
  CHECK_THAT(error_of({{"kind", "Condition"}, {"feature", "x"}, {"op", "Less"}}),
             Catch::Contains("field 'op': unknown comparison 'Less' (expected IsTrue, LessEq or "
                             "Greater)"));
  CHECK_THAT(error_of({{"kind", "Condition"}, {"feature", "x"}, {"op", "LessEq"}}),
             Catch::Contains("missing field 'threshold'"));
  CHECK_THAT(
      error_of({{"kind", "Condition"}, {"feature", "x"}, {"op", "LessEq"}, {"threshold", "1"}}),
      Catch::Contains("field 'threshold' must be a number"));
  CHECK_THAT(error_of({{"kind", "Action"}, {"action", ""}}),
             Catch::Contains("field 'action' must not be empty"));
  CHECK_THAT(error_of({{"kind", "Action"}, {"action", "a"}, {"children", {{{"kind", "Action"}}}}}),
             Catch::Contains("field 'children': a Action has no children"));
  CHECK_THAT(error_of({{"kind", "Fallback"}, {"children", json::array()}}),
             Catch::Contains("a Fallback needs children"));
  CHECK_THAT(error_of({{"kind", "Sequence"}}), Catch::Contains("field 'children': missing"));
  const json act = {{"kind", "Action"}, {"action", "a"}};
  CHECK_THAT(error_of({{"kind", "Inverter"}, {"children", {act, act}}}),
             Catch::Contains("a Inverter has exactly one child, not 2"));
  CHECK_THAT(error_of({{"kind", "Timeout"}, {"children", {act}}}),
             Catch::Contains("missing field 'msec'"));
  CHECK_THAT(
      error_of({{"kind", "RetryUntilSuccessful"}, {"num_attempts", -1}, {"children", {act}}}),
      Catch::Contains("field 'num_attempts' must be a non-negative integer"));
  CHECK_THAT(error_of({{"kind", "Parallel"}, {"success_count", 3}, {"children", {act, act}}}),
             Catch::Contains("field 'success_count': must be in 1..2"));
  CHECK_THAT(error_of({{"kind", "Sequence"},
                       {"children", {act, {{"kind", "Sequence"}, {"children", {{{"kind", 1}}}}}}}}),
             Catch::Contains("bt node /children/1/children/0"));
}
