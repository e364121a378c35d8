// validate() rejects every inconsistent table with its own error code, and says where.
#include <array>
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "btdmp/rt/dmp.hpp"
#include "btdmp/rt/model.hpp"
#include "reference_model.hpp"

using namespace btdmp;
using rt::ModelError;
using rt::NodeKind;
using rt::Table;

namespace {

// A mutable copy of the reference model's tables, so each case can break one thing.
struct Tables {
  std::vector<rt::Node> nodes;
  std::vector<rt::ConditionSpec> conditions;
  std::vector<rt::ActionSpec> actions;
  std::vector<std::uint16_t> action_dmps;
  std::vector<rt::DmpSpec> dmps;
  std::vector<rt::real> params;
  rt::Model model;

  Tables() {
    const rt::Model& r = test::reference_model();
    nodes.assign(r.nodes, r.nodes + r.node_count);
    conditions.assign(r.conditions, r.conditions + r.condition_count);
    actions.assign(r.actions, r.actions + r.action_count);
    action_dmps.assign(r.action_dmps, r.action_dmps + r.action_dmp_count);
    dmps.assign(r.dmps, r.dmps + r.dmp_count);
    params.assign(r.params, r.params + r.param_count);
    model = r;
  }
  rt::ModelCheck check(rt::Capacity cap = test::kReferenceCapacity) {
    model.nodes = nodes.data();
    model.node_count = static_cast<std::uint16_t>(nodes.size());
    model.conditions = conditions.data();
    model.actions = actions.data();
    model.action_dmps = action_dmps.data();
    model.dmps = dmps.data();
    model.params = params.data();
    model.param_count = static_cast<std::uint32_t>(params.size());
    return rt::validate(model, cap);
  }
};

}  // namespace

TEST_CASE("the reference model is valid in both root variants") {
  CHECK(rt::validate(test::reference_model(false), test::kReferenceCapacity) == ModelError::Ok);
  CHECK(rt::validate(test::reference_model(true), test::kReferenceCapacity) == ModelError::Ok);
}

