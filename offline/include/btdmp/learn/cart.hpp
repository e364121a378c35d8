// CART classification trees (Breiman et al.): Gini impurity, binary splits `x <= t` at midpoints
// between seen values, and minimal cost-complexity pruning (scikit-learn's ccp_alpha path).
// Deterministic: among equally good splits the lowest feature index, then the lowest threshold.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "btdmp/learn/dataset.hpp"

namespace btdmp::learn {

struct CartOptions {
  std::size_t max_depth = 0;          // 0 = grow until every leaf is pure (or cannot be split)
  std::size_t min_samples_leaf = 1;   // a split must leave at least this many rows on each side
  std::size_t min_samples_split = 2;  // a node with fewer rows is a leaf
};

struct CartNode {
  // Internal nodes: rows with x[feature] <= threshold go left, the others right.
  int feature = -1;  // -1 for a leaf
  double threshold = 0.0;
  int left = -1;
  int right = -1;
  std::vector<std::size_t> counts;  // rows per class (DecisionTree::classes order)
  std::size_t samples = 0;
  double impurity = 0.0;  // Gini impurity of the rows at this node
  std::size_t depth = 0;  // root = 0

  bool is_leaf() const { return feature < 0; }
};

struct DecisionTree {
  std::vector<std::string> features;  // the dataset's feature names
  std::vector<std::string> classes;   // sorted class labels
  std::vector<CartNode> nodes;        // depth-first (pre-order, left first); nodes[0] is the root

  // Class index of the majority at a node (ties: the lowest class index).
  std::size_t majority(std::size_t node) const;
  // The leaf a feature vector falls into, and its class.
  std::size_t leaf_of(const double* x) const;
  std::size_t predict_index(const double* x) const { return majority(leaf_of(x)); }
  const std::string& predict(const double* x) const { return classes[predict_index(x)]; }
  std::size_t leaf_count() const;
  std::size_t depth() const;  // edges on the longest root-leaf path
  std::size_t total_samples() const { return nodes.empty() ? 0 : nodes[0].samples; }
};

DecisionTree fit_cart(const Dataset& d, const CartOptions& options = {});

// One level of the minimal cost-complexity pruning path: the subtree that is optimal for every
// alpha in [alpha, next level's alpha). Level 0 is the full tree (alpha 0), the last level the
// root alone. As scikit-learn's cost_complexity_pruning_path, each step collapses the one internal
// node of least effective alpha (R(t) - R(T_t)) / (|leaves(T_t)| - 1), R = impurity weighted by
// the node's share of the rows; ties: the node first in pre-order.
struct PruningLevel {
  double alpha = 0.0;
  double impurity = 0.0;  // total weighted leaf impurity of the subtree
  DecisionTree tree;      // the subtree, renumbered
};
std::vector<PruningLevel> cost_complexity_path(const DecisionTree& tree);

// The subtree scikit-learn's ccp_alpha = alpha selects: the last level whose alpha <= alpha.
DecisionTree prune_tree(const DecisionTree& tree, double alpha);

// Gini impurity 1 - sum p_k^2 of class counts.
double gini(const std::vector<std::size_t>& counts);

}  // namespace btdmp::learn
