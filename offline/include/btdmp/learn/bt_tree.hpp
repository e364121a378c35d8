// The learner's behaviour tree: an owning tree of nodes named the way BehaviorTree.CPP names them.
// It is what model.json stores under "bt" and what codegen flattens into the runtime's
// breadth-first node table (btdmp::rt::Node).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace btdmp::learn {

enum class BtKind : std::uint8_t {
  Sequence,
  Fallback,
  Parallel,              // arg = success threshold M
  ReactiveSequence,
  ReactiveFallback,
  SequenceWithMemory,
  Inverter,
  RetryUntilSuccessful,  // arg = attempts
  Timeout,               // arg = milliseconds
  Condition,             // feature `feature` compared by `op` with `threshold`
  Action,                // plays the DMP chain of action `action` (an id in model.json "actions")
};

enum class CompareOp : std::uint8_t {
  IsTrue,   // boolean feature is true (> 0.5); "is false" is LessEq 0.5
  LessEq,   // feature <= threshold
  Greater,  // feature > threshold
};

struct BtNode {
  BtKind kind = BtKind::Sequence;
  std::string name;                 // optional label for people (XML name attribute)
  std::vector<BtNode> children;
  std::uint32_t arg = 0;            // Parallel M, Retry attempts, Timeout ms
  std::string feature;              // Condition
  CompareOp op = CompareOp::IsTrue; // Condition
  double threshold = 0.5;           // Condition (LessEq / Greater)
  std::string action;               // Action
};

// BehaviorTree.CPP v4 names ("Sequence", "Fallback", "ReactiveSequence", ...).
const char* to_string(BtKind kind);
// Throws std::invalid_argument naming the unknown kind.
BtKind bt_kind_from_string(const std::string& name);

std::size_t count_nodes(const BtNode& root);
std::size_t tree_depth(const BtNode& root);

void to_json(nlohmann::json& j, const BtNode& node);
void from_json(const nlohmann::json& j, BtNode& node);

}  // namespace btdmp::learn
