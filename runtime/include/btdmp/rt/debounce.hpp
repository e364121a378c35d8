// Condition debouncing: the feature vector the tree reads, filtered so that the tree sees a
// change only once the whole vector of debounced features has settled (docs/controller.md,
// "Debounce"). Caller-owned memory sized for the model (FeatureFilterStorage<N>), no heap,
// O(feature_count) per cycle, integer microseconds only.
#pragma once

#include <cstdint>

#include "btdmp/rt/model.hpp"

namespace btdmp::rt {

// The filter's state; its arrays (capacity entries each, at least model.feature_count) are the
// caller's: FeatureFilterStorage<N>::view() below.
struct FeatureFilter {
  real* value = nullptr;  // what the tree sees
  // Per debounced feature: microseconds its raw value has kept its relation to `value` (equal,
  // or different), counted one control period per cycle from 0 at the first sample of that
  // relation, and capped at the feature's debounce time: at the cap the feature is settled.
  std::uint32_t* run_us = nullptr;
  bool* differs = nullptr;  // the relation at the last sample: raw != value
  std::uint16_t capacity = 0;
  // Bumped whenever any `value` changes (wraps; only compared for equality): the no-progress
  // guard compares it across an action to see whether the tree's state moved.
  std::uint32_t generation = 0;
  // Debounced features that differ from `value` or are not settled; 0 = every feature equal and
  // settled, so the cycle can take a fast path.
  std::uint16_t pending = 0;
  bool primed = false;  // `value` holds a measurement (false until the first sample)
};

// The arrays of a filter for up to N features (a Controller<C> holds one for C.features).
template <std::uint16_t N>
struct FeatureFilterStorage {
  real value[N > 0 ? N : 1] = {};
  std::uint32_t run_us[N > 0 ? N : 1] = {};
  bool differs[N > 0 ? N : 1] = {};
  constexpr FeatureFilter view() { return FeatureFilter{value, run_us, differs, N}; }
};

// Whether the controller runs the filter for this model: a debounce table or a repeat limit.
constexpr bool filter_enabled(const Model& model) {
  return model.debounce_us != nullptr || model.max_repeats > 0;
}

// Feeds one sample of model.feature_count raw features taken period_us after the previous one.
// The first sample after reset is taken as is. A feature with debounce time 0 (or no table)
// passes its raw value through at once. The debounced features (time D > 0) change together:
// the tree takes the raw value of all of them at the first sample at which at least one differs
// from what the tree sees and each of them has kept its relation to what the tree sees (equal,
// or different) for at least its own D. So every change the tree sees persisted for its D, and
// a flicker of any debounced feature, even one that is not changing, restarts the wait of all:
// the tree never sees one feature's change without another's that came with it.
void debounce(FeatureFilter& filter, const Model& model, const real* raw, std::uint32_t period_us);

// Forgets the state: the next sample is taken as is (init, clear_fault). Keeps `generation`
// counting, so a reset never looks like "no change".
void reset(FeatureFilter& filter);

}  // namespace btdmp::rt
