// The control cycle: step(inputs, outputs) once per control period. It ticks the behaviour tree
// every `bt_divisor` cycles, plays the DMP chain of the running Action, and passes the result
// through the safety monitor. Everything is sized at compile time by a Capacity; nothing here
// allocates, blocks, or loops over data not fixed by the model.
#pragma once

#include <cstdint>

#include "btdmp/rt/bt.hpp"
#include "btdmp/rt/dmp.hpp"
#include "btdmp/rt/model.hpp"
#include "btdmp/rt/safety.hpp"
#include "btdmp/rt/trace.hpp"

namespace btdmp::rt {

enum class Fault : std::uint8_t {
  None = 0,
  InvalidInput,    // NaN or Inf in the measured pose or the features, or a non-unit quaternion
  StaleInput,      // the measurement is older than the watchdog allows, or from the future
  ClockNotMonotonic,
  DmpStartFailed,  // a DMP refused its start state (see DmpError)
};

const char* to_string(Fault fault);

// Longest Config::end_hold_us init accepts: 10 s, longer than any demonstrated segment.
inline constexpr std::uint32_t kMaxEndHoldUs = 10'000'000;

struct Config {
  real dt = real(0.001);        // control period (s)
  std::uint16_t bt_divisor = 1;  // the tree is ticked every bt_divisor control cycles
  real tau_scale = 1;           // temporal scaling applied to every DMP (1 = as demonstrated)
  std::uint32_t watchdog_us = 5000;  // a measurement older than this puts the controller in hold
  // After the last DMP of an action's chain has run its duration, keep integrating it (it
  // converges to its goal) this long before the slot reports Success, so that a state change
  // seen late (perception latency) still halts a Running action. 0 = Success at the duration.
  // Counted in ceil(end_hold_us / dt) cycles (docs/controller.md); at most kMaxEndHoldUs.
  std::uint32_t end_hold_us = 0;
  Limits limits{};
};

enum class InitError : std::uint8_t {
  Ok = 0,
  BadModel,   // validate() failed; see Controller::model_error()
  BadConfig,  // dt, bt_divisor, tau_scale, end_hold_us or limits out of range
};

struct Inputs {
  std::uint64_t now_us;                 // controller clock
  std::uint64_t stamp_us;               // when the measurement and features were taken
  real position[kMaxPosDims];           // measured position (pose dims of the model)
  real quaternion[4];                   // measured orientation, w x y z
  real features[kMaxFeatures];          // condition features (Model::feature_count used)
};

struct Outputs {
  real position[kMaxPosDims];           // commanded pose, velocity and acceleration
  real velocity[kMaxPosDims];
  real acceleration[kMaxPosDims];
  real quaternion[4];
  real angular_velocity[3];
  real angular_acceleration[3];
  std::uint16_t active_node;            // Action node playing, kNoAction when holding
  std::uint16_t active_action;          // its action index, kNoAction when holding
  std::uint16_t active_dmp;             // DMP index playing, kNoAction when holding
  Status status;                        // root status of the last tick
  Fault fault;                          // latched until clear_fault()
  std::uint8_t limited;                 // LimitFlags of the safety monitor this cycle
};

// Controller state that does not depend on the capacity; the step code works on this.
struct ControllerCore {
  const Model* model;
  Config config;
  NodeState* nodes;
  TraceLog* trace;
  ActionSlot slot;
  DmpState dmp;
  DmpDim dims[kMaxPosDims + 3];
  SafetyState safety;
  std::uint8_t pos_dims;
  bool has_orientation;
  bool started;          // the command has been initialised from a measurement
  bool playing;          // a DMP is integrating
  std::uint16_t chain_index;
  std::uint16_t action;  // action playing (kNoAction when holding)
  std::uint16_t node;    // Action node that requested it
  std::uint32_t hold_cycles;  // Config::end_hold_us in cycles, computed at init
  std::uint32_t hold_left;    // cycles of the end hold still to run for the playing action
  std::uint32_t cycle;
  std::uint64_t last_now_us;
  Status root_status;
  Fault fault;
};

InitError init(ControllerCore& core, const Model& model, const Capacity& capacity,
               const Config& config, NodeState* nodes, TraceLog* trace, ModelError* model_error);
void step(ControllerCore& core, const Inputs& in, Outputs& out);
void clear_fault(ControllerCore& core);

// The controller a target instantiates: storage for the capacity plus the core.
template <Capacity C>
class Controller {
 public:
  InitError init(const Model& model, const Config& config) {
    return rt::init(core_, model, C, config, nodes_, &trace_.log, &model_error_);
  }
  void step(const Inputs& in, Outputs& out) { rt::step(core_, in, out); }
  void clear_fault() { rt::clear_fault(core_); }
  ModelError model_error() const { return model_error_; }
  const TraceLog& trace() const { return trace_.log; }
  TraceLog& trace() { return trace_.log; }
  const ControllerCore& core() const { return core_; }
  ControllerCore& core() { return core_; }  // for host tools that inspect or script the state

 private:
  static_assert(C.pos_dims <= kMaxPosDims, "pose capacity above kMaxPosDims");
  static_assert(C.features <= kMaxFeatures, "feature capacity above kMaxFeatures");
  ControllerCore core_{};
  NodeState nodes_[C.nodes > 0 ? C.nodes : 1]{};
  Trace<C.trace> trace_{};
  ModelError model_error_ = ModelError::Ok;
};

}  // namespace btdmp::rt
