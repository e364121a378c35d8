// Fixed-size ring buffer of runtime events (node status changes, action switches, faults) that host
// tools dump after a run. Writing never fails: when full, the oldest event is overwritten and
// `dropped` counts it.
#pragma once

#include <cstdint>
#include <cstring>

namespace btdmp::rt {

enum class TraceKind : std::uint8_t {
  NodeStatus,    // id = node index, value = the Status it changed to
  ActionSwitch,  // id = action index now playing (0xFFFF = none), value = DMP index within chain
  Fault,         // id = 0, value = FaultCode
};

constexpr const char* to_string(TraceKind kind) {
  switch (kind) {
    case TraceKind::NodeStatus:
      return "node-status";
    case TraceKind::ActionSwitch:
      return "action-switch";
    case TraceKind::Fault:
      return "fault";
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
struct TraceLog {
  TraceEvent* events;
  std::uint16_t capacity;
  std::uint16_t next;     // slot the next event goes to
  std::uint16_t size;     // events held (<= capacity)
  std::uint32_t dropped;  // events overwritten since the last clear

  void push(const TraceEvent& event) {
    if (capacity == 0) return;
    events[next] = event;
    next = static_cast<std::uint16_t>(next + 1 == capacity ? 0 : next + 1);
    if (size < capacity) {
      ++size;
    } else {
      ++dropped;
    }
  }
  // Pushes events[0..count) with their cycle replaced by `cycle`: the same log as `count`
  // push() calls, with the size and drop counts updated once.
  void push_stamped(const TraceEvent* src, std::uint16_t count, std::uint32_t cycle) {
    if (capacity == 0 || count == 0) return;
    if (count > capacity) {  // only the last `capacity` land; rare enough for the simple loop
      for (std::uint16_t i = 0; i < count; ++i)
        push(TraceEvent{cycle, src[i].kind, src[i].value, src[i].id});
      return;
    }
    // At most two runs of the ring: copy them whole, then stamp the cycle.
    const std::uint16_t first =
        count <= capacity - next ? count : static_cast<std::uint16_t>(capacity - next);
    std::memcpy(events + next, src, sizeof(TraceEvent) * first);
    std::memcpy(events, src + first, sizeof(TraceEvent) * (count - first));
    for (std::uint16_t i = 0; i < first; ++i) events[next + i].cycle = cycle;
    for (std::uint16_t i = first; i < count; ++i) events[i - first].cycle = cycle;
    const std::uint32_t end = static_cast<std::uint32_t>(next) + count;
    next = static_cast<std::uint16_t>(end >= capacity ? end - capacity : end);
    const std::uint32_t room = static_cast<std::uint32_t>(capacity - size);
    if (count <= room) {
      size = static_cast<std::uint16_t>(size + count);
    } else {
      dropped += count - room;
      size = capacity;
    }
  }
  // i = 0 is the oldest event held.
  const TraceEvent& at(std::uint16_t i) const {
    const std::uint32_t first = size < capacity ? 0u : next;
    return events[(first + i) % capacity];
  }
  void clear() {
    next = 0;
    size = 0;
    dropped = 0;
  }
};

template <std::uint16_t N>
struct Trace {
  TraceEvent storage[N > 0 ? N : 1] = {};
  TraceLog log{storage, N, 0, 0, 0};
  constexpr Trace() = default;
  Trace(const Trace&) = delete;
  Trace& operator=(const Trace&) = delete;
};

}  // namespace btdmp::rt
