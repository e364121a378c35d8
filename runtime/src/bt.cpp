// Behaviour-tree executor: a tight recursive interpreter over the constant node table.
//
// One rule keeps the per-node state small: a node ticked while its status is not Running starts
// afresh (re-initialises its cursor/counter). Completed statuses (Success/Failure) therefore need
// no reset to Idle for correctness; composites still reset their children on completion, as
// BehaviorTree.CPP does, so that the trace shows the same life cycle. docs/bt-semantics.md has the
// semantics table per node kind and the motion-slot protocol.
#include "btdmp/rt/bt.hpp"

#include <cstring>

namespace btdmp::rt {
namespace {

constexpr Status opposite(Status s) {
  return s == Status::Success ? Status::Failure : Status::Success;
}

class Executor {
 public:
  Executor(const Model& model, NodeState* states, const TickContext& ctx)
      : nodes_(model.nodes),
        conditions_(model.conditions),
        features_(ctx.features),
        states_(states),
        ctx_(ctx),
        trace_(ctx.trace != nullptr && ctx.trace->capacity > 0 ? ctx.trace : nullptr),
        cycle_(ctx.cycle) {}

  // Leaves, the bulk of a tree, are evaluated inline in their parent's loop; only composites
  // and decorators pay for a call (and its register saves).
  [[gnu::always_inline]] Status tick(std::uint32_t id) {
    const Node& n = nodes_[id];
    Status s = Status::Failure;
    if (n.kind == NodeKind::Condition) {
      s = condition(n);
    } else if (n.kind == NodeKind::Action) {
      s = action(id, n, states_[id]);
    } else {
      return tick_inner(id, n.kind);
    }
    set(id, s);
    return s;
  }

  // Running -> Idle, recursively: children first, then the node itself. An Action gives the
  // motion slot back if it owns it, or withdraws its request if it made it in this tick.
  // Out of line: the recursion of reset_range(), which is inlined into its callers.
  [[gnu::noinline]] void halt_node(std::uint32_t id) {
    const Node& n = nodes_[id];
    if (n.kind == NodeKind::Action) {
      halt_action(id);
    } else {
      reset_range(n.first_child, n.first_child + n.child_count);
    }
    set(id, Status::Idle);
  }

  // Every node to Idle without recursion (the table is flat); used by the public halt().
  void halt_all(std::uint32_t node_count) {
    for (std::uint32_t id = 0; id < node_count; ++id) {
      if (nodes_[id].kind == NodeKind::Action && states_[id].status == Status::Running) {
        halt_action(id);
      }
      set(id, Status::Idle);
    }
    if (ctx_.slot != nullptr) {
      release_slot();
    }
  }

  // tick(0) without a second inline copy of the leaf paths (a leaf root is rare).
  Status tick_root() { return tick_inner(0, nodes_[0].kind); }

  bool read_time() const { return read_time_; }

  // End of the tick: the latest request made in it that is still live becomes the owner.
  void commit_slot(std::uint32_t node_count) {
    if (fresh_ == 0) {
      return;
    }
    std::uint32_t winner = pending_;
    if (winner == kNoAction && fresh_ > 1) {
      winner = latest_live_request(node_count);
    }
    if (winner != kNoAction) {
      ActionSlot& slot = *ctx_.slot;
      slot.requested = static_cast<std::uint16_t>(nodes_[winner].arg);
      slot.node = static_cast<std::uint16_t>(winner);
      slot.request_seq = static_cast<std::uint16_t>(states_[winner].counter);
    }
  }

