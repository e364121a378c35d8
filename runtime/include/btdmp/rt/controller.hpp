// The control cycle: step(inputs, outputs) once per control period. It ticks the behaviour tree
// every `bt_divisor` cycles, plays the DMP chain of the running Action, and passes the result
// through the safety monitor. Everything is sized at compile time by a Capacity; nothing here
// allocates, blocks, or loops over data not fixed by the model.
#pragma once

#include <cstdint>

#include "btdmp/rt/bt.hpp"
#include "btdmp/rt/debounce.hpp"
#include "btdmp/rt/dmp.hpp"
#include "btdmp/rt/model.hpp"
#include "btdmp/rt/safety.hpp"
#include "btdmp/rt/trace.hpp"

namespace btdmp::rt {

namespace can {
struct NodeAccess;  // can_node.hpp: node_init() over a Controller<C>
}  // namespace can

enum class Fault : std::uint8_t {
  None = 0,
  InvalidInput,  // NaN or Inf in the measured pose or the features, or a non-unit quaternion
  StaleInput,    // the measurement is older than the watchdog allows, or from the future
  ClockNotMonotonic,
  DmpStartFailed,  // a DMP refused its start state (see DmpError)
  // An Action finished with Success and the (debounced) features were unchanged since it started,
  // so the tree started it again, more than Model::max_repeats times in a row: a loop.
  NoProgress,
  // The target's I/O layer asked for a hold (request_hold(): a bus fault, a stop or e-stop
  // command); the target reports its own reason beside this one.
  External,
};

// A sentence for people ("stale input: measurement older than the watchdog allows").
const char* to_string(Fault fault);

// A short, stable identifier for reports and logs ("stale-input"); to_string() is the sentence.
constexpr const char* short_name(Fault fault) {
  switch (fault) {
    case Fault::None:
      return "none";
    case Fault::InvalidInput:
      return "invalid-input";
    case Fault::StaleInput:
      return "stale-input";
    case Fault::ClockNotMonotonic:
      return "clock-not-monotonic";
    case Fault::DmpStartFailed:
      return "dmp-start-failed";
    case Fault::NoProgress:
      return "no-progress";
    case Fault::External:
      return "external";
  }
  return "unknown";
}

// Longest Config::end_hold_us init accepts: 10 s, longer than any demonstrated segment.
inline constexpr std::uint32_t kMaxEndHoldUs = 10'000'000;
// Longest control period init accepts: 1 s.
inline constexpr std::uint32_t kMaxPeriodUs = 1'000'000;

struct Config {
  // Control period in whole microseconds (1 kHz = 1000): an integer, so that step() does no
  // float-to-integer conversion and no 64-bit division on a 32-bit core.
  std::uint32_t period_us = 1000;
  std::uint16_t bt_divisor = 1;      // the tree is ticked every bt_divisor control cycles
  real tau_scale = 1;                // temporal scaling applied to every DMP (1 = as demonstrated)
  std::uint32_t watchdog_us = 5000;  // a measurement older than this puts the controller in hold
  // After the last DMP of an action's chain has run its duration, keep integrating it (it
  // converges to its goal) this long before the slot reports Success, so that a state change
  // seen late (perception latency) still halts a Running action. 0 = Success at the duration.
  // Counted in ceil(end_hold_us / period_us) cycles; at most kMaxEndHoldUs.
  std::uint32_t end_hold_us = 0;
  Limits limits{};
};

enum class InitError : std::uint8_t {
  Ok = 0,
  BadModel,    // validate() failed; InitResult::model says where
  BadConfig,   // period_us, bt_divisor, tau_scale, end_hold_us or limits out of range
  BadStorage,  // caller-provided storage smaller than the model needs
};

const char* to_string(InitError error);

// What init() returns: the error and, for BadModel, validate()'s finding.
struct InitResult {
  InitError error = InitError::Ok;
  ModelCheck model{};