TEST_CASE("structural errors in the node table") {
  Tables t;
  SECTION("child index out of range") {
    t.nodes[3].first_child = 17;  // 17 + 5 > 19
    const rt::ModelCheck c = t.check();
    CHECK(c == ModelError::ChildOutOfRange);
    CHECK(c.table == Table::Nodes);
    CHECK(c.index == 3);
  }
  SECTION("children not breadth-first (shared or skipped nodes)") {
    t.nodes[2].first_child = 4;  // sequence 2 claims sequence 1's children
    CHECK(t.check() == ModelError::NotATree);
  }
  SECTION("a node nobody points at") {
    t.nodes.push_back(rt::Node{NodeKind::Condition, 0, 0, 0});
    CHECK(t.check(rt::Capacity{20, 100, 3, 6, 16, 3}) == ModelError::NotATree);
  }
  SECTION("a cycle back to the root") {
    t.nodes[6] = rt::Node{NodeKind::Inverter, 0, 1, 0};
    CHECK(t.check() == ModelError::NotATree);
  }
  SECTION("a leaf with children") {
    t.nodes[4].child_count = 1;
    const rt::ModelCheck c = t.check();
    CHECK(c == ModelError::BadArity);
    CHECK(c.table == Table::Nodes);
    CHECK(c.index == 4);
    CHECK(c.found == 1);  // the child count
  }
  SECTION("a decorator with two children") {
    t.nodes[0] = rt::Node{NodeKind::Inverter, 1, 2, 0};
    const rt::ModelCheck c = t.check();
    CHECK(c == ModelError::BadArity);
    CHECK(c.index == 0);
    CHECK(c.found == 2);
  }
  SECTION("a kind outside the vocabulary") {
    t.nodes[4].kind = static_cast<NodeKind>(rt::kNodeKindCount);
    const rt::ModelCheck c = t.check();
    CHECK(c == ModelError::BadKind);
    CHECK(c.table == Table::Nodes);
    CHECK(c.index == 4);
  }
  SECTION("empty composite") {
    t.nodes.resize(1);
    t.nodes[0].child_count = 0;
    CHECK(t.check() == ModelError::BadArity);
  }
  SECTION("empty tree") {
    t.nodes.clear();
    CHECK(t.check() == ModelError::EmptyTree);
  }
  SECTION("parallel threshold above child count") {
    t.nodes[0] = rt::Node{NodeKind::Parallel, 1, 3, 4};
    CHECK(t.check() == ModelError::BadParallelThreshold);
  }
  SECTION("capacity: too many nodes, too deep; the check names the limit and both figures") {
    const rt::ModelCheck nodes = t.check(rt::Capacity{18, 100, 3, 6, 16, 3});
    CHECK(nodes == ModelError::CapacityExceeded);
    CHECK(nodes.table == Table::Capacity);
    CHECK(nodes.limit == rt::Limit::Nodes);
    CHECK(nodes.allowed == 18);
    CHECK(nodes.found == 19);
    const rt::ModelCheck depth = t.check(rt::Capacity{19, 100, 3, 6, 16, 2});
    CHECK(depth == ModelError::CapacityExceeded);
    CHECK(depth.limit == rt::Limit::Depth);
    CHECK(depth.allowed == 2);
    CHECK(depth.found == 3);  // root, Sequences, leaves
  }
  SECTION("a Timeout longer than the tree's clock allows") {
    t.nodes.push_back(rt::Node{NodeKind::Condition, 0, 0, 0});
    t.nodes[0] = rt::Node{NodeKind::Timeout, 1, 1, rt::kMaxTimeoutMs + 1};
    t.nodes[1] = rt::Node{NodeKind::Condition, 0, 0, 0};
    t.nodes.resize(2);
    const rt::ModelCheck c = t.check();
    CHECK(c == ModelError::BadArgument);
    CHECK(c.table == Table::Nodes);
    CHECK(c.index == 0);
    CHECK(c.found == rt::kMaxTimeoutMs + 1);
    t.nodes[0].arg = rt::kMaxTimeoutMs;
    CHECK(t.check() == ModelError::Ok);
  }
  SECTION("a Retry of no attempts") {
    t.nodes.resize(2);
    t.nodes[0] = rt::Node{NodeKind::RetryUntilSuccessful, 1, 1, 0};
    t.nodes[1] = rt::Node{NodeKind::Condition, 0, 0, 0};
    const rt::ModelCheck c = t.check();
    CHECK(c == ModelError::BadArgument);
    CHECK(c.index == 0);
    CHECK(c.found == 0);
    t.nodes[0].arg = 1;
    CHECK(t.check() == ModelError::Ok);
  }
  SECTION("a child-count error comes before an argument error") {
    t.nodes.resize(1);
    t.nodes[0] = rt::Node{NodeKind::RetryUntilSuccessful, 0, 0, 0};  // no child, 0 attempts
    CHECK(t.check() == ModelError::BadArity);
  }
}

TEST_CASE("reference errors") {
  Tables t;
  SECTION("unknown condition") {
    t.nodes[4].arg = 6;
    CHECK(t.check() == ModelError::UnknownCondition);
  }
  SECTION("a compare op outside the vocabulary") {
    REQUIRE(t.conditions.size() >= 2);
    t.conditions[1].op = static_cast<rt::CompareOp>(rt::kCompareOpCount);
    const rt::ModelCheck c = t.check();
    CHECK(c == ModelError::BadCompareOp);
    CHECK(c.table == Table::Conditions);
    CHECK(c.index == 1);
    CHECK(c.found == rt::kCompareOpCount);
  }
  SECTION("unknown feature") {
    t.conditions[0].feature = 6;
    CHECK(t.check() == ModelError::UnknownFeature);
  }
  SECTION("unknown action") {
    t.nodes[6].arg = 9;
    CHECK(t.check() == ModelError::UnknownAction);
  }
  SECTION("unknown DMP id") {
    t.action_dmps[3] = 9;
    CHECK(t.check() == ModelError::UnknownDmp);
  }
  SECTION("empty chain") {
    t.actions[0].count = 0;
    CHECK(t.check() == ModelError::UnknownDmp);
  }
}

