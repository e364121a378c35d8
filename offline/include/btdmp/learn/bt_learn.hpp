// Dataset D -> behaviour tree, the whole BT stage (paper Sec. 3.4, RE:BT-Espresso made exact):
// CART -> cost-complexity pruning path -> per level: equations, minimisation, BT -> pick the
// most-pruned level whose BT still selects the same class as the unpruned tree on every row
// of D. docs/bt-learning.md walks through it.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "btdmp/learn/bt_build.hpp"
#include "btdmp/learn/bt_tree.hpp"
#include "btdmp/learn/cart.hpp"
#include "btdmp/learn/dataset.hpp"

namespace btdmp::learn {

struct BtLearnOptions {
  CartOptions cart;
  BtBuildOptions build;
  bool prune = true;  // false: the BT of the unpruned tree, no path
};

// One level of the cost-complexity path and the BT built from it.
struct PruneLevelReport {
  std::size_t level = 0;
  double alpha = 0.0;
  std::size_t leaves = 0;
  std::size_t depth = 0;
  // Nodes of the level's BT, built with the greedy branch order (the selected level: with the
  // configured order search, as returned). None when no BT exists (the goal everywhere).
  std::optional<std::size_t> bt_nodes;
  double agreement = 0.0;  // share of D's rows where this level's BT selects what the
                           // unpruned tree predicts
  bool selected = false;
};

struct EquationReport {
  std::string label;
  std::string tree;       // the tree's paths, as an SOP
  std::string minimized;  // minimised on its own
  std::size_t tree_literals = 0;
  std::size_t minimized_literals = 0;
  std::size_t primes = 0;
  bool exact = false;  // the cover is a proven minimum
};

struct BtLearnReport {
  std::size_t rows = 0;
  std::vector<std::string> features;
  std::vector<std::string> classes;
  std::string goal_label;
  std::vector<Conflict> conflicts;  // resolved by majority
  std::size_t tree_nodes = 0;       // unpruned decision tree
  std::size_t tree_leaves = 0;
  std::size_t tree_depth = 0;
  std::vector<PruneLevelReport> levels;
  std::size_t selected_level = 0;
  std::vector<EquationReport> equations;  // of the selected level, per class
  std::vector<std::string> branches;      // root children's conditions, in order (goal first)
  Verification verification;              // of the selected BT
  std::size_t bt_nodes = 0;
  std::size_t bt_depth = 0;
  double accuracy = 0.0;  // against D's labels (below 1 only where conflicts were resolved)
  double seconds = 0.0;   // wall time of learn_bt
};

void to_json(nlohmann::json& j, const BtLearnReport& r);

struct BtLearnResult {
  BtNode tree;
  BtLearnReport report;
  DecisionTree decision_tree;  // the selected (pruned) level
};

// Learns the behaviour tree of D. Throws DatasetError for unusable input (see validate()),
// std::runtime_error when the learned tree would never act, std::logic_error when an internal
// check fails.
BtLearnResult learn_bt(const Dataset& d, const BtLearnOptions& options = {});

}  // namespace btdmp::learn
