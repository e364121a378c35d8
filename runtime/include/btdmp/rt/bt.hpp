// Behaviour-tree executor: a small interpreter over the constant node table of a Model.
// Semantics (BehaviorTree.CPP v4 vocabulary) are tabulated in docs/bt-semantics.md.
#pragma once

#include <cstdint>
#include <type_traits>

#include "btdmp/rt/model.hpp"
#include "btdmp/rt/trace.hpp"

namespace btdmp::rt {

// Mutable state of one node; the executor owns an array of these, one per node. A node ticked
// while not Running starts afresh, so Success/Failure mean "done" and need no reset to Idle.
struct NodeState {
  Status status = Status::Idle;
  std::uint8_t unused = 0;  // explicit and always 0, so that tick_memo() compares states bytewise
  // Sequence/Fallback: Running child to resume from. ReactiveSequence/ReactiveFallback: index of
  // the child that was Running last (halted when another child starts running). SequenceWithMemory:
  // child to resume from (the Running or failed child, or the one after a yield); survives
  // Failure and halts, cleared on Success and by reset(). Unused by the other kinds.
  std::uint16_t cursor = 0;
  // Parallel: successes | failures << 16 in this activation. RetryUntilSuccessful: failed
  // attempts. Timeout: now_ms when the activation started. Action: request_seq it was given.
  std::uint32_t counter = 0;
};

static_assert(sizeof(NodeState) == 8 && std::has_unique_object_representations_v<NodeState>,
              "NodeState must have no padding: tick_memo() compares it bytewise");

inline constexpr std::uint16_t kNoAction = 0xFFFF;

// The single motion slot that Action leaves share (one arm, one motion at a time). The tree
// writes the owner fields and the event counts; the motion layer (slot.hpp: slot_poll(),
// slot_finish()) writes the rest. Protocol: docs/bt-semantics.md, "The motion slot".
//
// The owner is committed at the end of each tick: the latest Action started in that tick and
// still Running when the tick ends takes the slot; an Action started and halted within the tick
// never owns it, so it cannot take the slot from a live owner. The Action it replaced fails on
// its next tick. Releasing sets requested and node to kNoAction together.
struct ActionSlot {
  std::uint16_t requested = kNoAction;  // owner's action index, kNoAction = none (hold)
  std::uint16_t node = kNoAction;       // owner's Action node, kNoAction whenever requested is
  std::uint16_t request_seq = 0;        // owner's request number; each later owner gets a later one
  // Events since the motion layer last called slot_poll() (which clears them), so that a
  // request started and halted within one tick still reaches the motion layer.
  std::uint16_t started = 0;  // Action activations started (fresh requests)
  std::uint16_t halted = 0;   // Running Actions halted
  // Motion layer side.
  std::uint16_t active_seq = 0;    // request_seq of the motion started last
  Status progress = Status::Idle;  // Running while active_seq plays; then Success/Failure
  bool playing = false;            // a motion started by slot_poll() has not been stopped yet
};

struct TickContext {
  const real* features;  // Model::feature_count values
  std::uint32_t now_ms;  // monotonic time for Timeout
  std::uint32_t cycle;   // stamped on trace events
  ActionSlot* slot;
  TraceLog* trace;  // may be null
};

// Ticks the tree once from the root, commits the slot owner (the latest request of this tick
// still Running) and returns the root's status. `states` holds model.node_count entries.
// Bounded work: every node is ticked at most once per tick; the commit scans the node table once
// only when several requests were made in the tick and the latest was halted again.
// Preconditions: validate(model, ...) returned Ok; reset() was called once before the first tick;
// ctx.features holds model.feature_count values. A null ctx.slot makes every Action fail.
// When ctx.trace is set, every status change is pushed as a NodeStatus event, children before
// their parent (completion order).
Status tick(const Model& model, NodeState* states, const TickContext& ctx);

// What tick_memo() remembers of the last tick: the states it started from, the inputs it read,
// whether it was a fixed point (it left the node states and the slot as it found them) and how
// many trace events it pushed. The caller owns the storage (TickMemoStorage<N> below,
// N >= model.node_count).
struct TickMemo {
  NodeState* before = nullptr;      // capacity entries
  std::uint16_t capacity = 0;       // a larger tree is ticked plainly, never skipped
  std::uint32_t event_count = 0;    // events the last tick pushed: a skip repeats them if any
  const TraceLog* trace = nullptr;  // the trace the last tick pushed to (a skip needs the same)
  bool fixed_point = false;         // the last tick changed nothing; inputs below are what it read
  // The last tick ticked a Timeout, so now_ms is an input. A tick that ticked none did not read
  // now_ms, and the same states and other inputs take the same path again: now_ms is no input.
  bool reads_time = false;
  Status root = Status::Idle;  // what the last tick returned
  std::uint32_t skipped = 0;   // ticks skipped so far (diagnostics)
  std::uint32_t now_ms = 0;
  std::uint16_t requested = 0, request_seq = 0, active_seq = 0;
  Status progress = Status::Idle;
  real features[kMaxFeatures] = {};
};

template <std::uint16_t N>
struct TickMemoStorage {
  NodeState before[N > 0 ? N : 1] = {};
  TickMemo memo{before, N};
  constexpr TickMemoStorage() = default;
  TickMemoStorage(const TickMemoStorage&) = delete;
  TickMemoStorage& operator=(const TickMemoStorage&) = delete;
};

// tick() that skips the work when it cannot change anything: the last tick was a fixed point,
// it started from the node states there are now, and the inputs it reads are unchanged
// (features, slot requested/request_seq/active_seq/progress, now_ms if the last tick reached a
// Timeout, and the trace it pushes to). tick() is a function of exactly those, so a skipped tick
// returns what tick() would and leaves the same states and slot. Its trace events would be those of
// the last tick that ran, stamped with ctx.cycle: it records them as one TickRepeat (trace.hpp),
// extended over a run of skipped ticks, so the log keeps the changes rather than the same
// events every tick. Costs a copy and compare of the node states on a tick that is not skipped. Any
// outside change (halt(), reset(), the motion layer) is seen by the comparisons; no invalidation is
// needed.
Status tick_memo(const Model& model, NodeState* states, const TickContext& ctx, TickMemo& memo);

// Forgets the last tick, so that the next tick_memo() ticks (init: no stale memo across models).
void forget(TickMemo& memo);

// Halts every node: all statuses to Idle (one NodeStatus event per change, node order), and
// slot->requested = slot->node = kNoAction. SequenceWithMemory keeps its cursor, as in
// BehaviorTree.CPP v4.
void halt(const Model& model, NodeState* states, const TickContext& ctx);

// Sets every node to Idle and clears all cursors and counters (init). Emits no trace.
void reset(const Model& model, NodeState* states);

}  // namespace btdmp::rt