TEST_CASE("DMP parameter errors") {
  Tables t;
  const rt::DmpSpec& d = t.dmps[2];
  SECTION("NaN in a weight") {
    t.params[d.weight_offset + 17] = std::numeric_limits<rt::real>::quiet_NaN();
    CHECK(t.check() == ModelError::NonFiniteParam);
  }
  SECTION("Inf in a goal") {
    t.params[d.goal_offset] = std::numeric_limits<rt::real>::infinity();
    CHECK(t.check() == ModelError::NonFiniteParam);
  }
  SECTION("non-unit quaternion goal") {
    t.params[d.goal_offset + 3] *= rt::real(1.01);
    CHECK(t.check() == ModelError::NonUnitQuaternionGoal);
  }
  SECTION("basis capacity exceeded: at DMP 0, 100 bases where 99 fit") {
    const rt::ModelCheck c = t.check(rt::Capacity{19, 99, 3, 6, 16, 3});
    CHECK(c == ModelError::CapacityExceeded);
    CHECK(c.table == Table::Dmps);
    CHECK(c.index == 0);
    CHECK(c.limit == rt::Limit::Basis);
    CHECK(c.allowed == 99);
    CHECK(c.found == 100);
  }
  SECTION("offsets past the parameter table") {
    t.dmps[8].weight_offset = static_cast<std::uint32_t>(t.params.size()) - 10;
    CHECK(t.check() == ModelError::ParamOutOfRange);
  }
  SECTION("centres must not increase") {
    std::swap(t.params[d.basis_offset + 3], t.params[d.basis_offset + 4]);
    CHECK(t.check() == ModelError::BadBasis);
  }
  SECTION("zero width") {
    t.params[d.basis_offset + 100 + 5] = 0;
    CHECK(t.check() == ModelError::BadBasis);
  }
  SECTION("non-positive constants") {
    t.dmps[1].alpha = 0;
    CHECK(t.check() == ModelError::BadDmpConstant);
  }
  SECTION("mixed pose shapes") {
    t.dmps[4].has_orientation = false;
    const rt::ModelCheck c = t.check();
    CHECK(c == ModelError::MixedPoses);
    CHECK(c.table == Table::Dmps);
    CHECK(c.index == 4);
  }
}

// Model::dmp_constants as a generator writes them: dmp_prepare()'s for each DMP. validate()
// cannot tell whether the numbers are right (that is the generator's test), only that the step
// may use them safely: the right DMP, finite numbers, windows within the bases.
TEST_CASE("generated start constants: for their DMP, finite, windows within n_basis") {
  Tables t;
  std::vector<rt::DmpConstants> k(t.dmps.size());
  t.check();  // points model.dmps and model.params at the copies the constants refer to
  for (std::size_t d = 0; d < k.size(); ++d) {
    rt::DmpDim scratch[rt::kMaxPosDims + 3];
    REQUIRE(rt::dmp_prepare(k[d], t.dmps[d], t.params.data(), 1, rt::real(0.001), scratch,
                            rt::kMaxPosDims + 3) == rt::DmpError::Ok);
  }
  t.model.dmp_constants = k.data();
  REQUIRE(t.check().ok());
  const std::size_t last = k.size() - 1;
  const auto broken = [&](auto&& edit) {
    std::vector<rt::DmpConstants> copy = k;
    edit(copy[last]);
    t.model.dmp_constants = copy.data();
    const rt::ModelCheck c = t.check();
    CHECK(c == ModelError::BadStartConstants);
    CHECK(c.table == Table::Dmps);
    CHECK(c.index == last);
  };
  broken([&](rt::DmpConstants& c) { c.spec = &t.dmps[0]; });  // another DMP's
  broken([&](rt::DmpConstants& c) {
    c.basis_hi = static_cast<std::uint16_t>(t.dmps[last].n_basis + 1);
  });
  broken([&](rt::DmpConstants& c) { c.basis_lo1 = c.basis_hi1; });  // an empty window
  broken([](rt::DmpConstants& c) { c.phi[2] = std::numeric_limits<rt::real>::quiet_NaN(); });
  broken([](rt::DmpConstants& c) { c.acc1[0] = std::numeric_limits<rt::real>::infinity(); });
  // A unit goal must be the model's goal as a start normalises it, bit for bit.
  REQUIRE(t.dmps[last].has_orientation);
  REQUIRE(k[last].goal_ready);
  broken([](rt::DmpConstants& c) { c.q_goal[1] += rt::real(0.25); });
  broken([](rt::DmpConstants& c) {
    for (rt::real& v : c.q_goal) v = -v;  // the same rotation, but not what a start computes
  });
  broken([](rt::DmpConstants& c) { c.q_goal[3] = std::nextafter(c.q_goal[3], rt::real(2)); });
}