 private:
  // Composites and decorators: one entry per NodeKind (validate() bounds the kind), each a
  // small function, so each recursion level saves only the registers its own kind needs and the
  // parent reaches it with one indirect call.
  using Handler = Status (*)(Executor&, std::uint32_t);
  static Status sequence(Executor& e, std::uint32_t id) { return e.ordered(id, Status::Failure); }
  static Status fallback(Executor& e, std::uint32_t id) { return e.ordered(id, Status::Success); }
  static Status reactive_sequence(Executor& e, std::uint32_t id) {
    return e.reactive(id, Status::Failure);
  }
  static Status reactive_fallback(Executor& e, std::uint32_t id) {
    return e.reactive(id, Status::Success);
  }
  static Status parallel_of(Executor& e, std::uint32_t id) { return e.parallel(id); }
  static Status memory_sequence(Executor& e, std::uint32_t id) {
    return e.sequence_with_memory(id);
  }
  static Status inverter_of(Executor& e, std::uint32_t id) { return e.inverter(id); }
  static Status retry_of(Executor& e, std::uint32_t id) { return e.retry(id); }
  static Status timeout_of(Executor& e, std::uint32_t id) { return e.timeout(id); }
  // A leaf reached through the table: only the root (tick() handles the others inline).
  [[gnu::noinline]] static Status leaf(Executor& e, std::uint32_t id) { return e.tick(id); }
  static constexpr Handler kHandlers[kNodeKindCount] = {sequence,
                                                        fallback,
                                                        parallel_of,
                                                        reactive_sequence,
                                                        reactive_fallback,
                                                        memory_sequence,
                                                        inverter_of,
                                                        retry_of,
                                                        timeout_of,
                                                        leaf,
                                                        leaf};
  static_assert(static_cast<int>(NodeKind::Sequence) == 0 &&
                    static_cast<int>(NodeKind::Fallback) == 1 &&
                    static_cast<int>(NodeKind::Parallel) == 2 &&
                    static_cast<int>(NodeKind::ReactiveSequence) == 3 &&
                    static_cast<int>(NodeKind::ReactiveFallback) == 4 &&
                    static_cast<int>(NodeKind::SequenceWithMemory) == 5 &&
                    static_cast<int>(NodeKind::Inverter) == 6 &&
                    static_cast<int>(NodeKind::RetryUntilSuccessful) == 7 &&
                    static_cast<int>(NodeKind::Timeout) == 8 &&
                    static_cast<int>(NodeKind::Condition) == 9 &&
                    static_cast<int>(NodeKind::Action) == 10 && kNodeKindCount == 11,
                "kHandlers follows NodeKind's order, one entry per kind");

  Status tick_inner(std::uint32_t id, NodeKind kind) {
    return kHandlers[static_cast<std::uint8_t>(kind)](*this, id);
  }

  // Stores the status a tick produced and returns it.
  Status done(std::uint32_t id, Status s) {
    set(id, s);
    return s;
  }

  void set(std::uint32_t id, Status s) {
    if (states_[id].status != s) change(id, s);
  }

  // set() for a status known to differ.
  void change(std::uint32_t id, Status s) {
    states_[id].status = s;
    if (trace_ != nullptr) {
      trace_->append({cycle_, TraceKind::NodeStatus, static_cast<std::uint8_t>(s),
                      static_cast<std::uint16_t>(id)});
    }
  }

  // BehaviorTree.CPP's resetChildren(): halt Running children, set completed ones to Idle.
  // Inlined: a call and its register saves cost more than the loop over a few leaves.
  [[gnu::always_inline]] void reset_range(std::uint32_t begin, std::uint32_t end) {
    for (std::uint32_t c = begin; c < end; ++c) {
      const Status s = states_[c].status;
      if (s == Status::Running) {
        halt_node(c);
      } else if (s != Status::Idle) {
        change(c, Status::Idle);
      }
    }
  }
  void reset_children(const Node& n) { reset_range(n.first_child, n.first_child + n.child_count); }

  void release_slot() {
    ctx_.slot->requested = kNoAction;
    ctx_.slot->node = kNoAction;
  }

  // A Running Action halted: withdraw this tick's pending request, or release the slot if this
  // Action owns it; a request that lost the slot to a newer one leaves it alone.
  void halt_action(std::uint32_t id) {
    ActionSlot* slot = ctx_.slot;
    if (slot == nullptr) {
      return;
    }
    ++slot->halted;
    if (pending_ == id) {
      pending_ = kNoAction;
    } else if (slot->request_seq == states_[id].counter && slot->requested != kNoAction) {
      release_slot();
    }
  }

  // Rare path (a Parallel started several Actions in one tick and the latest was halted again):
  // the Running Action with the latest request of this tick, or kNoAction.
  [[gnu::noinline]] std::uint32_t latest_live_request(std::uint32_t node_count) const {
    const std::uint16_t base = ctx_.slot->request_seq;  // not written before the commit
    std::uint32_t best = kNoAction;
    std::uint32_t best_rank = 0;
    for (std::uint32_t id = 0; id < node_count; ++id) {
      if (nodes_[id].kind != NodeKind::Action || states_[id].status != Status::Running) {
        continue;
      }
      const auto rank = static_cast<std::uint16_t>(states_[id].counter - base);
      if (rank >= 1 && rank <= fresh_ && rank > best_rank) {
        best = id;
        best_rank = rank;
      }
    }
    return best;
  }

