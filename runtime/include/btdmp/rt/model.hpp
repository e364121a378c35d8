// The model: constant, index-based tables that describe one learned policy (behaviour tree,
// conditions, action chains, DMPs). Generated code fills them; they are `const` so that they live
// in flash on the MCU. Nothing here owns memory: a Model only points at tables.
#pragma once

#include <cstdint>

#include "btdmp/rt/real.hpp"
#include "btdmp/rt/vocabulary.hpp"

namespace btdmp::rt {

struct DmpConstants;  // dmp.hpp

// One node of the tree. Nodes are stored breadth-first so that the children of a node are the
// contiguous range [first_child, first_child + child_count); node 0 is the root.
struct Node {
  NodeKind kind;
  std::uint16_t first_child;
  std::uint16_t child_count;
  std::uint32_t arg;
};

struct ConditionSpec {
  std::uint16_t feature;  // index into the controller's feature vector
  CompareOp op;
  real threshold;  // unused for IsTrue
};

// An Action plays a chain of DMPs in order: Model::action_dmps[first, first + count).
struct ActionSpec {
  std::uint16_t first;
  std::uint16_t count;
};

// One discrete DMP (docs/dmp.md): pos_dims position dimensions plus, when has_orientation, a
// unit-quaternion orientation on the log error to the goal, all driven by one phase.
// Offsets index Model::params:
//   goal_offset:   pos_dims goal positions, then (if has_orientation) qw, qx, qy, qz
//   basis_offset:  n_basis centres c_i (non-increasing, in (0, 1]), then n_basis widths h_i > 0
//   weight_offset: n_basis weights per position dimension, then 3 x n_basis orientation weights
struct DmpSpec {
  std::uint8_t pos_dims;
  bool has_orientation;
  std::uint16_t n_basis;
  real alpha;  // canonical system: tau ds/dt = -alpha s
  real k;      // spring constant K; damping D = 2 sqrt(K)
  real tau;    // temporal scaling (the demonstrated duration, s)
  std::uint32_t goal_offset;
  std::uint32_t basis_offset;
  std::uint32_t weight_offset;
};

struct Model {
  const Node* nodes;
  std::uint16_t node_count;
  const ConditionSpec* conditions;
  std::uint16_t condition_count;
  const ActionSpec* actions;
  std::uint16_t action_count;
  const std::uint16_t* action_dmps;
  std::uint16_t action_dmp_count;
  const DmpSpec* dmps;
  std::uint16_t dmp_count;
  const real* params;
  std::uint32_t param_count;
  std::uint16_t feature_count;  // length of the feature vector conditions read
  std::uint64_t hash;           // identifies the model the tables were generated from
  // Per feature (feature_count entries): how long a change of the feature must persist before
  // the tree sees it (debounce.hpp); null = no debounce. At most kMaxDebounceUs each.
  const std::uint32_t* debounce_us = nullptr;
  // Ineffective repeats of an Action tolerated before Fault::NoProgress (docs/controller.md);
  // 0 = no limit.
  std::uint16_t max_repeats = 0;
  // Optional: dmp_prepare()'s start constants of every DMP (dmp_count entries, entry d for
  // dmps[d]), generated ahead of time for one period at tau_scale 1 (docs/codegen.md), so that a
  // target without RAM for them still starts a DMP at the cost of its state-dependent part. init()
  // uses them when they are for its period and tau_scale; null = none.
  const DmpConstants* dmp_constants = nullptr;
};

// Longest debounce time a model may give a feature: 10 s, like Config::end_hold_us. Keeps the
// filter's 32-bit time accumulators far from overflow (at most kMaxDebounceUs + one period).
inline constexpr std::uint32_t kMaxDebounceUs = 10'000'000;

// The goal of DMP `dmp` (an index below model.dmp_count): pos_dims positions, then, with
// orientation, the goal quaternion w, x, y, z.
constexpr const real* dmp_goal(const Model& model, std::uint16_t dmp) {
  return model.params + model.dmps[dmp].goal_offset;
}

inline constexpr std::uint8_t kMaxPosDims = 8;     // position dimensions a commanded pose may carry
inline constexpr std::uint16_t kMaxFeatures = 64;  // condition features a controller reads

// What a controller's storage can hold; fixed at compile time (generated code emits the exact
// figures a model needs).
struct Capacity {
  std::uint16_t nodes;
  std::uint16_t basis;     // largest n_basis of any DMP
  std::uint8_t pos_dims;   // largest pos_dims of any DMP
  std::uint16_t features;  // largest feature vector
  std::uint16_t trace;     // trace ring-buffer events
  std::uint8_t depth;      // deepest node nesting (root = 1)
  // DMPs whose start constants Controller<C>::init() precomputes (docs/controller.md); with fewer
  // it uses the model's generated ones (Model::dmp_constants) when they are for its period, and
  // else computes them at each start (same results, a costlier start cycle).
  std::uint16_t dmps = 0;
};

enum class ModelError : std::uint8_t {
  Ok = 0,
  NullTable,             // a table pointer is null while its count is non-zero
  EmptyTree,             // no nodes
  CapacityExceeded,      // node count, depth, basis, dims or features beyond the Capacity
  ChildOutOfRange,       // a child range runs past the node table
  NotATree,              // a node is the child of none or of several, or precedes its parent
  BadArity,              // decorator without exactly one child, leaf with children, empty composite
  BadParallelThreshold,  // Parallel M = 0 or M > N (the ParallelM argument rule)
  UnknownCondition,      // Condition arg out of range
  UnknownAction,         // Action arg out of range
  UnknownDmp,            // action chain references a DMP id out of range, or is empty
  UnknownFeature,        // condition reads a feature beyond feature_count
  ParamOutOfRange,       // DMP table offsets run past params
  NonFiniteParam,        // NaN or Inf in a weight, centre, width, goal or constant
  BadDmpConstant,        // alpha, K, tau not > 0, n_basis == 0, or no dimension at all
  BadBasis,              // centres not non-increasing in (0,1], or a width <= 0
  NonUnitQuaternionGoal,  // |q_goal| differs from 1 by more than 1e-3
  MixedPoses,             // the DMPs do not all command the same pose (pos_dims, orientation)
  BadDebounce,            // a feature's debounce_us is above kMaxDebounceUs
  BadStartConstants,      // dmp_constants[d] is not for dmps[d], is not finite, or its basis
                          // window runs past n_basis
  // Added last so that the codes above keep their values.
  BadKind,       // a node's kind is not a NodeKind (found = child count)
  BadArgument,   // a node's arg breaks its kind's ArgRule other than ParallelM: Retry attempts 0,
                 // Timeout above kMaxTimeoutMs (found = the arg)
  BadCompareOp,  // a condition's op is not a CompareOp (found = the op's value)
};

// Where validate() found a problem.
enum class Table : std::uint8_t {
  None,
  Nodes,       // Model::nodes[index]
  Conditions,  // Model::conditions[index]
  Actions,     // Model::actions[index]
  Dmps,        // Model::dmps[index]
  Capacity,    // the model needs more than Capacity::`limit`
  Features,    // Model::debounce_us[index] (the feature of that index)
};

// The capacity a CapacityExceeded error ran out of.
enum class Limit : std::uint8_t { None, Nodes, Depth, Basis, PosDims, Features };

// validate()'s answer: the first rule broken, where, and the figures involved.
struct ModelCheck {
  ModelError error = ModelError::Ok;
  Table table = Table::None;
  std::uint32_t index = 0;    // entry of `table` that broke the rule
  Limit limit = Limit::None;  // CapacityExceeded: which capacity
  std::uint32_t allowed = 0;  // CapacityExceeded: the capacity (or the bound that was broken)
  // CapacityExceeded: what the model needs; otherwise the offending value: a node's child count
  // (BadKind, BadArity) or arg (BadArgument, BadParallelThreshold, UnknownCondition, UnknownAction,
  // UnknownFeature: the condition index), a condition's op (BadCompareOp), a debounce time.
  std::uint32_t found = 0;

  constexpr bool ok() const { return error == ModelError::Ok; }
  friend constexpr bool operator==(const ModelCheck& check, ModelError e) {
    return check.error == e;
  }
};

// Checks every invariant the executor relies on, so that the cycle itself never needs to.
ModelCheck validate(const Model& model, const Capacity& capacity);

// Checks only what tick() relies on, for a tree ticked on its own (host tools, tests): the node
// table, the conditions and the features they read, the node/depth/feature capacity. The action,
// DMP and parameter tables are not read and may be empty; an Action's arg goes to the motion slot
// unchecked, so a host can tick a tree without inventing any motion.
ModelCheck validate_tree(const Model& model, const Capacity& capacity);

// The smallest Capacity that holds `model` (trace = 0): for host tools that size storage from the
// model they load (see Storage in controller.hpp) instead of a compile-time maximum.
Capacity required_capacity(const Model& model);

// Short, stable, static descriptions ("child index out of range", "nodes", ...).
const char* to_string(ModelError error);
const char* to_string(Table table);
const char* to_string(Limit limit);

}  // namespace btdmp::rt
