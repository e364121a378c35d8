#include "btdmp/rt/debounce.hpp"

namespace btdmp::rt {
namespace {

std::uint32_t limit_of(const Model& m, std::uint16_t i) {
  return m.debounce_us != nullptr ? m.debounce_us[i] : 0u;
}

void prime(FeatureFilter& f, const Model& m, const real* raw) {
  for (std::uint16_t i = 0; i < m.feature_count; ++i) {
    f.value[i] = raw[i];
    f.differs[i] = false;
    // Settled: the first sample is trusted as is, and a change right after it waits only for
    // its own debounce time.
    f.run_us[i] = limit_of(m, i);
  }
  f.pending = 0;
  f.primed = true;
  ++f.generation;
}

// Advances feature i's run by one period (or restarts it when the relation to the seen value
// flipped) and returns whether it is settled. Saturates at `limit`, so it never overflows.
bool settle(FeatureFilter& f, std::uint16_t i, bool differs, std::uint32_t limit,
            std::uint32_t period_us) {
  if (differs != f.differs[i]) {
    f.differs[i] = differs;
    f.run_us[i] = 0;  // the relation just changed: its first sample counts 0
  } else if (f.run_us[i] < limit) {
    f.run_us[i] = limit - f.run_us[i] <= period_us ? limit : f.run_us[i] + period_us;
  }
  return f.run_us[i] >= limit;
}

// The tree takes the raw value of every debounced feature; they are all settled, so their runs
// go on (a change back must wait its own time again).
void commit(FeatureFilter& f, const Model& m, const real* raw, std::uint16_t from) {
  for (std::uint16_t i = from; i < m.feature_count; ++i) {
    if (f.differs[i]) {
      f.value[i] = raw[i];
      f.differs[i] = false;
    }
  }
  f.pending = 0;
}

// Advances every feature from `from` on (those before it are equal and settled) and takes the
// settled change, if any. Out of line: the usual cycle's compare loop then needs no saved
// registers (debounce 72 -> 57 instructions a cycle on x86, M4 .text unchanged).
[[gnu::noinline]] void advance(FeatureFilter& f, const Model& m, const real* raw,
                               std::uint32_t period_us, std::uint16_t from) {
  const std::uint16_t n = m.feature_count;
  std::uint16_t i = from;
  bool changed = false;
  bool all_settled = true;
  bool any_differs = false;
  std::uint16_t pending = 0;
  for (; i < n; ++i) {
    const bool differs = raw[i] != f.value[i];
    const std::uint32_t limit = limit_of(m, i);
    if (limit == 0) {  // not debounced: passed through, and never holds the others back
      if (differs) f.value[i] = raw[i];
      changed |= differs;
      continue;
    }
    const bool settled = settle(f, i, differs, limit, period_us);
    all_settled &= settled;
    any_differs |= differs;
    if (differs || !settled) ++pending;
  }
  f.pending = pending;
  if (any_differs && all_settled) {
    commit(f, m, raw, from);
    changed = true;
  }
  if (changed) ++f.generation;
}

}  // namespace

void debounce(FeatureFilter& f, const Model& m, const real* raw, std::uint32_t period_us) {
  if (!f.primed) {
    prime(f, m, raw);
    return;
  }
  std::uint16_t i = 0;
  if (f.pending == 0) {
    // The usual cycle: every feature equal and settled, so those equal to what the tree sees
    // need no write; one compare each until the first that differs.
    const std::uint16_t n = m.feature_count;
    while (i < n && raw[i] == f.value[i]) ++i;
    if (i == n) return;
  }
  advance(f, m, raw, period_us, i);
}

void reset(FeatureFilter& f) {
  f.primed = false;
}

}  // namespace btdmp::rt
