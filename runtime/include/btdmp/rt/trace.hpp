// Fixed-size ring buffer of runtime events (node status changes, action switches, faults) that host
// tools dump after a run. Writing never fails: when full, the oldest event is overwritten and
// `dropped()` counts it.
#pragma once

#include <cstdint>

namespace btdmp::rt {

enum class TraceKind : std::uint8_t {
  NodeStatus,    // id = node index, value = the Status it changed to
  ActionSwitch,  // id = action index now playing (0xFFFF = none), value = DMP index within chain
  Fault,         // id = 0, value = FaultCode
  // A run of ticks that tick_memo() skipped: each pushed, in effect, the NodeStatus events of the
  // last tick that ran (those stamped with its cycle), stamped with its own cycle. cycle = the
  // first skipped tick, id = how many (1..65535), value = cycles between them (0: one tick, or
  // more than 255). docs/bt-semantics.md says how to expand it back into those events.
  TickRepeat,
};

constexpr const char* to_string(TraceKind kind) {
  switch (kind) {
    case TraceKind::NodeStatus:
      return "node-status";
    case TraceKind::ActionSwitch:
      return "action-switch";
    case TraceKind::Fault:
      return "fault";
    case TraceKind::TickRepeat:
      return "tick-repeat";
  }
  return "?";
}

struct TraceEvent {
  std::uint32_t cycle;
  TraceKind kind;
  std::uint8_t value;
  std::uint16_t id;
};

// A view over caller-owned storage; Trace<N> below owns the storage.
// One running count (`pushed`) and the write position are all that push() updates; size() and
// dropped() follow from them, so a push costs a store, an increment and the wrap test.
struct TraceLog {
  TraceEvent* events;
  std::uint16_t capacity;
  std::uint16_t next;    // slot the next event goes to
  bool full;             // next has wrapped since the last clear: every slot holds an event
  std::uint32_t pushed;  // events pushed since the last clear (modulo 2^32)

  std::uint16_t size() const { return full ? capacity : next; }  // events held (<= capacity)
  // Events overwritten since the last clear (modulo 2^32, like pushed).
  std::uint32_t dropped() const { return pushed - size(); }

  void push(const TraceEvent& event) {
    if (capacity == 0) return;
    append(event);
  }
  // push() for a log known to have capacity > 0 (the executor tests that once per tick).
  void append(const TraceEvent& event) {
    std::uint16_t i = next;
    events[i] = event;
    ++pushed;
    if (++i == capacity) {
      i = 0;
      full = true;
    }
    next = i;
  }
  // A skipped tick at `cycle`: extends the TickRepeat event the log ends with when this tick is
  // the next of its run (same spacing), else pushes a new one. O(1).
  void push_repeat(std::uint32_t cycle) {
    if (capacity == 0) return;
    if (full || next > 0) {  // size() > 0
      TraceEvent& last = events[next == 0 ? capacity - 1 : next - 1];
      const std::uint32_t gap = cycle - last.cycle;  // unsigned: right across the wrap
      if (last.kind == TraceKind::TickRepeat && last.id < 0xFFFF) {
        if (last.id == 1 && gap >= 1 && gap <= 0xFF) last.value = static_cast<std::uint8_t>(gap);
        if (last.value != 0 && gap == std::uint32_t{last.value} * last.id) {
          ++last.id;
          return;
        }
      }
    }
    push(TraceEvent{cycle, TraceKind::TickRepeat, 0, 1});
  }
  // i = 0 is the oldest event held.
  const TraceEvent& at(std::uint16_t i) const {
    const std::uint32_t first = full ? next : 0u;
    return events[(first + i) % capacity];
  }
  void clear() {
    next = 0;
    full = false;
    pushed = 0;
  }
};

template <std::uint16_t N>
struct Trace {
  TraceEvent storage[N > 0 ? N : 1] = {};
  TraceLog log{storage, N, 0, false, 0};
  constexpr Trace() = default;
  Trace(const Trace&) = delete;
  Trace& operator=(const Trace&) = delete;
};

}  // namespace btdmp::rt
