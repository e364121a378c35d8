// The controller node: docs/can.md, "The controller node", says what it does in each state.
#include "btdmp/rt/can_node.hpp"

#include <cstring>

namespace btdmp::rt::can {
namespace {

// CiA 301 emergency error codes.
constexpr std::uint16_t kEmcyReset = 0x0000;
constexpr std::uint16_t kEmcyGeneric = 0x1000;
constexpr std::uint16_t kEmcyCommunication = 0x8100;
constexpr std::uint16_t kEmcyHeartbeat = 0x8130;
constexpr std::uint16_t kEmcyBusOff = 0x8140;
constexpr std::uint16_t kEmcyDevice = 0xFF00;
constexpr std::uint8_t kErrorRegisterGeneric = 0x01;
constexpr std::uint8_t kErrorRegisterCommunication = 0x10;

void push(Outbox& out, const Frame& frame) {
  if (out.count < Outbox::kCapacity) {
    out.frames[out.count++] = frame;
  } else if (out.dropped < 255) {
    ++out.dropped;
  }
}

void push(Outbox& out, const FrameSet& set) {
  for (std::uint8_t i = 0; i < set.count; ++i) push(out, set.frames[i]);
}

bool holding_fault(RunState s) {
  return s == RunState::Fault || s == RunState::EStop;
}

std::uint16_t emcy_code(std::uint8_t fault) {
  switch (static_cast<NodeFault>(fault)) {
    case NodeFault::SyncLost:
    case NodeFault::LinkDown:
      return kEmcyCommunication;
    case NodeFault::ArmHeartbeatLost:
      return kEmcyHeartbeat;
    case NodeFault::BusOff:
      return kEmcyBusOff;
    case NodeFault::ArmEmergency:
    case NodeFault::EStop:
    case NodeFault::TargetFault:
      return kEmcyDevice;
    case NodeFault::None:
      break;
  }
  return fault == 0 ? kEmcyReset : kEmcyGeneric;  // an rt::Fault
}

// One EMCY per new fault code, and the CiA 301 "error reset" EMCY when the fault clears.
void report_fault(ControllerNode& n, Outbox& out) {
  const std::uint8_t code = node_fault_code(n);
  if (code == n.reported_fault) return;
  n.reported_fault = code;
  const std::uint16_t emcy = emcy_code(code);
  const std::uint8_t reg = code == 0 ? 0
                           : emcy == kEmcyGeneric || emcy == kEmcyDevice
                               ? kErrorRegisterGeneric
                               : kErrorRegisterCommunication;
  Frame f{};
  if (encode_emcy(n.config.link, Part::EmcyController, EmcyMsg{emcy, reg, code, n.counters.cycles},
                  f) == CodecError::Ok) {
    push(out, f);
  }
}

std::uint16_t wire_index(std::uint16_t index) {
  return index > kWireIndexMax ? kWireNone : index;
}

void send_status(ControllerNode& n, Outbox& out) {
  StatusMsg s{};
  s.state = n.state;
  s.root_status = static_cast<std::uint8_t>(n.last.status);
  s.fault = node_fault_code(n);
  s.limited = n.last.limited;
  s.active_node = wire_index(n.last.active_node);
  s.active_action = wire_index(n.last.active_action);
  s.active_dmp = wire_index(n.last.active_dmp);
  s.cycle = n.counters.cycles;
  s.deadline_misses = n.counters.deadline_misses > 255
                          ? 255
                          : static_cast<std::uint8_t>(n.counters.deadline_misses);
  s.model_hash = n.core->model->hash & kHashMask;
  s.bus = n.bus;
  FrameSet set{};
  if (encode_status(n.config.link, s, n.tx, set) == CodecError::Ok) push(out, set);
}

// A node fault holds the arm: the controller brakes to rest on its next cycle.
void raise(ControllerNode& n, NodeFault fault, Outbox& out) {
  if (n.node_fault == NodeFault::None) n.node_fault = fault;
  if (!holding_fault(n.state)) n.resume_state = n.state;
  n.state = fault == NodeFault::EStop ? RunState::EStop : RunState::Fault;
  request_hold(*n.core);
  report_fault(n, out);
  send_status(n, out);
}

void fill_inputs(const ControllerNode& n, Inputs& in) {
  in.now_us = n.clock_us;
  in.stamp_us = n.have_feedback ? n.feedback_stamp_us : 0;
  const std::uint8_t dims = n.core->pos_dims;
  for (std::uint8_t i = 0; i < dims; ++i) in.position[i] = n.feedback.position[i];
  std::memcpy(in.quaternion, n.feedback.quaternion, sizeof in.quaternion);
  const std::uint16_t count = n.core->model->feature_count;
  for (std::uint16_t i = 0; i < count; ++i) in.features[i] = real((n.features.bits >> i) & 1u);
}

void send_setpoint(ControllerNode& n, Outbox& out) {
  SetpointMsg m{};
  const std::uint8_t dims = n.core->pos_dims;
  for (std::uint8_t i = 0; i < dims; ++i) {
    m.position[i] = n.last.position[i];
    m.velocity[i] = n.last.velocity[i];
  }
  std::memcpy(m.quaternion, n.last.quaternion, sizeof m.quaternion);
  std::memcpy(m.angular_velocity, n.last.angular_velocity, sizeof m.angular_velocity);
  FrameSet set{};
  // The safety monitor keeps the command inside the workspace box the wire covers; a value the
  // codec still refuses is a target fault, not a frame with a saturated command.
  if (encode_setpoint(n.config.link, m, n.tx, set) != CodecError::Ok) {
    raise(n, NodeFault::TargetFault, out);
    return;
  }
  push(out, set);
  ++n.counters.setpoints;
}

// One control cycle at node time clock_us. Stopped sends no setpoint (the arm holds by itself);
// every other state steps the controller, which brakes to rest while a hold is latched.
void run_cycle(ControllerNode& n, Outbox& out) {
  ++n.counters.cycles;
  if (n.state != RunState::Stopped) {
    Inputs in{};
    fill_inputs(n, in);
    const StepResult r = step(*n.core, in, n.last);
    if (r == StepResult::Fault && n.state == RunState::Running) {
      n.resume_state = RunState::Running;
      n.state = RunState::Fault;
    }
    send_setpoint(n, out);
    report_fault(n, out);
  }
  if (n.status_countdown == 0) {
    send_status(n, out);
    n.status_countdown = n.config.status_every;
  }
  --n.status_countdown;
}

bool start(ControllerNode& n, std::uint64_t hash) {
  const bool startable = n.state == RunState::Stopped || n.state == RunState::Hold;
  if (!startable || !n.have_feedback || !model_hash_matches(hash, n.core->model->hash))
    return false;
  clear_fault(*n.core);  // a Hold is a latched Fault::External
  n.state = RunState::Running;
  // The periodic status counts from here (cycles status_every, 2 status_every, ... of the run), so
  // its phase in a run does not depend on how many SYNCs came before the Start.
  n.status_countdown = static_cast<std::uint16_t>(n.config.status_every - 1);
  return true;
}

bool stop(ControllerNode& n) {
  if (n.state != RunState::Running) return false;
  n.state = RunState::Hold;
  request_hold(*n.core);
  return true;
}

bool reset_fault(ControllerNode& n, Outbox& out) {
  if (!holding_fault(n.state)) return false;
  const bool was_estop = n.state == RunState::EStop;
  n.node_fault = NodeFault::None;
  n.state = was_estop ? RunState::Hold : n.resume_state;  // an e-stop never resumes motion
  if (n.state != RunState::Hold) clear_fault(*n.core);
  receiver_resync(n.rx);
  report_fault(n, out);
  return true;
}

void handle_command(ControllerNode& n, const CommandMsg& cmd, Outbox& out) {
  bool ok = false;
  switch (cmd.command) {
    case CommandCode::Start:
      ok = start(n, cmd.model_hash);
      break;
    case CommandCode::Stop:
      ok = stop(n);
      break;
    case CommandCode::EStop:
      raise(n, NodeFault::EStop, out);
      ok = true;
      break;
    case CommandCode::ResetFault:
      ok = reset_fault(n, out);
      break;
  }
  ++(ok ? n.counters.commands : n.counters.refused);
  send_status(n, out);  // the sender sees the outcome at once
}

// An e-stop is honoured even out of sequence (a restarted sender's first frame): stopping is safe
// to replay. Its id, length and CRC must still be right.
bool is_estop(const ControllerNode& n, const Frame& frame, RxResult r) {
  if (r != RxResult::WrongSequence && r != RxResult::Repeated) return false;
  CommandMsg cmd{};
  return decode_command(n.config.link, frame, cmd) == CodecError::Ok &&
         cmd.command == CommandCode::EStop;
}

void on_sync(ControllerNode& n, std::uint64_t now_us, Outbox& out) {
  n.last_sync_seen_us = now_us;
  n.sync_seen = true;
  if (n.config.pacing != Pacing::Sync) return;
  n.clock_us += n.core->config.period_us;
  run_cycle(n, out);
}

void on_feedback(ControllerNode& n, const Frame& frame, Part part) {
  if (decode_feedback(n.config.link, frame, n.feedback_building) != CodecError::Ok) return;
  if (!assembler_add(n.feedback_parts, part, e2e_counter(part_spec(n.config.link, part), frame)))
    return;
  n.feedback = n.feedback_building;
  n.have_feedback = true;
  n.feedback_stamp_us = n.clock_us;
}

void on_accepted(ControllerNode& n, const Frame& frame, Part part, std::uint64_t now_us,
                 Outbox& out) {
  const Link& link = n.config.link;
  switch (part) {
    case Part::Sync:
      on_sync(n, now_us, out);
      break;
    case Part::FeedbackFd:
    case Part::FeedbackPosition:
    case Part::FeedbackOrientation:
      on_feedback(n, frame, part);
      break;
    case Part::FeaturesFd:
    case Part::FeaturesClassic:
      decode_features(link, frame, n.features);
      break;
    case Part::Command: {
      CommandMsg cmd{};
      if (decode_command(link, frame, cmd) != CodecError::Ok) break;
      const RunState before = n.state;
      handle_command(n, cmd, out);
      // The SYNC timeout runs while moving: SYNCs that paused while stopped or holding (an arm
      // in lockstep waits for the Start's answer) are no fault once a Start or reset resumes.
      if (before != RunState::Running && n.state == RunState::Running) n.last_sync_seen_us = now_us;
      break;
    }
    case Part::HeartbeatArm:
      n.arm_heartbeat_us = now_us;
      n.arm_heartbeat_seen = true;
      break;
    case Part::EmcyArm: {
      EmcyMsg e{};
      if (decode_emcy(link, frame, e) == CodecError::Ok && e.code != kEmcyReset)
        raise(n, NodeFault::ArmEmergency, out);
      break;
    }
    default:
      break;  // not in the controller's receive set: receive() rejected it already
  }
}

void send_heartbeat(ControllerNode& n, Outbox& out) {
  const NmtState nmt =
      n.state == RunState::Running ? NmtState::Operational : NmtState::PreOperational;
  Frame f{};
  if (encode_heartbeat(n.config.link, Part::HeartbeatController, nmt, f) == CodecError::Ok)
    push(out, f);
}

}  // namespace

NodeError node_init(ControllerNode& n, ControllerCore& core, const NodeConfig& config) {
  if (!link_valid(config.link)) return NodeError::BadLink;
  if (config.max_delta < 1 || config.max_delta > 7 || config.status_every == 0 ||
      config.heartbeat_us == 0) {
    return NodeError::BadConfig;
  }
  if (core.model == nullptr) return NodeError::NoModel;
  const std::uint8_t bits = config.link.bus == Bus::Fd ? kFdFeatureBits : kClassicFeatureBits;
  if (core.pos_dims > kWirePosDims || core.model->feature_count > bits)
    return NodeError::ModelTooWide;
  n = ControllerNode{};
  n.core = &core;
  n.config = config;
  receiver_init(n.rx, config.link, Role::Controller, config.max_delta);
  assembler_init(n.feedback_parts, feedback_parts(config.link));
  n.feedback.quaternion[0] = 1;
  n.feedback_building.quaternion[0] = 1;
  return NodeError::Ok;
}

void node_receive(ControllerNode& n, const Frame& frame, std::uint64_t now_us, Outbox& out) {
  // Free-running: the node's clock is the target's, so feedback is stamped with its arrival time
  // (the last cycle's time is 0 before the first cycle: that feedback would be stale at once).
  if (n.config.pacing == Pacing::FreeRunning && now_us > n.clock_us) n.clock_us = now_us;
  Part part = Part::Count_;
  const RxResult r = receive(n.rx, frame, &part);
  if (rx_accepted(r)) {
    on_accepted(n, frame, part, now_us, out);
  } else if (is_estop(n, frame, r)) {
    handle_command(n, CommandMsg{CommandCode::EStop, 0}, out);
  }
}

void node_cycle(ControllerNode& n, std::uint64_t now_us, Outbox& out) {
  if (n.config.pacing != Pacing::FreeRunning) return;
  n.clock_us = now_us;
  run_cycle(n, out);
}

void node_poll(ControllerNode& n, std::uint64_t now_us, Outbox& out) {
  if (!n.announced) {  // CiA 301: the boot-up message first
    Frame f{};
    if (encode_heartbeat(n.config.link, Part::HeartbeatController, NmtState::BootUp, f) ==
        CodecError::Ok)
      push(out, f);
    n.announced = true;
    n.last_heartbeat_us = now_us - n.config.heartbeat_us;  // and a heartbeat right after
  }
  if (now_us - n.last_heartbeat_us >= n.config.heartbeat_us) {
    send_heartbeat(n, out);
    n.last_heartbeat_us = now_us;
  }
  if (n.state != RunState::Running) return;
  const NodeConfig& c = n.config;
  if (c.pacing == Pacing::Sync && c.sync_timeout_us > 0 && n.sync_seen &&
      now_us - n.last_sync_seen_us > c.sync_timeout_us) {
    raise(n, NodeFault::SyncLost, out);
  } else if (c.arm_heartbeat_timeout_us > 0 && n.arm_heartbeat_seen &&
             now_us - n.arm_heartbeat_us > c.arm_heartbeat_timeout_us) {
    raise(n, NodeFault::ArmHeartbeatLost, out);
  }
}

void node_error_counters(ControllerNode& n, std::uint8_t tec, std::uint8_t rec) {
  n.bus.counters_valid = true;
  n.bus.tec = tec;
  n.bus.rec = rec;
}

void node_event(ControllerNode& n, NodeEvent event, std::uint64_t, Outbox& out) {
  switch (event) {
    case NodeEvent::BusOff:
      ++n.counters.bus_off;
      n.bus.state = BusState::BusOff;
      receiver_resync(n.rx);
      raise(n, NodeFault::BusOff, out);
      break;
    case NodeEvent::LinkDown:
      receiver_resync(n.rx);
      raise(n, NodeFault::LinkDown, out);
      break;
    case NodeEvent::ErrorPassive:
      ++n.counters.error_passive;
      n.bus.state = BusState::ErrorPassive;
      break;
    case NodeEvent::ErrorActive:
      n.bus.state = BusState::ErrorActive;
      break;  // the fault stays latched until a ResetFault command
    case NodeEvent::LinkUp:
      break;  // the fault stays latched until a ResetFault command
    case NodeEvent::TxOverflow:
      ++n.counters.tx_overflow;
      break;
    case NodeEvent::RxOverflow:
      ++n.counters.rx_overflow;
      break;
    case NodeEvent::DeadlineMiss:
      ++n.counters.deadline_misses;
      break;
  }
}

void node_shutdown(ControllerNode& n, Outbox& out) {
  if (n.state == RunState::Running) n.state = RunState::Hold;
  request_hold(*n.core);
  send_status(n, out);
}

bool node_at_rest(const ControllerNode& n) {
  if (n.state == RunState::Stopped) return true;
  for (std::uint8_t i = 0; i < n.core->pos_dims; ++i)
    if (n.last.velocity[i] != 0) return false;
  for (real w : n.last.angular_velocity)
    if (w != 0) return false;
  return true;
}

std::uint8_t node_fault_code(const ControllerNode& n) {
  if (n.node_fault != NodeFault::None) return static_cast<std::uint8_t>(n.node_fault);
  if (n.state == RunState::Hold || n.state == RunState::Stopped) return 0;  // a requested hold
  return static_cast<std::uint8_t>(n.core->fault);
}

const char* to_string(NodeFault fault) {
  switch (fault) {
    case NodeFault::None:
      return "none";
    case NodeFault::SyncLost:
      return "no SYNC within the sync timeout";
    case NodeFault::ArmHeartbeatLost:
      return "the arm's heartbeat stopped";
    case NodeFault::ArmEmergency:
      return "the arm sent an emergency message";
    case NodeFault::BusOff:
      return "CAN controller bus-off";
    case NodeFault::LinkDown:
      return "CAN interface down";
    case NodeFault::EStop:
      return "emergency stop commanded";
    case NodeFault::TargetFault:
      return "target fault";
  }
  return "unknown node fault";
}

const char* to_string(NodeError error) {
  switch (error) {
    case NodeError::Ok:
      return "ok";
    case NodeError::BadLink:
      return "node ids outside 1..63 or equal";
    case NodeError::BadConfig:
      return "max_delta outside 1..7, status_every 0 or heartbeat_us 0";
    case NodeError::NoModel:
      return "the controller has no model (rt::init first)";
    case NodeError::ModelTooWide:
      return "the model has more pose dims or features than the CAN frames carry";
  }
  return "unknown node error";
}

}  // namespace btdmp::rt::can
