// DT -> SOP -> minimised -> BT on small cases worked out by hand (the working is in the
// comments), the goal check, priority don't-cares, factoring, and the internal checks.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "btdmp/learn/bt_build.hpp"
#include "btdmp/learn/bt_learn.hpp"

using namespace btdmp::learn;
using nlohmann::json;

namespace {

json tree_json(const BtNode& n) {
  json j;
  to_json(j, n);
  return j;
}

const json kNotS0 = {
    {"kind", "Condition"}, {"feature", "S0"}, {"op", "LessEq"}, {"threshold", 0.5}};

json is_true(const char* f) {
  return {{"kind", "Condition"}, {"feature", f}, {"op", "IsTrue"}};
}
json greater(const char* f, double t) {
  return {{"kind", "Condition"}, {"feature", f}, {"op", "Greater"}, {"threshold", t}};
}
json action(const char* a) {
  return {{"kind", "Action"}, {"action", a}};
}
json node(const char* kind, json children) {
  return {{"kind", kind}, {"children", children}};
}

Dataset scoop_place() {
  Dataset d;
  d.features = {"S0", "S1"};
  d.add_row({1, 0}, "scoop");
  d.add_row({0, 0}, "place");
  d.add_row({0, 1}, "GOAL");
  return d;
}

}  // namespace

TEST_CASE("scoop / place / goal: equations, goal check first, priority drops a literal",
          "[bt_build]") {
  // Root: three classes of one row (Gini 2/3). S0 leaves {place, GOAL} + {scoop} (1.0), S1
  // {scoop, place} + {GOAL} (1.0): tie, S0 (feature 0) wins; then S1 splits place from GOAL.
  const Dataset d = scoop_place();
  const DecisionTree dt = fit_cart(d);
  const BuiltBt b = build_bt(dt, d);
  REQUIRE(dt.classes == std::vector<std::string>{"GOAL", "place", "scoop"});
  CHECK(b.space.to_string(b.equations[0]) == "!S0 & S1");
  CHECK(b.space.to_string(b.equations[1]) == "!S0 & !S1");
  CHECK(b.space.to_string(b.equations[2]) == "S0");
  CHECK(b.space.to_string(b.minimized[1]) == "!S0 & !S1");
  // Orders: place first (given GOAL: !S0 suffices, 3 nodes) then scoop (1 node), or scoop first
  // (given GOAL: S0, 3 nodes) then place (1): both 4 - the tie goes to place, demonstrated later.
  REQUIRE(b.branches.size() == 3);
  CHECK(b.space.to_string(b.branches[1]) == "!S0");
  CHECK(b.space.to_string(b.branches[2]) == "true");
  const json want = node("ReactiveFallback",
                         {node("Sequence", {kNotS0, is_true("S1")}),
                          node("ReactiveSequence", {kNotS0, action("place")}), action("scoop")});
  CHECK(tree_json(b.tree) == want);
  CHECK(b.verification.exhaustive);
  CHECK(b.verification.points == 4);
  CHECK(b.verification.rows == 3);
}

TEST_CASE("later branches drop literals implied by earlier ones", "[bt_build]") {
  // a -> A1, !a & b -> A2, !a & !b -> A3 over all four states. Alone, A2 = !a & b (4 nodes as a
  // branch); after A1's branch `a` it is just b (3 nodes); A3 comes last and needs nothing.
  Dataset d;
  d.features = {"a", "b"};
  d.add_row({0, 0}, "A3");
  d.add_row({1, 0}, "A1");
  d.add_row({0, 1}, "A2");
  d.add_row({1, 1}, "A1");
  const DecisionTree dt = fit_cart(d);
  const BuiltBt b = build_bt(dt, d);
  CHECK(b.space.to_string(b.minimized[1]) == "!a & b");
  const json want = node("ReactiveFallback",
                         {node("ReactiveSequence", {is_true("a"), action("A1")}),
                          node("ReactiveSequence", {is_true("b"), action("A2")}), action("A3")});
  CHECK(tree_json(b.tree) == want);
  CHECK(count_nodes(b.tree) == 8);
}

TEST_CASE("numeric thresholds: bands become single bounds under priority", "[bt_build]") {
  // x = 1..6 labelled A A B B C C: x <= 2.5 -> A, x <= 4.5 -> B, else C. C's path
  // x > 2.5 & x > 4.5 is just x > 4.5; B's band (2.5, 4.5] needs two bounds alone but only
  // x > 2.5 once C's branch is before it. C (demonstrated last) goes first.
  Dataset d;
  d.features = {"x"};
  const char* labels[] = {"A", "A", "B", "B", "C", "C"};
  for (int i = 0; i < 6; ++i) {
    d.add_row({i + 1.0}, labels[i]);
  }
  const DecisionTree dt = fit_cart(d);
  const BuiltBt b = build_bt(dt, d);
  CHECK(b.space.to_string(b.equations[2]) == "x > 2.5 & x > 4.5");
  CHECK(b.space.to_string(b.minimized[2]) == "x > 4.5");
  CHECK(b.space.to_string(b.minimized[1]) == "x > 2.5 & x <= 4.5");
  const json want = node("ReactiveFallback",
                         {node("ReactiveSequence", {greater("x", 4.5), action("C")}),
                          node("ReactiveSequence", {greater("x", 2.5), action("B")}), action("A")});
  CHECK(tree_json(b.tree) == want);
}

