// Test helpers for traces: every event a TraceLog received, read as it comes, and the TickRepeat
// events of tick_memo() expanded back into the NodeStatus events they stand for. The expansion
// restates the definition in runtime/include/btdmp/rt/trace.hpp and docs/bt-semantics.md.
#pragma once

#include <catch2/catch.hpp>

#include <cstdint>
#include <vector>

#include "btdmp/rt/trace.hpp"

namespace trace_test {

using btdmp::rt::TraceEvent;
using btdmp::rt::TraceKind;
using btdmp::rt::TraceLog;

inline bool same_event(const TraceEvent& a, const TraceEvent& b) {
  return a.cycle == b.cycle && a.kind == b.kind && a.value == b.value && a.id == b.id;
}

// The events a log received since it was cleared, copied at each sync(). The newest event copied
// is read again: a TickRepeat grows in place while its run lasts.
struct TraceHistory {
  std::vector<TraceEvent> events;
  std::uint64_t seen = 0;  // events of the log copied so far (of log.pushed)

  void sync(const TraceLog& log) {
    const std::uint64_t pushed = log.pushed;
    std::uint64_t from = seen;
    if (!events.empty() && events.back().kind == TraceKind::TickRepeat) {
      events.pop_back();
      --from;
    }
    REQUIRE(from >= log.dropped());  // nothing unread was overwritten
    for (std::uint64_t k = from; k < pushed; ++k) {
      events.push_back(log.at(static_cast<std::uint16_t>(k - log.dropped())));
    }
    seen = pushed;
  }
};

// Each TickRepeat (cycle c, id n, value d) becomes n ticks at c, c + d, ...: each the NodeStatus
// events stamped with the cycle of the newest NodeStatus event before it (the last tick that
// ran), in their order, with its own cycle.
inline std::vector<TraceEvent> expand_repeats(const std::vector<TraceEvent>& in) {
  std::vector<TraceEvent> out;
  for (const TraceEvent& e : in) {
    if (e.kind != TraceKind::TickRepeat) {
      out.push_back(e);
      continue;
    }
    std::vector<TraceEvent> tick;  // newest first
    bool found = false;
    std::uint32_t stamp = 0;
    for (auto it = out.rbegin(); it != out.rend(); ++it) {
      if (it->kind != TraceKind::NodeStatus) continue;
      if (!found) {
        found = true;
        stamp = it->cycle;
      }
      if (it->cycle != stamp) break;
      tick.push_back(*it);
    }
    REQUIRE(found);  // a repeat follows the tick it repeats
    REQUIRE(e.id >= 1);
    for (std::uint32_t i = 0; i < e.id; ++i) {
      for (auto it = tick.rbegin(); it != tick.rend(); ++it) {
        out.push_back(TraceEvent{e.cycle + i * e.value, TraceKind::NodeStatus, it->value, it->id});
      }
    }
  }
  return out;
}

// Index of the first event where a and b differ, or -1 when they are equal.
inline long first_difference(const std::vector<TraceEvent>& a, const std::vector<TraceEvent>& b) {
  const std::size_t n = a.size() < b.size() ? a.size() : b.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (!same_event(a[i], b[i])) return static_cast<long>(i);
  }
  return a.size() == b.size() ? -1 : static_cast<long>(n);
}

}  // namespace trace_test
