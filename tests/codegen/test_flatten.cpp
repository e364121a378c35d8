// Flattening a learned model into the runtime tables, against tables worked out by hand.
#include <catch2/catch.hpp>

#include "btdmp/gen/tables.hpp"
#include "btdmp/learn/dmp_fit.hpp"
#include "codegen_fixtures.hpp"

namespace {

using btdmp::gen::Tables;
using btdmp::rt::NodeKind;
using namespace btdmp;

struct N {
  NodeKind kind;
  int first, count;
  std::uint32_t arg;
};

std::string flatten_error(const learn::LearnedModel& m) {
  try {
    (void)gen::flatten(m);
  } catch (const gen::GenError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_CASE("flatten: the hand model's node table is breadth-first with contiguous children") {
  const Tables t = gen::flatten(test::hand_model());
  // Worked out by hand from the tree in codegen_fixtures.hpp: level 1 = root; level 2 = its three
  // children (nodes 1-3); level 3 = their children in order (4-5, 6, 7-9); level 4 = 10, 11.
  const N expected[] = {
      {NodeKind::ReactiveFallback, 1, 3, 0},       // 0
      {NodeKind::ReactiveSequence, 4, 2, 0},       // 1
      {NodeKind::Inverter, 6, 1, 0},               // 2
      {NodeKind::Parallel, 7, 3, 2},               // 3  M = 2
      {NodeKind::Condition, 0, 0, 0},              // 4  a         -> condition 0
      {NodeKind::Action, 0, 0, 1},                 // 5  A1        -> action 1
      {NodeKind::Condition, 0, 0, 1},              // 6  x > 0.25  -> condition 1
      {NodeKind::Condition, 0, 0, 0},              // 7  a again   -> condition 0 (shared)
      {NodeKind::Timeout, 10, 1, 500},             // 8
      {NodeKind::RetryUntilSuccessful, 11, 1, 3},  // 9
      {NodeKind::Action, 0, 0, 0},                 // 10 A0        -> action 0
      {NodeKind::Condition, 0, 0, 2},              // 11 b <= 0.5  -> condition 2
  };
  REQUIRE(t.nodes.size() == std::size(expected));
  for (std::size_t i = 0; i < t.nodes.size(); ++i) {
    INFO("node " << i);
    CHECK(t.nodes[i].kind == expected[i].kind);
    CHECK(t.nodes[i].first_child == expected[i].first);
    CHECK(t.nodes[i].child_count == expected[i].count);
    CHECK(t.nodes[i].arg == expected[i].arg);
  }
  CHECK(t.node_names[0] == "root");
}

TEST_CASE("flatten: conditions, actions, DMP offsets and capacity of the hand model") {
  const learn::LearnedModel m = test::hand_model();
  const Tables t = gen::flatten(m);
  REQUIRE(t.conditions.size() == 3);
  CHECK(t.conditions[0] == gen::ConditionRow{0, rt::CompareOp::IsTrue, 0.5});
  CHECK(t.conditions[1] == gen::ConditionRow{2, rt::CompareOp::Greater, 0.25});
  CHECK(t.conditions[2] == gen::ConditionRow{1, rt::CompareOp::LessEq, 0.5});

  REQUIRE(t.actions.size() == 2);
  CHECK(t.actions[0].first == 0);
  CHECK(t.actions[0].count == 1);
  CHECK(t.actions[1].first == 1);
  CHECK(t.actions[1].count == 2);
  CHECK(t.action_dmps == std::vector<std::uint16_t>{0, 1, 0});
  CHECK(t.action_ids == std::vector<std::string>{"A0", "A1"});
  CHECK(t.dmp_ids == std::vector<std::string>{"d0", "d1"});

  // d0: goal 2, centres 2, widths 2, weights 2 x 2 = 10 values at 0; d1: 2 + 3 + 3 + 6 = 14 at 10.
  REQUIRE(t.dmps.size() == 2);
  CHECK(t.dmps[0].goal_offset == 0);
  CHECK(t.dmps[0].basis_offset == 2);
  CHECK(t.dmps[0].weight_offset == 6);
  CHECK(t.dmps[1].goal_offset == 10);
  CHECK(t.dmps[1].basis_offset == 12);
  CHECK(t.dmps[1].weight_offset == 18);
  CHECK(t.params.size() == 24);
  CHECK(t.dmps[1].n_basis == 3);
  CHECK(t.dmps[1].alpha == m.dmps[1].params.alpha);
  CHECK(t.dmps[1].tau == m.dmps[1].params.tau);

  CHECK(t.capacity.nodes == 12);
  CHECK(t.capacity.basis == 3);
  CHECK(t.capacity.pos_dims == 2);
  CHECK(t.capacity.features == 3);
  CHECK(t.capacity.trace == gen::kDefaultTrace);
  CHECK(t.capacity.depth == 4);
  CHECK(t.capacity.dmps == t.dmps.size());
}

TEST_CASE("flatten: each DMP's parameter block is exactly learn::to_runtime's") {
  const learn::LearnedModel m = test::hand_model();
  const Tables t = gen::flatten(m);
  const gen::RuntimeTables r(t);
  for (std::size_t d = 0; d < m.dmps.size(); ++d) {
    const learn::RuntimeDmp ref = learn::to_runtime(m.dmps[d].params);
    const rt::DmpSpec& spec = r.model().dmps[d];
    CHECK(spec.basis_offset - spec.goal_offset == ref.spec.basis_offset);
    CHECK(spec.weight_offset - spec.goal_offset == ref.spec.weight_offset);
    for (std::size_t i = 0; i < ref.params.size(); ++i) {
      INFO("DMP " << d << " value " << i);
      CHECK(r.model().params[spec.goal_offset + i] == ref.params[i]);
    }
  }
}

TEST_CASE("flatten: rt::validate accepts the tables of every test model") {
  std::vector<learn::LearnedModel> models = {
      test::hand_model(), learn::load_model(test::data_path("data/base_model.json")),
      learn::load_model(BTDMP_CODEGEN_TEST_MODEL)};
  for (const learn::LearnedModel& m : models) {
    const Tables t = gen::flatten(m);
    const gen::RuntimeTables r(t);
    CHECK(rt::validate(r.model(), t.capacity) == rt::ModelError::Ok);
    // The capacity is exact: one node less, one basis less or one level less is rejected.
    rt::Capacity tight = t.capacity;
    tight.nodes = static_cast<std::uint16_t>(tight.nodes - 1);
    CHECK(rt::validate(r.model(), tight) == rt::ModelError::CapacityExceeded);
    tight = t.capacity;
    tight.basis = static_cast<std::uint16_t>(tight.basis - 1);
    CHECK(rt::validate(r.model(), tight) == rt::ModelError::CapacityExceeded);
    tight = t.capacity;
    tight.depth = static_cast<std::uint8_t>(tight.depth - 1);
    CHECK(rt::validate(r.model(), tight) == rt::ModelError::CapacityExceeded);
  }
}

TEST_CASE("flatten: errors name the node, feature, action or DMP") {
  learn::LearnedModel m = test::hand_model();
  SECTION("no tree") {
    m.bt.reset();
    CHECK(flatten_error(m) ==
          "the model has no behaviour tree (\"bt\"); learn or import one first");
  }
  SECTION("unknown feature") {
    m.bt->children[1].children[0].feature = "zz";
    CHECK(flatten_error(m) == "bt node /children/1/children/0 (Condition): unknown feature 'zz'");
  }
  SECTION("unknown action") {
    m.bt->children[0].children[1].action = "A9";
    m.bt->children[0].children[1].name = "go";
    CHECK(flatten_error(m) == "bt node /children/0/children/1 (Action 'go'): unknown action 'A9'");
  }
  SECTION("decorator with two children") {
    m.bt->children[1].children.push_back(test::act("A0"));
    CHECK(flatten_error(m) ==
          "bt node /children/1 (Inverter): a decorator has exactly one child, not 2");
  }
  SECTION("an action with a child") {
    m.bt->children[0].children[1].children.push_back(test::act("A0"));
    CHECK(flatten_error(m) == "bt node /children/0/children/1 (Action): a leaf has no children");
  }
  SECTION("an empty composite") {
    m.bt->children[0].children.clear();
    CHECK(flatten_error(m) == "bt node /children/0 (ReactiveSequence): no children");
  }
  SECTION("a Retry of no attempts") {
    m.bt->children[2].children[2].arg = 0;
    CHECK(
        flatten_error(m) ==
        "bt node /children/2/children/2 (RetryUntilSuccessful): num_attempts 0 must be at least 1");
  }
  SECTION("a Timeout past the tree's clock") {
    m.bt->children[2].children[1].arg = 3'600'001;
    CHECK(flatten_error(m) ==
          "bt node /children/2/children/1 (Timeout): msec 3600001 must be at most 3600000");
  }
  SECTION("parallel threshold above its children") {
    m.bt->children[2].arg = 4;
    CHECK(flatten_error(m) == "bt node /children/2 (Parallel): success_count 4 not in 1..3");
  }
  SECTION("DMPs of different poses") {
    m.dmps[1].params.pos_dims = 3;
    m.dmps[1].params.goal.push_back(0);
    m.dmps[1].params.weights.insert(m.dmps[1].params.weights.end(), 3, 0.0);
    CHECK(flatten_error(m) ==
          "DMP 'd1' commands a different pose than DMP 'd0' (one controller drives one pose)");
  }
  SECTION("too many position dimensions") {
    for (auto& d : m.dmps) {
      const int extra = 7;
      d.params.pos_dims += extra;
      d.params.goal.insert(d.params.goal.end(), extra, 0.0);
      d.params.weights.insert(
          d.params.weights.end(),
          static_cast<std::size_t>(extra) * static_cast<std::size_t>(d.params.n_basis), 0.0);
    }
    CHECK(flatten_error(m) == "DMP 'd0': 9 position dimensions (the runtime carries 0..8)");
  }
  SECTION("an action chain naming an unknown DMP") {
    m.actions[1].dmps[1] = "d7";
    CHECK(flatten_error(m) == "action 'A1': unknown DMP 'd7'");
  }
}
