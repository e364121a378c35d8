// What a behaviour tree does in one static state: tick it once from the root with the feature
// vector fixed, and see which action it runs. This is rt::tick from a fresh tree (every node
// Idle), the runtime's semantics (docs/bt-semantics.md), in a form fast enough for the learner:
//   Condition  Success when the comparison holds, else Failure
//   Action     Running: it requests the motion slot and starts playing
//   Sequence, ReactiveSequence  children in order: the first Failure or Running is the result;
//              Success when every child succeeds
//   SequenceWithMemory  its first child's result, except that a Success with more children to
//              come yields the tick (Running; the next child starts on the next tick)
//   Fallback, ReactiveFallback  children in order: the first Success or Running is the result;
//              Failure when every child fails
//   Parallel(M of N)  children in order until decided: Success once M succeeded, Failure once
//              more than N - M failed (and the Actions its children started are halted);
//              Running when undecided after all N
//   Inverter   swaps Success and Failure; Timeout passes its child's result through (a fresh
//              tick is within any deadline); RetryUntilSuccessful(n) too, except that a failure
//              with attempts left is Running (the next attempt is the next tick's)
// The selected action is the one that holds the slot after the tick: the latest Action started
// and not halted again. Success without an action means "nothing to do": the goal check held.
// tests/codegen/test_bt_agreement.cpp checks it against rt::tick on random trees of every kind.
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
  // The Actions started in this tick and not halted again, in the order they started.
  using Requests = std::vector<std::size_t>;
  std::size_t add(const BtNode& n, const std::vector<std::string>& features);
  Status tick(std::size_t i, const double* x, Requests& live) const;
  Status parallel(const Flat& n, const std::size_t* kids, const double* x, Requests& live) const;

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
