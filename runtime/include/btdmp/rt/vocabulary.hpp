// The behaviour-tree vocabulary, defined once: node kinds, condition compare ops and statuses,
// their BehaviorTree.CPP v4 names, and the arity and argument rule of each kind. The runtime's
// validate(), the learner's tree, codegen and the XML importer and exporter all read it from here.
#pragma once

#include <cstdint>

namespace btdmp::rt {

enum class NodeKind : std::uint8_t {
  Sequence,
  Fallback,
  Parallel,  // arg = success threshold M (of child_count N)
  ReactiveSequence,
  ReactiveFallback,
  SequenceWithMemory,
  Inverter,              // exactly one child
  RetryUntilSuccessful,  // exactly one child, arg = attempts n
  Timeout,               // exactly one child, arg = milliseconds
  Condition,             // leaf, arg = index into Model::conditions
  Action,                // leaf, arg = index into Model::actions
};
inline constexpr std::uint8_t kNodeKindCount = 11;

enum class CompareOp : std::uint8_t {
  IsTrue,   // boolean feature: true when the feature value is > 0.5 ("is false" is LessEq 0.5)
  LessEq,   // numeric feature <= threshold
  Greater,  // numeric feature > threshold
};
inline constexpr std::uint8_t kCompareOpCount = 3;

// Whether a Condition comparing feature value v holds: the one definition of the compare ops,
// for the runtime's tick and the learner's evaluator alike. NaN compares false everywhere, so
// every condition on a NaN fails. The threshold by reference: an IsTrue does not load it.
template <class T>
constexpr bool condition_holds(CompareOp op, T v, const T& threshold) {
  switch (op) {
    case CompareOp::IsTrue:
      return v > T(0.5);
    case CompareOp::LessEq:
      return v <= threshold;
    case CompareOp::Greater:
      return v > threshold;
  }
  return false;
}

enum class Status : std::uint8_t { Idle, Running, Success, Failure };

// How many children a kind takes.
enum class Arity : std::uint8_t {
  Leaf,       // none
  One,        // exactly one (decorators)
  AtLeastOne  // one or more (composites)
};

// What a node's `arg` means for its kind, and the values it may take.
enum class ArgRule : std::uint8_t {
  Unused,          // arg ignored (must be 0 in generated tables)
  ParallelM,       // 1 <= M <= child count
  Attempts,        // >= 1
  Milliseconds,    // 0 (no deadline) up to kMaxTimeoutMs
  ConditionIndex,  // < Model::condition_count
  ActionIndex,     // < Model::action_count
};

// Longest Timeout a tree may hold: one hour (the tree's clock is microseconds in 32 bits).
inline constexpr std::uint32_t kMaxTimeoutMs = 3'600'000;

struct KindInfo {
  const char* name;  // BehaviorTree.CPP v4 node ID, e.g. "ReactiveSequence"
  Arity arity;
  ArgRule arg;
  const char* port;  // the BehaviorTree.CPP port that carries `arg` in XML, or null
};

inline constexpr KindInfo kKindInfo[kNodeKindCount] = {
    {"Sequence", Arity::AtLeastOne, ArgRule::Unused, nullptr},
    {"Fallback", Arity::AtLeastOne, ArgRule::Unused, nullptr},
    {"Parallel", Arity::AtLeastOne, ArgRule::ParallelM, "success_count"},
    {"ReactiveSequence", Arity::AtLeastOne, ArgRule::Unused, nullptr},
    {"ReactiveFallback", Arity::AtLeastOne, ArgRule::Unused, nullptr},
    {"SequenceWithMemory", Arity::AtLeastOne, ArgRule::Unused, nullptr},
    {"Inverter", Arity::One, ArgRule::Unused, nullptr},
    {"RetryUntilSuccessful", Arity::One, ArgRule::Attempts, "num_attempts"},
    {"Timeout", Arity::One, ArgRule::Milliseconds, "msec"},
    {"Condition", Arity::Leaf, ArgRule::ConditionIndex, nullptr},
    {"Action", Arity::Leaf, ArgRule::ActionIndex, nullptr},
};

inline constexpr const char* kCompareOpNames[kCompareOpCount] = {"IsTrue", "LessEq", "Greater"};

constexpr const KindInfo& info(NodeKind kind) {
  return kKindInfo[static_cast<std::uint8_t>(kind)];
}
constexpr Arity arity(NodeKind kind) {
  return info(kind).arity;
}
constexpr ArgRule arg_rule(NodeKind kind) {
  return info(kind).arg;
}
constexpr bool is_leaf(NodeKind kind) {
  return arity(kind) == Arity::Leaf;
}
constexpr bool is_decorator(NodeKind kind) {
  return arity(kind) == Arity::One;
}
constexpr bool is_composite(NodeKind kind) {
  return arity(kind) == Arity::AtLeastOne;
}
constexpr bool is_valid(NodeKind kind) {
  return static_cast<std::uint8_t>(kind) < kNodeKindCount;
}
constexpr bool is_valid(CompareOp op) {
  return static_cast<std::uint8_t>(op) < kCompareOpCount;
}

// Whether a child count suits the kind.
constexpr bool arity_ok(NodeKind kind, std::uint32_t child_count) {
  switch (arity(kind)) {
    case Arity::Leaf:
      return child_count == 0;
    case Arity::One:
      return child_count == 1;
    case Arity::AtLeastOne:
      return child_count >= 1;
  }
  return false;
}

// Whether `arg` suits the kind, for the rules that need only the node itself (the index rules
// need the model and are checked by validate()).
constexpr bool arg_ok(NodeKind kind, std::uint32_t arg, std::uint32_t child_count) {
  switch (arg_rule(kind)) {
    case ArgRule::ParallelM:
      return arg >= 1 && arg <= child_count;
    case ArgRule::Attempts:
      return arg >= 1;
    case ArgRule::Milliseconds:
      return arg <= kMaxTimeoutMs;
    case ArgRule::Unused:
    case ArgRule::ConditionIndex:
    case ArgRule::ActionIndex:
      return true;
  }
  return false;
}

// BehaviorTree.CPP v4 names; "?" for a value outside the enum.
constexpr const char* to_string(NodeKind kind) {
  return is_valid(kind) ? info(kind).name : "?";
}
constexpr const char* to_string(CompareOp op) {
  return is_valid(op) ? kCompareOpNames[static_cast<std::uint8_t>(op)] : "?";
}
constexpr const char* to_string(Status status) {
  switch (status) {
    case Status::Idle:
      return "IDLE";
    case Status::Running:
      return "RUNNING";
    case Status::Success:
      return "SUCCESS";
    case Status::Failure:
      return "FAILURE";
  }
  return "?";
}

constexpr bool same_name(const char* a, const char* b) {
  while (*a != '\0' && *a == *b) {
    ++a;
    ++b;
  }
  return *a == *b;
}

// Name -> enum, for importers; false when the name is none of the vocabulary's.
constexpr bool kind_from_name(const char* name, NodeKind& out) {
  for (std::uint8_t k = 0; k < kNodeKindCount; ++k) {
    if (same_name(kKindInfo[k].name, name)) {
      out = static_cast<NodeKind>(k);
      return true;
    }
  }
  return false;
}
constexpr bool op_from_name(const char* name, CompareOp& out) {
  for (std::uint8_t k = 0; k < kCompareOpCount; ++k) {
    if (same_name(kCompareOpNames[k], name)) {
      out = static_cast<CompareOp>(k);
      return true;
    }
  }
  return false;
}

}  // namespace btdmp::rt
