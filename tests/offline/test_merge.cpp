// The BT stage on models: D of a model (goal rows from the demos' ends), a model's tree, and
// merging models for combined demonstrations.
#include <set>

#include <catch2/catch.hpp>

#include "btdmp/learn/bt_eval.hpp"
#include "btdmp/learn/model_bt.hpp"

using namespace btdmp::learn;

namespace {

void add_chain(LearnedModel& m, const std::string& demo, const std::string& id,
               std::size_t trajectory, std::map<std::string, double> conditions, int n_basis = 20,
               double alpha = 4) {
  DmpEntry e;
  e.id = id + "_s0";
  e.params.n_basis = n_basis;
  e.params.alpha = alpha;
  e.segment.demo = demo;
  e.segment.trajectory = trajectory;
  m.dmps.push_back(e);
  ActionChain a;
  a.id = id;
  a.dmps = {e.id};
  a.conditions = std::move(conditions);
  a.demo = demo;
  a.trajectory = trajectory;
  m.actions.push_back(a);
}

// Operation 1: scoop at S0, carry to S1, end with the ball in S1.
LearnedModel op1() {
  LearnedModel m;
  m.features = {"S0", "S1", "SH"};
  add_chain(m, "demo.csv", "demo_t0", 0, {{"S0", 1}, {"S1", 0}, {"SH", 0}});
  add_chain(m, "demo.csv", "demo_t1", 1, {{"S0", 0}, {"S1", 0}, {"SH", 1}});
  add_chain(m, "demo.csv", "demo_t2", 2, {{"S0", 0}, {"S1", 1}, {"SH", 0}});
  return m;
}

// Operation 2 (S1 occupied, place in S2), recorded under the same file and id names.
LearnedModel op2() {
  LearnedModel m;
  m.features = {"S0", "S1", "S2", "SH"};
  add_chain(m, "demo.csv", "demo_t0", 0, {{"S0", 1}, {"S1", 1}, {"S2", 0}, {"SH", 0}}, 30, 6);
  add_chain(m, "demo.csv", "demo_t1", 1, {{"S0", 0}, {"S1", 1}, {"S2", 0}, {"SH", 1}});
  add_chain(m, "demo.csv", "demo_t2", 2, {{"S0", 0}, {"S1", 1}, {"S2", 1}, {"SH", 0}});
  return m;
}

}  // namespace

TEST_CASE("D of a model: one row per chain, a demo's last trajectory is its goal", "[merge]") {
  LearnedModel m = op1();
  add_chain(m, "solo.csv", "solo_t0", 0, {{"S0", 1}, {"S1", 1}, {"SH", 1}});
  const Dataset d = dataset_from_model(m);
  CHECK(d.features == m.features);
  CHECK(d.labels == std::vector<std::string>{"demo_t0", "demo_t1", "GOAL", "solo_t0"});
  CHECK(d.rows[2] == std::vector<double>{0, 1, 0});
  ModelDatasetOptions all;
  all.final_trajectory_is_goal = false;
  CHECK(dataset_from_model(m, all).labels ==
        std::vector<std::string>{"demo_t0", "demo_t1", "demo_t2", "solo_t0"});
}

TEST_CASE("D of a model: missing values and a clashing goal label are errors", "[merge]") {
  LearnedModel m = op1();
  m.actions[1].conditions.erase("SH");
  CHECK_THROWS_WITH(dataset_from_model(m),
                    Catch::Contains("action 'demo_t1' has no value for feature 'SH'"));
  ModelDatasetOptions fill;
  fill.fill_missing = 0.0;
  CHECK(dataset_from_model(m, fill).rows[1] == std::vector<double>{0, 0, 0});
  LearnedModel g = op1();
  g.actions[0].id = "GOAL";
  CHECK_THROWS_AS(dataset_from_model(g), DatasetError);
}

TEST_CASE("a model's tree: goal check first, each chain selected in its own state", "[merge]") {
  LearnedModel m = op1();
  const BtLearnResult r = learn_model_bt(m);
  REQUIRE(m.bt.has_value());
  CHECK(r.report.accuracy == 1.0);
  CHECK(m.report.bt["dataset"]["labels"].size() == 3);
  CHECK(m.report.bt["bt_nodes"] == count_nodes(*m.bt));
  // The goal check returns Success in the goal state without starting anything.
  const BtEvaluator e(*m.bt, m.features);
  const double goal[3] = {0, 1, 0};
  CHECK(e.evaluate(goal).status == Status::Success);
  const double start[3] = {1, 0, 0};
  CHECK(e.evaluate(start).action == "demo_t0");
}