  constexpr bool ok() const { return error == InitError::Ok; }
  friend constexpr bool operator==(const InitResult& r, InitError e) { return r.error == e; }
};

// What a caller branches on after each step (Ruckig style).
enum class StepResult : std::uint8_t {
  Running,  // the task is under way (root Running, or not ticked yet)
  Success,  // the root returned Success: the task is done, the command holds
  Failure,  // the root returned Failure: nothing applicable, the command brakes to rest
  Fault,    // a fault is latched (Outputs::fault says which): the command holds until clear_fault()
};

const char* to_string(StepResult result);

struct Inputs {
  std::uint64_t now_us = 0;         // controller clock
  std::uint64_t stamp_us = 0;       // when the measurement and features were taken
  real position[kMaxPosDims] = {};  // measured position (pose dims of the model)
  real quaternion[4] = {};  // measured orientation, w x y z; not read by position-only models
  real features[kMaxFeatures] = {};  // condition features (Model::feature_count used)
};

struct Outputs {
  real position[kMaxPosDims] = {};  // commanded pose, velocity and acceleration
  real velocity[kMaxPosDims] = {};
  real acceleration[kMaxPosDims] = {};
  real quaternion[4] = {};  // identity for position-only models
  real angular_velocity[3] = {};
  real angular_acceleration[3] = {};
  std::uint16_t active_node = kNoAction;    // Action node playing, kNoAction when holding
  std::uint16_t active_action = kNoAction;  // its action index, kNoAction when holding
  std::uint16_t active_dmp = kNoAction;     // DMP index playing, kNoAction when holding
  Status status = Status::Idle;             // root status of the last tick
  Fault fault = Fault::None;                // latched until clear_fault()
  std::uint8_t limited = 0;                 // LimitFlags of the safety monitor this cycle
};

// Controller state that does not depend on the capacity; the step code works on this. Every
// member has an initialiser, so a Controller can be constinit.
struct ControllerCore {
  const Model* model = nullptr;
  Config config{};
  real dt = real(0.001);  // period_us in seconds, for the integrator (computed at init)
  NodeState* nodes = nullptr;
  TraceLog* trace = nullptr;
  TickMemo* memo = nullptr;  // when set, the tree is ticked with tick_memo() (docs/controller.md)
  // dmp_prepare()'s constants of every DMP of the model, computed at init; null = each start
  // computes them (storage too small or not given).
  const DmpConstants* dmp_constants = nullptr;
  ActionSlot slot{};
  DmpState dmp{};
  DmpDim dims[kMaxPosDims + 3] = {};
  SafetyState safety{};
  std::uint8_t pos_dims = 0;
  bool has_orientation = false;
  bool started = false;  // the command has been initialised from a measurement
  bool playing = false;  // a DMP is integrating
  std::uint16_t chain_index = 0;
  std::uint16_t action = kNoAction;  // action playing (kNoAction when holding)
  std::uint16_t bt_countdown = 0;    // cycles until the next tick (0 = tick this cycle)
  std::uint32_t hold_cycles = 0;     // Config::end_hold_us in cycles, computed at init
  std::uint32_t hold_left = 0;       // cycles of the end hold still to run for the playing action
  std::uint32_t cycle = 0;           // cycles stepped (wraps after 2^32; nothing depends on it)
  std::uint64_t last_now_us = 0;
  bool have_clock = false;  // last_now_us holds a reading
  // The tree's clock for Timeout (ms since the first cycle), kept only when the tree has a
  // Timeout; advanced by each cycle's elapsed time in 32-bit arithmetic.
  bool tree_reads_time = false;
  std::uint32_t tree_ms = 0;
  std::uint32_t tree_us_left = 0;  // microseconds towards the next tree_ms
  Status root_status = Status::Idle;
  Fault fault = Fault::None;
  // Debounce and no-progress guard (docs/controller.md); idle unless filter_enabled(model).
  bool filtering = false;  // filter_enabled(*model), computed at init
  FeatureFilter filter{};
  std::uint16_t repeat_action = kNoAction;  // the action started last
  std::uint32_t repeat_generation = 0;      // filter.generation when it started
  std::uint32_t repeats = 0;                // ineffective repeats of it in a row
  bool hold_requested = false;              // request_hold(): Fault::External at the next step
};

// Storage the caller provides: one NodeState per node (at least model.node_count), an optional
// trace and an optional tick memo (without one every tick runs the whole tree; the results are
// the same either way). The template Controller below provides it from a Capacity; a host tool that
// runs models of any size can size it from the model instead (required_capacity()).
struct Storage {
  NodeState* nodes = nullptr;
  std::uint32_t node_capacity = 0;
  TraceLog* trace = nullptr;
  TickMemo* memo = nullptr;  // capacity >= model.node_count, or the memo never skips
  // Optional: room for the start constants of model.dmp_count DMPs, filled by init() (bounded
  // init work, O(DMPs x bases)) so that a DMP start in step() costs only its state-dependent part.
  DmpConstants* dmp_constants = nullptr;
  std::uint32_t dmp_capacity = 0;
  // The debounce's arrays (FeatureFilterStorage<N>::view()); needed only by a model with
  // filter_enabled(), and then with capacity >= model.feature_count.
  FeatureFilter filter = {};
};

InitResult init(ControllerCore& core, const Model& model, const Capacity& capacity,
                const Config& config, const Storage& storage);
StepResult step(ControllerCore& core, const Inputs& in, Outputs& out);
void clear_fault(ControllerCore& core);
// Latches Fault::External at the next step(), from outside the cycle (e.g. the CAN layer on a
// bus-off or a stop command): the command brakes to rest like on any fault.
void request_hold(ControllerCore& core);

// The controller a target instantiates: storage for the capacity plus the core. It can be
// constinit (every member has a constant initialiser), so it sits in .bss, not on a stack.
template <Capacity C>
class Controller {
 public:
  constexpr Controller() = default;
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  InitResult init(const Model& model, const Config& config) {
    return rt::init(
        core_, model, C, config,
        Storage{nodes_, C.nodes, &trace_.log, &memo_.memo, dmp_constants_, C.dmps, filter_.view()});
  }
  StepResult step(const Inputs& in, Outputs& out) { return rt::step(core_, in, out); }
  void clear_fault() { rt::clear_fault(core_); }
  const TraceLog& trace() const { return trace_.log; }
  TraceLog& trace() { return trace_.log; }
  const ControllerCore& core() const { return core_; }

 private:
  friend struct ControllerTestHook;  // tests/: scripts state through btdmp/rt/testing.hpp
  friend struct can::NodeAccess;     // a CAN node steps the core it is attached to
  static_assert(C.pos_dims <= kMaxPosDims, "pose capacity above kMaxPosDims");
  static_assert(C.features <= kMaxFeatures, "feature capacity above kMaxFeatures");
  ControllerCore core_{};
  NodeState nodes_[C.nodes > 0 ? C.nodes : 1]{};
  Trace<C.trace> trace_{};
  TickMemoStorage<C.nodes> memo_{};
  DmpConstants dmp_constants_[C.dmps > 0 ? C.dmps : 1]{};
  FeatureFilterStorage<C.features> filter_{};
};

}  // namespace btdmp::rt
