// Decision tree -> behaviour tree (the construction step of RE:BT-Espresso, made exact).
//
//   ReactiveFallback                        root: the first child that does not fail wins
//   ├── goal check                          Condition / Sequence / Fallback of conditions true
//   │                                       where the tree predicts the goal label: Success
//   ├── ReactiveSequence(conditions, A1)    one branch per action class, in priority order
//   ├── ReactiveSequence(conditions, A2)
//   └── A3                                  the last branch needs no condition
//
// Branch k is only ticked when the goal check and branches 1..k-1 failed, so its condition is
// minimised with their regions as don't-cares: literals that earlier branches already imply
// drop out, and the last branch's condition is always true. Within a branch, literals common
// to several products are factored out (a Sequence around a Fallback). Branches are ordered to
// make the tree smallest: exactly (dynamic programming over the set of branches placed before)
// for up to BtBuildOptions::exact_order_max_classes classes, else greedily (next the smallest
// branch given those placed) up to greedy_order_max_classes, else in the preferred order. The
// preferred order, which also breaks ties: the class whose last row in D is later, i.e. nearer
// the end of a demonstration, first; then class order. Action branches are ReactiveSequences so
// their conditions are re-checked on every tick while the action runs.
//
// The result is checked against the tree on every row of D and on every cell of the threshold
// grid (random cells when the grid has more than 20 literals); a mismatch throws
// std::logic_error - a bug, never bad input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "btdmp/learn/bt_tree.hpp"
#include "btdmp/learn/cart.hpp"
#include "btdmp/learn/minimize.hpp"
#include "btdmp/learn/sop.hpp"

namespace btdmp::learn {

struct BtBuildOptions {
  MinimizeOptions minimize;
  // Nest consecutive branches that share a literal as Sequence(literal, Fallback(...)) when
  // that makes the tree smaller.
  bool factor_branches = true;
  // Order the action branches optimally (over all orders, by dynamic programming on the set of
  // branches placed before) up to this many classes; greedily beyond.
  std::size_t exact_order_max_classes = 8;
  // Up to this many, greedily (k^2 / 2 minimisations); beyond, the preferred order (see above).
  std::size_t greedy_order_max_classes = 24;
  std::size_t exhaustive_literals = 20;  // verify every grid cell up to this many literals
  std::size_t verify_samples = 4096;     // random cells beyond that
  std::uint64_t verify_seed = 0x5eed;
};

struct Verification {
  bool exhaustive = false;  // every grid cell was checked
  std::size_t points = 0;   // grid cells (or samples) checked
  std::size_t rows = 0;     // dataset rows checked
};

struct BuiltBt {
  BtNode tree;
  CubeSpace space;
  std::vector<Sop> equations;        // per class (DecisionTree::classes order): the tree's paths
  std::vector<Sop> minimized;        // per class: minimised on its own (equal to `equations`)
  std::vector<Sop> branches;         // per branch, root order (goal first): condition given earlier
  std::vector<MinimizeStats> stats;  // per class, of `minimized`
  Verification verification;
};

// Throws std::runtime_error when the tree predicts the goal label everywhere (no action to
// take), std::logic_error when a check fails.
BuiltBt build_bt(const DecisionTree& dt, const Dataset& d, const BtBuildOptions& options = {});

// A Condition node for a literal: `f > 0.5` on a binary feature is IsTrue, `f <= 0.5` LessEq.
BtNode condition_node(const CubeSpace& space, const Literal& l);

// The nodes whose conjunction equals the OR of `terms` (none when a term is empty: true),
// with common literals factored out.
std::vector<BtNode> condition_nodes(const CubeSpace& space, const std::vector<Term>& terms);

// Checks: each `minimized[c]` holds exactly where dt predicts class c; the tree selects the
// tree's class; on every row of d and on the grid. Throw std::logic_error naming the state.
Verification verify_equations(const std::vector<Sop>& minimized, const DecisionTree& dt,
                              const Dataset& d, const CubeSpace& space,
                              const BtBuildOptions& options = {});
Verification verify_bt(const BtNode& tree, const DecisionTree& dt, const Dataset& d,
                       const CubeSpace& space, const BtBuildOptions& options = {});

}  // namespace btdmp::learn