TEST_CASE("common literals are factored out of a condition", "[bt_build]") {
  const CubeSpace s({"a", "b", "c", "d"}, std::vector<std::vector<double>>(4, {0.5}),
                    std::vector<bool>(4, true));
  const Literal a{0, CompareOp::Greater, 0.5};
  const Literal b{1, CompareOp::Greater, 0.5};
  const Literal c{2, CompareOp::Greater, 0.5};
  const Literal d{3, CompareOp::Greater, 0.5};
  // ab + ac = a (b + c): Sequence(a, Fallback(b, c)), 4 nodes instead of 7.
  std::vector<BtNode> n = condition_nodes(s, {{a, b}, {a, c}});
  REQUIRE(n.size() == 2);
  CHECK(tree_json(n[0]) == is_true("a"));
  CHECK(tree_json(n[1]) == node("Fallback", {is_true("b"), is_true("c")}));
  // ab + ac + d: Fallback(Sequence(a, Fallback(b, c)), d) is 7 nodes, the flat form 8.
  n = condition_nodes(s, {{a, b}, {a, c}, {d}});
  REQUIRE(n.size() == 1);
  CHECK(tree_json(n[0]) ==
        node("Fallback",
             {node("Sequence", {is_true("a"), node("Fallback", {is_true("b"), is_true("c")})}),
              is_true("d")}));
  CHECK(condition_nodes(s, {{}}).empty());  // a true product: no condition at all
  CHECK_THROWS_AS(condition_nodes(s, {}), std::logic_error);
}

TEST_CASE("the checks throw on a tree or equation that disagrees with the DT", "[bt_build]") {
  const Dataset d = scoop_place();
  const DecisionTree dt = fit_cart(d);
  const BuiltBt b = build_bt(dt, d);
  BtNode wrong = b.tree;
  std::swap(wrong.children[1].children[1].action, wrong.children[2].action);
  CHECK_THROWS_WITH(
      verify_bt(wrong, dt, d, b.space),
      Catch::Contains("behaviour tree selects 'place' at row 0 {S0=1, S1=0}, where the "
                      "decision tree predicts 'scoop'"));
  std::vector<Sop> eq = b.minimized;
  eq[2].terms.clear();  // scoop never
  CHECK_THROWS_WITH(verify_equations(eq, dt, d, b.space),
                    Catch::Contains("minimised equation of 'scoop'"));
}

TEST_CASE("more than 20 literals: the grid is sampled, every row still checked", "[bt_build]") {
  Dataset d;
  d.features = {"x"};
  for (int i = 0; i < 30; ++i) {
    d.add_row({i * 0.5}, i % 2 == 0 ? "even" : "odd");
  }
  const BtLearnResult r = learn_bt(d);
  CHECK_FALSE(r.report.verification.exhaustive);
  CHECK(r.report.verification.points == 4096);
  CHECK(r.report.verification.rows == 30);
  CHECK(r.report.accuracy == 1.0);
}

TEST_CASE("a tree that predicts the goal everywhere cannot act: a clear error",
          "[bt_build][bad-input]") {
  Dataset d;
  d.features = {"a"};
  d.add_row({0}, "GOAL");
  d.add_row({0}, "GOAL");
  d.add_row({0}, "push");
  CHECK_THROWS_WITH(learn_bt(d), Catch::Contains("predicts the goal label 'GOAL' in every state"));
}

TEST_CASE("many classes: greedy order beyond 8, preferred order beyond 24", "[bt_build]") {
  // Every state of 7 booleans up to `classes` gets its own label: each branch needs its state.
  for (const int classes : {12, 100}) {
    Dataset d;
    d.features = {"a", "b", "c", "d", "e", "f", "g"};
    for (int s = 0; s < classes; ++s) {
      std::vector<double> x;
      x.reserve(7);
      for (int f = 0; f < 7; ++f) {
        x.push_back((s >> f) & 1);
      }
      std::string label = "s";
      label += std::to_string(s);
      d.add_row(x, label);
    }
    const BtLearnResult r = learn_bt(d);
    INFO(classes << " classes");
    CHECK(r.report.accuracy == 1.0);
    CHECK(r.tree.children.size() >= 2);
  }
}
