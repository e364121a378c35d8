#include "btdmp/rt/controller.hpp"

#include <cmath>
#include <cstring>

#include "btdmp/rt/slot.hpp"
#include "vec.hpp"

namespace btdmp::rt {
namespace {

void record(ControllerCore& c, TraceKind kind, std::uint16_t id, std::uint8_t value) {
  if (c.trace != nullptr) c.trace->push(TraceEvent{c.cycle, kind, value, id});
}

// The features the tree reads: debounced when the model asks for the filter, else the raw ones.
const real* tree_features(const ControllerCore& c, const Inputs& in) {
  return c.filtering ? c.filter.value : in.features;
}

TickContext tick_context(ControllerCore& c, const real* features) {
  return TickContext{features, c.tree_ms, c.cycle, &c.slot, c.trace};
}

// 0 * x is 0 for every finite x and NaN for NaN and +-Inf, so one test covers both arrays (one
// compare and branch per cycle instead of one per array).
bool finite(const real* a, std::uint32_t na, const real* b, std::uint32_t nb) {
  real probe = 0;
  for (std::uint32_t i = 0; i < na; ++i) probe += real(0) * a[i];
  for (std::uint32_t i = 0; i < nb; ++i) probe += real(0) * b[i];
  return probe == 0;
}

Fault check_inputs(const ControllerCore& c, const Inputs& in) {
  if (!finite(in.position, c.pos_dims, in.features, c.model->feature_count)) {
    return Fault::InvalidInput;
  }
  if (c.has_orientation) {
    // |q|^2 within 2 % of 1, i.e. |q| within about 1 %; also false for NaN.
    const real n2 = detail::norm2(in.quaternion, 4);
    if (!(std::fabs(n2 - real(1)) <= real(0.02))) return Fault::InvalidInput;
  }
  if (c.have_clock && in.now_us <= c.last_now_us) return Fault::ClockNotMonotonic;
  if (in.stamp_us > in.now_us || in.now_us - in.stamp_us > c.config.watchdog_us) {
    return Fault::StaleInput;
  }
  return Fault::None;
}

// Starts DMP `chain_index` of the playing action from the command, so the switch is smooth.
bool start_dmp(ControllerCore& c) {
  const Model& m = *c.model;
  const ActionSpec& act = m.actions[c.action];
  const std::uint16_t id = m.action_dmps[act.first + c.chain_index];
  const Setpoint& cmd = c.safety.command();
  const DmpConstants* prepared = c.dmp_constants != nullptr ? &c.dmp_constants[id] : nullptr;
  const DmpStart start{cmd.position, cmd.velocity,       cmd.quaternion, cmd.angular_velocity,
                       nullptr,      c.config.tau_scale, prepared};
  if (dmp_start(c.dmp, c.dims, kMaxPosDims + 3, m.dmps[id], m.params, start, c.dt) !=
      DmpError::Ok) {
    return false;
  }
  c.playing = true;
  record(c, TraceKind::ActionSwitch, c.action, static_cast<std::uint8_t>(c.chain_index));
  return true;
}

void enter_fault(ControllerCore& c, Fault fault, const Inputs& in) {
  if (c.fault == Fault::None) {
    c.fault = fault;
    record(c, TraceKind::Fault, 0, static_cast<std::uint8_t>(fault));
    halt(*c.model, c.nodes, tick_context(c, tree_features(c, in)));
    c.root_status = Status::Idle;
  }
  c.playing = false;
  c.action = kNoAction;
  // A controlled stop: the command brakes to rest within the speed and acceleration limits
  // (zeroing the velocity at once would be an unbounded acceleration), then stays there.
  safety_brake(c.safety, c.config.limits, c.pos_dims, c.dt);
}

// Counts the start of the requested action as a repeat when the same action finished with
// Success and the features the tree sees did not change since it started; false when this start
// is one ineffective repeat more than the model allows. O(1): the filter's generation stands for
// the whole debounced vector.
bool progress_ok(ControllerCore& c) {
  if (c.model->max_repeats == 0) return true;
  const ActionSlot& slot = c.slot;
  const bool repeat = slot.requested == c.repeat_action && slot.progress == Status::Success &&
                      c.filter.generation == c.repeat_generation;
  c.repeats = repeat ? c.repeats + 1 : 0;
  c.repeat_action = slot.requested;
  c.repeat_generation = c.filter.generation;
  return c.repeats <= c.model->max_repeats;
}

void reset_guard(ControllerCore& c) {
  reset(c.filter);
  c.repeat_action = kNoAction;
  c.repeats = 0;
}

// Applies what the tree asked of the motion slot, then advances the playing DMP one period.
std::uint8_t run_motion(ControllerCore& c, const Inputs& in) {
  ActionSlot& slot = c.slot;
  // A new request, before slot_poll() marks it Running: is it the same action again, after a
  // Success that changed nothing the tree sees?
  if (slot.requested != kNoAction && slot.request_seq != slot.active_seq && !progress_ok(c)) {
    enter_fault(c, Fault::NoProgress, in);
    return kLimitHold;
  }
  const SlotCommand cmd = slot_poll(slot);
  if (cmd.event == SlotEvent::Start) {
    c.action = cmd.action;
    c.chain_index = 0;
    c.hold_left = c.hold_cycles;
    if (!start_dmp(c)) {
      slot_finish(slot, Status::Failure);
      enter_fault(c, Fault::DmpStartFailed, in);
      return kLimitHold;
    }
  } else if (cmd.event == SlotEvent::Stop && c.action != kNoAction) {
    c.playing = false;  // halted, or finished and released
    c.action = kNoAction;
    record(c, TraceKind::ActionSwitch, kNoAction, 0);
  }
  if (!c.playing) return safety_brake(c.safety, c.config.limits, c.pos_dims, c.dt);

  dmp_step(c.dmp);
  Setpoint& ref = c.safety.reference();
  // The angular acceleration is the safety monitor's finite difference: cheaper than the exact
  // derivative of the exponential map, and what the acceleration limit is checked against.
  dmp_read(c.dmp, DmpOutput{ref.position, ref.velocity, ref.acceleration, ref.quaternion,
                            ref.angular_velocity, nullptr});
  const std::uint8_t flags =
      safety_follow(c.safety, c.config.limits, c.pos_dims, c.has_orientation, c.dt);
  if (dmp_done(c.dmp)) {
    const ActionSpec& act = c.model->actions[c.action];
    if (c.chain_index + 1 < act.count) {
      ++c.chain_index;
      if (!start_dmp(c)) {
        slot_finish(slot, Status::Failure);
        enter_fault(c, Fault::DmpStartFailed, in);
        return kLimitHold;
      }
    } else if (c.hold_left > 0) {
      --c.hold_left;  // end hold: the last DMP keeps integrating towards its goal
    } else {
      c.playing = false;
      slot_finish(slot, Status::Success);
    }
  }
  return flags;
}

void write_outputs(const ControllerCore& c, std::uint8_t flags, Outputs& out) {
  const Setpoint& cmd = c.safety.command();
  // Whole arrays of constant size: the compiler expands these into a few moves.
  std::memcpy(out.position, cmd.position, sizeof out.position);
  std::memcpy(out.velocity, cmd.velocity, sizeof out.velocity);
  std::memcpy(out.acceleration, cmd.acceleration, sizeof out.acceleration);
  std::memcpy(out.quaternion, cmd.quaternion, sizeof out.quaternion);
  std::memcpy(out.angular_velocity, cmd.angular_velocity, sizeof out.angular_velocity);
  std::memcpy(out.angular_acceleration, cmd.angular_acceleration, sizeof out.angular_acceleration);
  const bool playing = c.playing && c.action != kNoAction;
  out.active_node = playing ? c.slot.node : kNoAction;
  out.active_action = playing ? c.action : kNoAction;
  out.active_dmp =
      playing ? c.model->action_dmps[c.model->actions[c.action].first + c.chain_index] : kNoAction;
  out.status = c.root_status;
  out.fault = c.fault;
  out.limited = flags;
}

// The measured pose the command starts from; a position-only model reads no quaternion.
void start_command(ControllerCore& c, const Inputs& in) {
  static constexpr real kIdentity[4] = {1, 0, 0, 0};
  safety_reset(c.safety, in.position, c.has_orientation ? in.quaternion : kIdentity, c.pos_dims);
  c.started = true;
}

bool config_valid(const Config& config, std::uint8_t pos_dims) {
  return config.period_us > 0 && config.period_us <= kMaxPeriodUs && config.bt_divisor > 0 &&
         config.tau_scale > 0 && std::isfinite(config.tau_scale) &&
         limits_valid(config.limits, pos_dims) && config.end_hold_us <= kMaxEndHoldUs;
}

// The model's generated start constants when every entry is for this period and tau_scale (a
// period other than the one generated for: null, each start computes its own).
const DmpConstants* generated_constants(const ControllerCore& c) {
  const Model& m = *c.model;
  if (m.dmp_constants == nullptr) return nullptr;
  for (std::uint16_t d = 0; d < m.dmp_count; ++d) {
    const DmpConstants& k = m.dmp_constants[d];
    if (k.spec != &m.dmps[d] || k.tau_scale != c.config.tau_scale || k.dt != c.dt) return nullptr;
  }
  return m.dmp_constants;
}

// Start constants of every DMP: computed into the caller's storage when it has room (exactly what
// a start would compute), else the model's generated ones if they fit (generated_constants()),
// else null: then each start computes its own.
const DmpConstants* prepare_dmps(ControllerCore& c, const Storage& storage) {
  const Model& m = *c.model;
  if (storage.dmp_constants == nullptr || storage.dmp_capacity < m.dmp_count) {
    return generated_constants(c);
  }
  for (std::uint16_t d = 0; d < m.dmp_count; ++d) {
    // c.dims is free at init: the scratch for the basis sums.
    if (dmp_prepare(storage.dmp_constants[d], m.dmps[d], m.params, c.config.tau_scale, c.dt, c.dims,
                    kMaxPosDims + 3) != DmpError::Ok) {
      return generated_constants(c);
    }
  }
  return storage.dmp_constants;
}

bool filter_fits(const FeatureFilter& f, const Model& m) {
  return f.value != nullptr && f.run_us != nullptr && f.differs != nullptr &&
         f.capacity >= m.feature_count;
}

StepResult result_of(const ControllerCore& c) {
  if (c.fault != Fault::None) return StepResult::Fault;
  switch (c.root_status) {
    case Status::Success:
      return StepResult::Success;
    case Status::Failure:
      return StepResult::Failure;
    case Status::Idle:
    case Status::Running:
      break;
  }
  return StepResult::Running;
}

}  // namespace

const char* to_string(Fault fault) {
  switch (fault) {
    case Fault::None:
      return "none";
    case Fault::InvalidInput:
      return "non-finite input or non-unit measured quaternion";
    case Fault::StaleInput:
      return "stale input: measurement older than the watchdog allows";
    case Fault::ClockNotMonotonic:
      return "controller clock did not advance";
    case Fault::DmpStartFailed:
      return "a DMP refused its start state";
    case Fault::NoProgress:
      return "no progress: an action repeated without changing the features";
    case Fault::External:
      return "hold requested by the target (bus fault, stop or e-stop)";
  }
  return "unknown fault";
}

const char* to_string(InitError error) {
  switch (error) {
    case InitError::Ok:
      return "ok";
    case InitError::BadModel:
      return "the model failed validation";
    case InitError::BadConfig:
      return "config out of range";
    case InitError::BadStorage:
      return "storage smaller than the model (nodes, or the debounce's features)";
  }
  return "unknown init error";
}

const char* to_string(StepResult result) {
  switch (result) {
    case StepResult::Running:
      return "running";
    case StepResult::Success:
      return "success";
    case StepResult::Failure:
      return "failure";
    case StepResult::Fault:
      return "fault";
  }
  return "?";
}

InitResult init(ControllerCore& c, const Model& model, const Capacity& capacity,
                const Config& config, const Storage& storage) {
  const ModelCheck check = validate(model, capacity);
  if (!check.ok()) return InitResult{InitError::BadModel, check};
  const std::uint8_t pos_dims = model.dmp_count > 0 ? model.dmps[0].pos_dims : 0;
  if (!config_valid(config, pos_dims)) return InitResult{InitError::BadConfig, {}};
  if (storage.nodes == nullptr || storage.node_capacity < model.node_count ||
      (filter_enabled(model) && !filter_fits(storage.filter, model))) {
    return InitResult{InitError::BadStorage, {}};
  }
  // Field by field rather than from a ControllerCore temporary: nothing large on the stack.
  c.model = &model;
  c.config = config;
  c.dt = period_seconds(config.period_us);
  c.nodes = storage.nodes;
  c.trace = storage.trace;
  c.memo = storage.memo;
  if (c.memo != nullptr) forget(*c.memo);
  c.dmp_constants = prepare_dmps(c, storage);
  c.slot = ActionSlot{};
  c.pos_dims = pos_dims;
  c.has_orientation = model.dmp_count > 0 && model.dmps[0].has_orientation;
  c.started = false;
  c.playing = false;
  c.chain_index = 0;
  c.action = kNoAction;
  c.bt_countdown = 0;
  // ceil(end_hold / period) in 32-bit integers: both are at most 1e7.
  c.hold_cycles = (config.end_hold_us + config.period_us - 1) / config.period_us;
  c.hold_left = 0;
  c.cycle = 0;
  c.last_now_us = 0;
  c.have_clock = false;
  c.tree_reads_time = false;
  for (std::uint32_t i = 0; i < model.node_count; ++i) {
    c.tree_reads_time = c.tree_reads_time || model.nodes[i].kind == NodeKind::Timeout;
  }
  c.tree_ms = 0;
  c.tree_us_left = 0;
  c.root_status = Status::Idle;
  c.fault = Fault::None;
  c.filtering = filter_enabled(model);
  c.filter = storage.filter;
  reset_guard(c);
  reset(model, c.nodes);
  if (c.trace != nullptr) c.trace->clear();
  return InitResult{};
}

// The tree's millisecond clock: no 64-bit division on a 32-bit core, only a 32-bit division by
// a constant (a multiply). An elapsed time above 2^32 us (71 min) counts as that.
void advance_tree_clock(ControllerCore& c, std::uint64_t now_us) {
  if (!c.have_clock) return;  // the first reading starts the clock at 0
  const std::uint64_t elapsed = now_us - c.last_now_us;
  const std::uint32_t us =
      elapsed > 0xFFFF'FFFFu ? 0xFFFF'FFFFu : static_cast<std::uint32_t>(elapsed);
  const std::uint32_t left = c.tree_us_left + us % 1000u;
  c.tree_ms += us / 1000u + (left >= 1000u ? 1u : 0u);
  c.tree_us_left = left >= 1000u ? left - 1000u : left;
}

StepResult step(ControllerCore& c, const Inputs& in, Outputs& out) {
  std::uint8_t flags = kLimitHold;
  if (const Fault f = check_inputs(c, in); f != Fault::None) {
    enter_fault(c, f, in);
  } else if (c.hold_requested && c.fault == Fault::None) {
    enter_fault(c, Fault::External, in);
  } else if (c.fault != Fault::None) {
    flags = kLimitHold | safety_brake(c.safety, c.config.limits, c.pos_dims, c.dt);
  } else {
    if (!c.started) start_command(c, in);
    if (c.tree_reads_time) advance_tree_clock(c, in.now_us);
    // One test of `filtering` per cycle: an unguarded model pays a single branch.
    const real* features = in.features;
    if (c.filtering) {
      debounce(c.filter, *c.model, in.features, c.config.period_us);
      features = c.filter.value;
    }
    // A countdown, not cycle % divisor: the schedule stays regular across the counter's wrap.
    if (c.bt_countdown == 0) {
      const TickContext ctx = tick_context(c, features);
      // The memo skips a tick that would repeat the last one exactly (bt.hpp, tick_memo()).
      c.root_status = c.memo != nullptr ? tick_memo(*c.model, c.nodes, ctx, *c.memo)
                                        : tick(*c.model, c.nodes, ctx);
      c.bt_countdown = c.config.bt_divisor;
    }
    --c.bt_countdown;
    flags = run_motion(c, in);
  }
  c.last_now_us = in.now_us;
  c.have_clock = true;
  write_outputs(c, flags, out);
  ++c.cycle;
  return result_of(c);
}

void request_hold(ControllerCore& c) {
  c.hold_requested = true;
}

void clear_fault(ControllerCore& c) {
  c.fault = Fault::None;
  c.hold_requested = false;
  c.slot = ActionSlot{};
  c.playing = false;
  c.action = kNoAction;
  reset_guard(c);  // the scene may have changed while holding: start afresh from the next sample
}

}  // namespace btdmp::rt
