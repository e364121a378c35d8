// CART: Gini, split choice, stopping rules and the cost-complexity pruning path, against values
// worked out by hand (the arithmetic is in the comments).
#include <catch2/catch.hpp>

#include "btdmp/learn/cart.hpp"
#include "support_datasets.hpp"

using namespace btdmp::learn;

namespace {

Dataset one_feature(const std::vector<double>& x, const std::vector<std::string>& labels) {
  Dataset d;
  d.features = {"x"};
  for (std::size_t i = 0; i < x.size(); ++i) {
    d.add_row({x[i]}, labels[i]);
  }
  return d;
}

using btdmp::learn::test::nine_rows;  // the 9-row example, shared with the pruning tests

}  // namespace

TEST_CASE("Gini impurity", "[cart]") {
  CHECK(gini({2, 2}) == Approx(0.5));
  CHECK(gini({3, 1}) == Approx(1.0 - (9.0 + 1.0) / 16.0));  // 0.375
  CHECK(gini({5, 0}) == 0.0);
  CHECK(gini({1, 1, 1}) == Approx(2.0 / 3.0));
  CHECK(gini({}) == 0.0);
}

TEST_CASE("numeric splits sit at the midpoint between seen values", "[cart]") {
  const DecisionTree t = fit_cart(one_feature({1, 2, 4, 8}, {"A", "A", "B", "B"}));
  REQUIRE(t.nodes.size() == 3);
  CHECK(t.nodes[0].feature == 0);
  CHECK(t.nodes[0].threshold == 3.0);
  CHECK(t.classes == std::vector<std::string>{"A", "B"});
  const double lo = 2.9;
  const double hi = 3.1;
  CHECK(t.predict(&lo) == "A");
  CHECK(t.predict(&hi) == "B");
  CHECK(t.leaf_count() == 2);
  CHECK(t.depth() == 1);
}

TEST_CASE("the split of least weighted Gini wins, ties go to the lower feature", "[cart]") {
  Dataset d;
  d.features = {"noisy", "clean", "clean2"};
  // noisy: left {A, A, B} right {B}: 3 * 4/9 = 1.33; clean and clean2 separate perfectly (0).
  d.add_row({0, 0, 0}, "A");
  d.add_row({0, 0, 0}, "A");
  d.add_row({0, 1, 1}, "B");
  d.add_row({1, 1, 1}, "B");
  const DecisionTree t = fit_cart(d);
  CHECK(t.nodes[0].feature == 1);
  CHECK(t.nodes[0].threshold == 0.5);
  CHECK(t.leaf_count() == 2);
}

TEST_CASE("growth stops at pure leaves, max_depth and min_samples_leaf", "[cart]") {
  // x = 1..6 labelled A A B B C C. Root candidates (weighted Gini): 1.5 -> 3.2, 2.5 -> 2,
  // 3.5 -> 2.67, 4.5 -> 2, 5.5 -> 3.2: 2.5 wins the tie with 4.5; then 4.5 splits B from C.
  const Dataset d = one_feature({1, 2, 3, 4, 5, 6}, {"A", "A", "B", "B", "C", "C"});
  const DecisionTree full = fit_cart(d);
  REQUIRE(full.nodes.size() == 5);
  CHECK(full.nodes[0].threshold == 2.5);
  CHECK(full.nodes[2].threshold == 4.5);
  CHECK(full.depth() == 2);

  CartOptions shallow;
  shallow.max_depth = 1;
  const DecisionTree one = fit_cart(d, shallow);
  CHECK(one.leaf_count() == 2);
  CHECK(one.nodes[2].counts == std::vector<std::size_t>{0, 2, 2});
  CHECK(one.majority(2) == 1);  // B and C tie: the lower class index

  // x = 1..5 labelled A B B B B: pure split at 1.5 leaves 1 row on the left. With at least 2
  // rows per leaf: 2.5 -> {A,B} (1.0) + {B,B,B} (0) beats 3.5 -> {A,B,B} (1.33) + {B,B} (0).
  const Dataset e = one_feature({1, 2, 3, 4, 5}, {"A", "B", "B", "B", "B"});
  CHECK(fit_cart(e).nodes[0].threshold == 1.5);
  CartOptions two;
  two.min_samples_leaf = 2;
  const DecisionTree t = fit_cart(e, two);
  REQUIRE(t.nodes.size() == 3);
  CHECK(t.nodes[0].threshold == 2.5);
  CHECK(t.nodes[1].is_leaf());  // 2 rows cannot be split into two leaves of 2
  CHECK(t.nodes[1].counts == std::vector<std::size_t>{1, 1});
}

TEST_CASE("rows with identical features stay in one impure leaf", "[cart]") {
  const DecisionTree t = fit_cart(one_feature({1, 1, 1}, {"B", "A", "B"}));
  REQUIRE(t.nodes.size() == 1);
  CHECK(t.nodes[0].counts == std::vector<std::size_t>{1, 2});
  CHECK(t.classes[t.majority(0)] == "B");
}

TEST_CASE("cost-complexity pruning path, as scikit-learn's", "[cart][prune]") {
  // Root A5 B4 (Gini 40/81) splits on a: left A4 (pure), right A1 B4 (Gini 8/25) splits on b:
  // B2 (pure) and A1 B2 (Gini 4/9, identical rows). Pre-order: 0 root, 1 A4, 2 node b, 3 B2, 4.
  // R(t) = Gini * n_t / 9:  R0 = 40/81, R2 = 8/45, R4 = 4/27.
  // alpha(2) = R2 - R4 = 4/135;  alpha(0) = (R0 - R4) / 2 = 14/81  ->  node 2 goes first.
  // Then alpha(0) = R0 - R2 = 128/405.
  const DecisionTree t = fit_cart(nine_rows());
  REQUIRE(t.nodes.size() == 5);
  CHECK(t.nodes[0].feature == 0);
  CHECK(t.nodes[2].feature == 1);
  const std::vector<PruningLevel> path = cost_complexity_path(t);
  REQUIRE(path.size() == 3);
  CHECK(path[0].alpha == 0.0);
  CHECK(path[1].alpha == Approx(4.0 / 135.0));
  CHECK(path[2].alpha == Approx(128.0 / 405.0));
  CHECK(path[0].impurity == Approx(4.0 / 27.0));
  CHECK(path[1].impurity == Approx(8.0 / 45.0));
  CHECK(path[2].impurity == Approx(40.0 / 81.0));
  CHECK(path[0].tree.leaf_count() == 3);
  CHECK(path[1].tree.leaf_count() == 2);
  CHECK(path[2].tree.leaf_count() == 1);
  // The collapsed node predicts its majority (B of A1 B4); the root alone predicts A (5 of 9).
  const double a1b1[2] = {1, 1};
  CHECK(path[1].tree.predict(a1b1) == "B");
  CHECK(path[2].tree.predict(a1b1) == "A");

  CHECK(prune_tree(t, 0.02).leaf_count() == 3);
  CHECK(prune_tree(t, 0.03).leaf_count() == 2);
  CHECK(prune_tree(t, 4.0 / 135.0).leaf_count() == 2);  // alpha itself prunes (<=)
  CHECK(prune_tree(t, 1.0).leaf_count() == 1);
}

TEST_CASE("a pure root has a one-level path", "[cart][prune]") {
  const DecisionTree t = fit_cart(one_feature({1, 2}, {"A", "A"}));
  REQUIRE(t.nodes.size() == 1);
  const auto path = cost_complexity_path(t);
  REQUIRE(path.size() == 1);
  CHECK(path[0].alpha == 0.0);
}