TEST_CASE("merge: union of features, clashing ids renamed, one tree over both D", "[merge]") {
  const std::vector<LearnedModel> in = {op1(), op2()};
  CHECK_THROWS_WITH(merge_models(in, {"o1.json", "o2.json"}),
                    Catch::Contains("o1.json has no feature 'S2'"));
  MergeOptions o;
  o.bt.dataset.fill_missing = 0.0;
  const MergeResult r = merge_models(in, {"o1.json", "o2.json"}, o);
  const LearnedModel& m = r.model;
  CHECK(m.features == std::vector<std::string>{"S0", "S1", "SH", "S2"});
  REQUIRE(m.dmps.size() == 6);
  REQUIRE(m.actions.size() == 6);
  CHECK(m.actions[3].id == "demo_t0_m1");
  CHECK(m.actions[3].dmps == std::vector<std::string>{"demo_t0_s0_m1"});
  CHECK(m.dmps[3].id == "demo_t0_s0_m1");
  CHECK(m.dmps[3].params.n_basis == 30);
  CHECK(m.actions[3].demo == "demo.csv_m1");
  CHECK(m.actions[0].conditions.at("S2") == 0.0);  // filled
  REQUIRE(r.actions.size() == 3);
  CHECK(r.actions[0].model == 1);
  CHECK(r.actions[0].from == "demo_t0");
  CHECK(r.actions[0].to == "demo_t0_m1");
  CHECK(r.dmps.size() == 3);
  CHECK(r.demos.size() == 1);

  // Every row of the merged D selects its label; the tree's actions are the merged model's.
  REQUIRE(m.bt.has_value());
  CHECK(r.bt.report.accuracy == 1.0);
  CHECK(r.bt.report.rows == 6);
  std::set<std::string> ids;
  for (const ActionChain& a : m.actions) {
    ids.insert(a.id);
  }
  std::vector<const BtNode*> stack{&*m.bt};
  while (!stack.empty()) {
    const BtNode* n = stack.back();
    stack.pop_back();
    if (n->kind == BtKind::Action) {
      CHECK(ids.count(n->action) == 1);
    }
    for (const BtNode& c : n->children) {
      stack.push_back(&c);
    }
  }
  const BtEvaluator e(*m.bt, m.features);
  const double o2_carry[4] = {0, 1, 1, 0};  // S0, S1, SH, S2
  CHECK(e.evaluate(o2_carry).action == "demo_t1_m1");
  const double o1_goal[4] = {0, 1, 0, 0};
  CHECK(e.evaluate(o1_goal).status == Status::Success);
}

TEST_CASE("merge: ids stay unique even against earlier renames", "[merge]") {
  // b already has an action called "demo_t1_m1", the name its own "demo_t1" would get.
  LearnedModel b = op1();
  b.actions[0].id = "demo_t1_m1";
  const MergeResult r = merge_models({op1(), b, op1()}, {});
  std::set<std::string> ids;
  for (const ActionChain& x : r.model.actions) {
    CHECK(ids.insert(x.id).second);
  }
  CHECK(ids.count("demo_t1_m1_2") == 1);
  CHECK(ids.count("demo_t0_m2") == 1);
  std::set<std::string> dmps;
  for (const DmpEntry& x : r.model.dmps) {
    CHECK(dmps.insert(x.id).second);
  }
  CHECK_THROWS_AS(merge_models({}, {}), ModelFileError);
}

TEST_CASE("action table: each action's DMP chain with N and alpha", "[merge]") {
  const ActionTable t = action_table(op2());
  REQUIRE(t.count("demo_t0") == 1);
  REQUIRE(t.at("demo_t0").size() == 1);
  CHECK(t.at("demo_t0")[0].id == "demo_t0_s0");
  CHECK(t.at("demo_t0")[0].n_basis == 30);
  CHECK(t.at("demo_t0")[0].alpha == 6);
}

TEST_CASE("merge: runtime guards are the loosest of the inputs, per feature", "[merge]") {
  LearnedModel a = op1();
  a.runtime.debounce_us = {{"S0", 20000}, {"S1", 50000}};
  a.runtime.max_repeats = 5;
  LearnedModel b = op2();
  b.runtime.debounce_us = {{"S0", 30000}, {"SH", 10000}};
  b.runtime.max_repeats = 3;
  MergeOptions o;
  o.bt.dataset.fill_missing = 0.0;
  const LearnedModel m = merge_models({a, b}, {"o1.json", "o2.json"}, o).model;
  // S0: max(20000, 30000); S1 and SH from the one model that debounces them; S2 none.
  CHECK(m.runtime.debounce_us ==
        std::map<std::string, std::uint32_t>{{"S0", 30000}, {"S1", 50000}, {"SH", 10000}});
  CHECK(m.runtime.max_repeats == 5);
  // A model without a repeat limit (0) makes the merged model unlimited too.
  b.runtime.max_repeats = 0;
  CHECK(merge_models({a, b}, {"o1.json", "o2.json"}, o).model.runtime.max_repeats == 0);
}