  // Sequence (stop = Failure) and Fallback (stop = Success): resume at the Running child; a child
  // returning `stop` ends the node with `stop`, all children done ends it with the opposite.
  [[gnu::noinline]] Status ordered(std::uint32_t id, Status stop) {
    const Node& n = nodes_[id];
    NodeState& st = states_[id];
    std::uint32_t k = st.status == Status::Running ? st.cursor : 0u;
    for (; k < n.child_count; ++k) {
      const Status s = tick(n.first_child + k);
      if (s == Status::Running) {
        st.cursor = static_cast<std::uint16_t>(k);
        return done(id, Status::Running);
      }
      if (s == stop) {
        // Children after k were not ticked in this activation: they are Idle already.
        reset_range(n.first_child, n.first_child + k + 1);
        return done(id, stop);
      }
    }
    reset_children(n);
    return done(id, opposite(stop));
  }

  // ReactiveSequence / ReactiveFallback: every tick restarts at child 0. At most one child is
  // Running, the one at `cursor`; when another child becomes Running, that one is halted. (A
  // stale cursor is harmless: the child it names is Running only within the same activation.)
  [[gnu::noinline]] Status reactive(std::uint32_t id, Status stop) {
    const Node& n = nodes_[id];
    NodeState& st = states_[id];
    for (std::uint32_t k = 0; k < n.child_count; ++k) {
      const Status s = tick(n.first_child + k);
      if (s == Status::Running) {
        if (st.cursor != k) {
          const std::uint32_t old = n.first_child + st.cursor;
          if (states_[old].status == Status::Running) {
            halt_node(old);
          }
        }
        st.cursor = static_cast<std::uint16_t>(k);
        return done(id, Status::Running);
      }
      if (s == stop) {
        reset_children(n);
        return done(id, stop);
      }
    }
    reset_children(n);
    return done(id, opposite(stop));
  }

  // Like Sequence, but the cursor survives a Failure (and a halt): the next activation resumes
  // at the child that failed; succeeded children are not ticked again. Cleared on Success only.
  // As BT.CPP 4.5+ (SequenceWithMemory in a factory-built tree): a child that succeeds from
  // not-Running while more children follow ends the tick with Running; the next child starts
  // on the next tick. The succeeded child keeps its Success until the node completes or halts.
  [[gnu::noinline]] Status sequence_with_memory(std::uint32_t id) {
    const Node& n = nodes_[id];
    NodeState& st = states_[id];
    for (std::uint32_t k = st.cursor; k < n.child_count; ++k) {
      const bool was_running = states_[n.first_child + k].status == Status::Running;
      const Status s = tick(n.first_child + k);
      if (s == Status::Running || s == Status::Failure) {
        st.cursor = static_cast<std::uint16_t>(k);
        if (s == Status::Failure) {
          reset_range(n.first_child + k, n.first_child + n.child_count);
        }
        return done(id, s);
      }
      if (!was_running && k + 1 < n.child_count) {
        st.cursor = static_cast<std::uint16_t>(k + 1);
        return done(id, Status::Running);
      }
    }
    st.cursor = 0;
    reset_children(n);
    return done(id, Status::Success);
  }

  // Parallel: every not-yet-completed child is ticked; completed children keep their status (and
  // are skipped) until the node completes. counter = successes | failures << 16.
  [[gnu::noinline]] Status parallel(std::uint32_t id) {
    const Node& n = nodes_[id];
    NodeState& st = states_[id];
    if (st.status != Status::Running) {
      st.counter = 0;
    }
    std::uint32_t successes = st.counter & 0xFFFFu;
    std::uint32_t failures = st.counter >> 16;
    const std::uint32_t needed = n.arg;
    const std::uint32_t tolerated = n.child_count - needed;  // failures > tolerated: hopeless
    for (std::uint32_t k = 0; k < n.child_count; ++k) {
      const std::uint32_t c = n.first_child + k;
      const Status prev = states_[c].status;
      if (prev == Status::Success || prev == Status::Failure) {
        continue;
      }
      const Status s = tick(c);
      if (s == Status::Running) {
        continue;
      }
      if (s == Status::Success) {
        ++successes;
      } else {
        ++failures;
      }
      if (successes >= needed || failures > tolerated) {
        reset_children(n);
        return done(id, successes >= needed ? Status::Success : Status::Failure);
      }
    }
    st.counter = successes | (failures << 16);
    return done(id, Status::Running);
  }

