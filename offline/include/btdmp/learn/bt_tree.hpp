// The learner's behaviour tree: an owning tree of nodes named the way BehaviorTree.CPP names them.
// It is what model.json stores under "bt" and what codegen flattens into the runtime's
// breadth-first node table (btdmp::rt::Node).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "btdmp/rt/vocabulary.hpp"

namespace btdmp::learn {

// The runtime's vocabulary (btdmp/rt/vocabulary.hpp) is the learner's: one definition of the
// node kinds, compare ops, their names and their arity rules.
using BtKind = rt::NodeKind;
using rt::CompareOp;
using rt::to_string;  // BehaviorTree.CPP v4 names ("Sequence", "ReactiveSequence", "IsTrue", ...)

struct BtNode {
  BtKind kind = BtKind::Sequence;
  std::string name;  // optional label for people (XML name attribute)
  std::vector<BtNode> children;
  std::uint32_t arg = 0;             // Parallel M, Retry attempts, Timeout ms
  std::string feature;               // Condition
  CompareOp op = CompareOp::IsTrue;  // Condition
  double threshold = 0.5;            // Condition (LessEq / Greater)
  std::string action;                // Action
};

// The rule a node's argument breaks, for messages: "must be in 1..3", "must be at least 1".
std::string arg_rule_text(BtKind kind, std::size_t child_count);
// The compare ops' names for messages, from the vocabulary's table: "IsTrue, LessEq or Greater".
std::string compare_op_choices();
// Throws std::invalid_argument naming the unknown kind.
BtKind bt_kind_from_string(const std::string& name);

std::size_t count_nodes(const BtNode& root);
std::size_t tree_depth(const BtNode& root);

void to_json(nlohmann::json& j, const BtNode& node);
void from_json(const nlohmann::json& j, BtNode& node);

}  // namespace btdmp::learn
