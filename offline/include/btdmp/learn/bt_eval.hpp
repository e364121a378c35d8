// What a behaviour tree does in one static state: tick it once from the root with the feature
// vector fixed, and see which action it runs. This is the runtime's semantics (Colledanchise &
// Ögren, BehaviorTree.CPP v4) reduced to a single tick from a fresh tree:
//   Condition  Success when the comparison holds, else Failure
//   Action     Running (it starts playing); the first Action ticked is the selected one
//   Sequence (all variants)  children in order: the first Failure or Running is the result;
//              Success when every child succeeds
//   Fallback (all variants)  children in order: the first Success or Running is the result;
//              Failure when every child fails
//   Parallel(M of N)  ticks every child: Success when >= M succeed, Failure when more than N - M
//              fail, Running otherwise; the selected action is the first one ticked
//   Inverter   swaps Success and Failure; RetryUntilSuccessful and Timeout pass the child's
//              result through (on a static state a retry sees the same result again)
// Success without an action means "nothing to do": the goal check held.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "btdmp/learn/bt_tree.hpp"
#include "btdmp/learn/dataset.hpp"

namespace btdmp::learn {

// The runtime's statuses (btdmp/rt/vocabulary.hpp); one tick from a fresh tree never gives Idle.
using rt::Status;

struct Selection {
  Status status = Status::Failure;
  std::string action;  // the Action that was started (Running), else empty
};

// A tree compiled against a feature order, for evaluating many states fast.
class BtEvaluator {
 public:
  // Throws std::invalid_argument when a Condition reads a feature not in `features`.
  BtEvaluator(const BtNode& root, const std::vector<std::string>& features);

  Selection evaluate(const double* x) const;
  // The label the tree assigns to a state: the started action; the goal label when the tree
  // succeeds without acting; empty when it fails.
  std::string label(const double* x, const std::string& goal_label) const;

 private:
  struct Flat {
    BtKind kind;
    CompareOp op;
    std::uint32_t arg;
    std::size_t feature;
    double threshold;
    std::size_t first_child;  // children are flat_[first_child .. first_child + child_count)
    std::size_t child_count;
    std::size_t action;  // index into actions_
  };
  std::size_t add(const BtNode& n, const std::vector<std::string>& features);
  Status tick(std::size_t i, const double* x, std::size_t& action) const;

  std::vector<Flat> flat_;
  std::vector<std::size_t> children_;  // child indices, contiguous per node
  std::vector<std::string> actions_;
};

struct DatasetScore {
  std::size_t rows = 0;
  std::size_t correct = 0;
  double accuracy = 0.0;
  std::size_t nodes = 0;
  std::vector<std::size_t> wrong_rows;
};

// Accuracy of the tree's labels (BtEvaluator::label with d.goal_label) against d's labels.
// Feature names are matched by name; the dataset may have extra features.
DatasetScore score_on_dataset(const BtNode& root, const Dataset& d);

}  // namespace btdmp::learn