  [[gnu::noinline]] Status inverter(std::uint32_t id) {
    const Node& n = nodes_[id];
    const Status s = tick(n.first_child);
    if (s == Status::Running) {
      return done(id, s);
    }
    set(n.first_child, Status::Idle);
    return done(id, opposite(s));
  }

  // A failed attempt resets the child and returns Running: the next attempt is the next tick,
  // so that no node is ticked twice in one tick. counter = attempts that failed.
  [[gnu::noinline]] Status retry(std::uint32_t id) {
    const Node& n = nodes_[id];
    NodeState& st = states_[id];
    if (st.status != Status::Running) {
      st.counter = 0;
    }
    const Status s = tick(n.first_child);
    if (s == Status::Running) {
      return done(id, s);
    }
    set(n.first_child, Status::Idle);
    if (s == Status::Success) {
      return done(id, s);
    }
    ++st.counter;
    return done(id, st.counter >= n.arg ? Status::Failure : Status::Running);
  }

  // counter = now_ms when the activation started; arg = 0 means no deadline (as BT.CPP).
  // Unsigned subtraction keeps the comparison right across the 2^32 ms wrap-around.
  [[gnu::noinline]] Status timeout(std::uint32_t id) {
    const Node& n = nodes_[id];
    NodeState& st = states_[id];
    read_time_ = true;
    if (st.status != Status::Running) {
      st.counter = ctx_.now_ms;
    } else if (n.arg != 0 && ctx_.now_ms - st.counter >= n.arg) {
      if (states_[n.first_child].status == Status::Running) {
        halt_node(n.first_child);
      }
      return done(id, Status::Failure);
    }
    const Status s = tick(n.first_child);
    if (s != Status::Running) {
      set(n.first_child, Status::Idle);
    }
    return done(id, s);
  }

  Status condition(const Node& n) const {
    const ConditionSpec& c = conditions_[n.arg];
    return condition_holds(c.op, features_[c.feature], c.threshold) ? Status::Success
                                                                    : Status::Failure;
  }

  // The motion-slot protocol (docs/bt-semantics.md): counter = request_seq of this activation.
  // A fresh request is pending until commit_slot() at the end of the tick; the owner read here
  // is the one committed by the previous tick.
  Status action(std::uint32_t id, const Node& n, NodeState& st) {
    ActionSlot* slot = ctx_.slot;
    if (slot == nullptr) {
      return Status::Failure;
    }
    const auto a = static_cast<std::uint16_t>(n.arg);
    if (st.status != Status::Running) {
      ++fresh_;
      ++slot->started;
      // request_seq is the owner committed by the previous tick: only the commit writes it.
      st.counter = static_cast<std::uint16_t>(slot->request_seq + fresh_);
      pending_ = id;
      return Status::Running;
    }
    if (slot->requested != a || slot->request_seq != st.counter) {
      return Status::Failure;
    }
    if (slot->active_seq != st.counter) {
      return Status::Running;  // not started yet
    }
    const Status p = slot->progress;
    if (p != Status::Success && p != Status::Failure) {
      return Status::Running;
    }
    release_slot();
    return p;
  }