TEST_CASE("every error has its own description") {
  std::set<std::string> texts;
  const int last = static_cast<int>(ModelError::BadCompareOp);  // the last code
  for (int e = 0; e <= last; ++e) {
    const char* text = rt::to_string(static_cast<ModelError>(e));
    REQUIRE(text != nullptr);
    CHECK(std::string(text) != "unknown model error");
    texts.insert(text);
  }
  CHECK(texts.size() == static_cast<std::size_t>(last) + 1);
  CHECK(std::string(rt::to_string(static_cast<ModelError>(last + 1))) == "unknown model error");
}

TEST_CASE("validate_tree checks the tree alone: no DMP, action table or parameters needed") {
  // Fallback(IsTrue f0, Action 0): the action table is empty and no DMP exists.
  const rt::Node nodes[3] = {
      {NodeKind::Fallback, 1, 2, 0}, {NodeKind::Condition, 0, 0, 0}, {NodeKind::Action, 0, 0, 0}};
  const rt::ConditionSpec conditions[1] = {{0, rt::CompareOp::IsTrue, 0}};
  rt::Model m{};
  m.nodes = nodes;
  m.node_count = 3;
  m.conditions = conditions;
  m.condition_count = 1;
  m.feature_count = 1;
  const rt::Capacity cap = rt::required_capacity(m);
  CHECK(cap.nodes == 3);
  CHECK(cap.depth == 2);
  CHECK(cap.features == 1);
  CHECK(rt::validate_tree(m, cap) == ModelError::Ok);
  CHECK(rt::validate(m, cap) == ModelError::UnknownAction);  // the full check wants the action
  m.feature_count = 0;
  CHECK(rt::validate_tree(m, cap) == ModelError::UnknownFeature);
}

TEST_CASE("required_capacity is the smallest capacity validate accepts") {
  const rt::Model& r = test::reference_model();
  const rt::Capacity cap = rt::required_capacity(r);
  CHECK(cap.nodes == test::kReferenceCapacity.nodes);
  CHECK(cap.basis == test::kReferenceCapacity.basis);
  CHECK(cap.pos_dims == test::kReferenceCapacity.pos_dims);
  CHECK(cap.features == test::kReferenceCapacity.features);
  CHECK(cap.depth == test::kReferenceCapacity.depth);
  CHECK(rt::validate(r, cap) == ModelError::Ok);
  rt::Capacity less = cap;
  --less.depth;
  CHECK(rt::validate(r, less) == ModelError::CapacityExceeded);
}

TEST_CASE("every table and limit has a name") {
  for (int t = 0; t <= static_cast<int>(Table::Features); ++t) {
    CHECK(std::string(rt::to_string(static_cast<Table>(t))) != "?");
  }
  for (int l = 0; l <= static_cast<int>(rt::Limit::Features); ++l) {
    CHECK(std::string(rt::to_string(static_cast<rt::Limit>(l))) != "?");
  }
}