  const Node* nodes_;
  const ConditionSpec* conditions_;
  const real* features_;  // ctx.features: one load less per condition
  NodeState* states_;
  const TickContext& ctx_;
  TraceLog* trace_;  // ctx.trace, or null when it holds no events
  std::uint32_t cycle_;
  std::uint16_t fresh_ = 0;            // requests made in this tick: request_seq + 1 .. + fresh_
  std::uint32_t pending_ = kNoAction;  // Action node of the latest live request of this tick
  bool read_time_ = false;             // a Timeout was ticked: this tick read ctx.now_ms
};

// tick(); *read_time tells whether it read ctx.now_ms (ticked a Timeout).
[[gnu::always_inline]] inline Status tick_reading(const Model& model, NodeState* states,
                                                  const TickContext& ctx, bool* read_time) {
  Executor ex(model, states, ctx);
  const Status root = ex.tick_root();
  ex.commit_slot(model.node_count);
  *read_time = ex.read_time();
  return root;
}

}  // namespace

Status tick(const Model& model, NodeState* states, const TickContext& ctx) {
  bool read_time = false;
  return tick_reading(model, states, ctx, &read_time);
}

namespace {

// The inputs tick() reads are those the memo holds.
bool same_inputs(const Model& model, const TickContext& ctx, const TickMemo& m) {
  const ActionSlot* slot = ctx.slot;
  if (slot == nullptr || slot->requested != m.requested || slot->request_seq != m.request_seq ||
      slot->active_seq != m.active_seq || slot->progress != m.progress || ctx.trace != m.trace) {
    return false;
  }
  if (m.reads_time && ctx.now_ms != m.now_ms) {
    return false;
  }
  // Bitwise: a NaN equals itself here, and -0 differs from +0 (conditions read them alike).
  return std::memcmp(ctx.features, m.features, sizeof(real) * model.feature_count) == 0;
}

void remember_inputs(const Model& model, const TickContext& ctx, TickMemo& m) {
  m.requested = ctx.slot->requested;
  m.request_seq = ctx.slot->request_seq;
  m.active_seq = ctx.slot->active_seq;
  m.progress = ctx.slot->progress;
  m.now_ms = ctx.now_ms;
  m.trace = ctx.trace;
  std::memcpy(m.features, ctx.features, sizeof(real) * model.feature_count);
}

// The event pushed just before the newest `count` is a NodeStatus stamped `cycle`, or it may be
// (the tick's own events overwrote it). `size_before`: the log's size before those events.
bool status_before(const TraceLog& log, std::uint32_t count, std::uint32_t cycle,
                   std::uint16_t size_before) {
  if (size_before == 0) return false;  // nothing before them
  const std::uint16_t size = log.size();
  if (count >= size) return true;  // overwritten: cannot tell
  const TraceEvent& e = log.at(static_cast<std::uint16_t>(size - count - 1));
  return e.kind == TraceKind::NodeStatus && e.cycle == cycle;
}

bool same_owner_and_counts(const ActionSlot& a, const ActionSlot& b) {
  return a.requested == b.requested && a.node == b.node && a.request_seq == b.request_seq &&
         a.started == b.started && a.halted == b.halted;
}

}  // namespace

Status tick_memo(const Model& model, NodeState* states, const TickContext& ctx, TickMemo& memo) {
  const std::uint32_t n = model.node_count;
  if (n > memo.capacity || ctx.slot == nullptr || model.feature_count > kMaxFeatures) {
    memo.fixed_point = false;
    return tick(model, states, ctx);
  }
  const std::size_t bytes = sizeof(NodeState) * n;  // no padding (static_assert in bt.hpp)
  if (memo.fixed_point && same_inputs(model, ctx, memo) &&
      std::memcmp(states, memo.before, bytes) == 0) {
    ++memo.skipped;
    // The repeated tick's events, as one TickRepeat (extended while the run lasts).
    if (ctx.trace != nullptr && memo.event_count > 0) ctx.trace->push_repeat(ctx.cycle);
    return memo.root;
  }
  std::memcpy(memo.before, states, bytes);
  remember_inputs(model, ctx, memo);
  const ActionSlot slot_before = *ctx.slot;
  const std::uint16_t trace_size = ctx.trace != nullptr ? ctx.trace->size() : 0;
  const std::uint32_t trace_pushed = ctx.trace != nullptr ? ctx.trace->pushed : 0;

  memo.root = tick_reading(model, states, ctx, &memo.reads_time);

  memo.fixed_point =
      same_owner_and_counts(*ctx.slot, slot_before) && std::memcmp(states, memo.before, bytes) == 0;
  memo.event_count = 0;
  if (memo.fixed_point && ctx.trace != nullptr) {
    memo.event_count = ctx.trace->pushed - trace_pushed;
    // A TickRepeat names the repeated events by their cycle stamp, so a tick whose stamp
    // NodeStatus events before it already carry (another tick in the same cycle) is not repeated.
    memo.fixed_point = memo.event_count == 0 ||
                       !status_before(*ctx.trace, memo.event_count, ctx.cycle, trace_size);
  }
  return memo.root;
}

void forget(TickMemo& memo) {
  memo.fixed_point = false;
  memo.event_count = 0;
}

void halt(const Model& model, NodeState* states, const TickContext& ctx) {
  Executor(model, states, ctx).halt_all(model.node_count);
}

void reset(const Model& model, NodeState* states) {
  for (std::uint32_t id = 0; id < model.node_count; ++id) {
    states[id] = NodeState{};
  }
}

}  // namespace btdmp::rt
