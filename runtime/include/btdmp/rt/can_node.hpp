// The controller's end of the CAN protocol (docs/can.md): frames in, one control cycle per SYNC
// (or per clock period), frames out. It owns the protocol state (E2E receiver, alive counters,
// classic-frame assembly, run state, node faults, status/heartbeat/EMCY schedule) and drives an
// rt::ControllerCore. The Linux daemon, the Cortex-M4F firmware and `btdmp replay` all run this
// one state machine; they differ only in how frames and time reach it. No OS, no heap.
//
//   node_init(node, core, config)                       once, after rt::init(core, ...) (or
//                                                       node_init(node, controller, config))
//   node_receive(node, frame, now_us, out)              every received frame (SYNC steps here)
//   node_cycle(node, now_us, out)                       free-running pacing: once per period
//   node_poll(node, now_us, out)                        often (heartbeat, SYNC/heartbeat timeouts)
//   node_event(node, event, now_us, out)                driver events: bus-off, link down, ...
//   node_shutdown(node, out)                            SIGINT / power-down: hold, last status
//
// Each call appends the frames to send to `out`; the target sends them in order.
#pragma once

#include <cstdint>

#include "btdmp/rt/can.hpp"
#include "btdmp/rt/controller.hpp"

namespace btdmp::rt::can {

enum class Pacing : std::uint8_t {
  Sync,         // one cycle per SYNC frame; the node's clock is SYNC count x period (bus time)
  FreeRunning,  // the target calls node_cycle() every period on its own clock
};

struct NodeConfig {
  Link link{};
  Pacing pacing = Pacing::Sync;
  std::uint8_t max_delta = 3;       // E2E: accepted alive-counter step (2 lost frames in a row)
  std::uint16_t status_every = 10;  // cycles between status messages (100 Hz at 1 kHz)
  std::uint32_t heartbeat_us = 100'000;  // own heartbeat period (CiA 301 producer time)
  // Faults when the arm's heartbeat has not been seen for this long; 0 = not monitored.
  std::uint32_t arm_heartbeat_timeout_us = 0;
  // Sync pacing: holds (NodeFault::SyncLost) when no SYNC came for this long (node clock =
  // the target's monotonic clock as passed to node_poll). 0 = not monitored.
  std::uint32_t sync_timeout_us = 50'000;
};

// Faults of the node beyond rt::Fault, reported in the status frame's fault field and in EMCY.
// rt::Fault values (1..) are passed through; node faults start at 0x40 so the two never clash.
enum class NodeFault : std::uint8_t {
  None = 0,
  SyncLost = 0x40,   // sync pacing: no SYNC within sync_timeout_us
  ArmHeartbeatLost,  // the arm's heartbeat stopped
  ArmEmergency,      // the arm sent an EMCY with a non-zero error code
  BusOff,            // the CAN controller went bus-off
  LinkDown,          // the interface went down (or the driver reported it lost)
  EStop,             // an e-stop command; cleared by ResetFault like any fault
  TargetFault,       // the target reported a fault of its own (e.g. a hard fault handler)
};

const char* to_string(NodeFault fault);

// A short, stable identifier for reports and logs ("sync-lost"), as rt::short_name(Fault).
constexpr const char* short_name(NodeFault fault) {
  switch (fault) {
    case NodeFault::None:
      return "none";
    case NodeFault::SyncLost:
      return "sync-lost";
    case NodeFault::ArmHeartbeatLost:
      return "arm-heartbeat-lost";
    case NodeFault::ArmEmergency:
      return "arm-emergency";
    case NodeFault::BusOff:
      return "bus-off";
    case NodeFault::LinkDown:
      return "link-down";
    case NodeFault::EStop:
      return "e-stop";
    case NodeFault::TargetFault:
      return "target-fault";
  }
  return "unknown";
}

// What a driver tells the node.
enum class NodeEvent : std::uint8_t {
  BusOff,
  ErrorPassive,  // counted and reported; no hold
  ErrorActive,   // back from error-passive or bus-off recovery
  LinkDown,
  LinkUp,
  TxOverflow,    // a frame could not be queued (e.g. ENOBUFS); counted
  RxOverflow,    // the driver lost received frames; counted
  DeadlineMiss,  // free-running: a period was missed; counted, saturating in the status
};

// The frames one call produces. The most any call makes is 9: a classic setpoint (4 frames), an
// EMCY and a status (4); a command that raises a fault makes an EMCY and two statuses (9); a poll
// makes a boot-up and a heartbeat, then an EMCY and a status (7). A target sends them, then
// resets `count`. `dropped` counts frames that found it full (none, unless a target calls twice
// without sending: tests/can/test_can_node.cpp checks every call).
struct Outbox {
  static constexpr std::uint8_t kCapacity = 9;
  Frame frames[kCapacity];
  std::uint8_t count = 0;
  std::uint8_t dropped = 0;
};

struct NodeCounters {
  std::uint32_t cycles;         // control cycles run (SYNCs acted on, or node_cycle calls)
  std::uint32_t setpoints;      // setpoint messages sent
  std::uint32_t commands;       // commands accepted
  std::uint32_t refused;        // commands refused (hash mismatch, wrong state, out of sequence)
  std::uint32_t tx_overflow;    // NodeEvent::TxOverflow
  std::uint32_t rx_overflow;    // NodeEvent::RxOverflow
  std::uint32_t error_passive;  // NodeEvent::ErrorPassive
  std::uint32_t bus_off;        // NodeEvent::BusOff
  std::uint32_t deadline_misses;
};

// All members have constant initialisers: a ControllerNode can be constinit beside its Controller.
struct ControllerNode {
  ControllerCore* core = nullptr;
  NodeConfig config{};
  Receiver rx{};
  TxState tx{};
  Assembler feedback_parts{};
  FeedbackMsg feedback_building{};
  FeedbackMsg feedback{};  // the last complete feedback
  FeaturesMsg features{};
  bool have_feedback = false;
  std::uint64_t feedback_stamp_us = 0;  // node time the last complete feedback arrived
  std::uint64_t clock_us = 0;           // node time: SYNC count x period, or the target's clock
  std::uint64_t last_sync_seen_us = 0;  // target clock at the last SYNC (sync timeout)
  bool sync_seen = false;
  bool announced = false;               // the boot-up heartbeat has been sent
  std::uint64_t last_heartbeat_us = 0;  // target clock of our last heartbeat
  std::uint64_t arm_heartbeat_us = 0;   // target clock of the arm's last heartbeat
  bool arm_heartbeat_seen = false;
  RunState state = RunState::Stopped;
  RunState resume_state = RunState::Stopped;  // where ResetFault returns to
  NodeFault node_fault = NodeFault::None;
  std::uint8_t reported_fault = 0;  // fault code of the last EMCY sent (0 = none/cleared)
  std::uint16_t status_countdown = 0;
  Outputs last{};  // the last cycle's outputs (what the status frame reports)
  // The CAN controller's error state (from BusOff / ErrorPassive / ErrorActive events) and
  // counters (node_error_counters), reported in StatusBus.
  BusCounters bus{};
  NodeCounters counters{};
};

enum class NodeError : std::uint8_t {
  Ok = 0,
  BadLink,       // node ids outside 1..63 or equal
  BadConfig,     // max_delta outside 1..7, status_every 0, heartbeat_us 0
  NoModel,       // the core has not been through a successful rt::init()
  ModelTooWide,  // more pose dims than the wire carries (3), or more features than its bits
};

const char* to_string(NodeError error);

NodeError node_init(ControllerNode& node, ControllerCore& core, const NodeConfig& config);

// The same for a Controller<C>, whose core is not writable from outside: only a node may drive it.
struct NodeAccess {
  template <Capacity C>
  static ControllerCore& core(Controller<C>& controller) {
    return controller.core_;
  }
};
template <Capacity C>
NodeError node_init(ControllerNode& node, Controller<C>& controller, const NodeConfig& config) {
  return node_init(node, NodeAccess::core(controller), config);
}
void node_receive(ControllerNode& node, const Frame& frame, std::uint64_t now_us, Outbox& out);
void node_cycle(ControllerNode& node, std::uint64_t now_us, Outbox& out);
void node_poll(ControllerNode& node, std::uint64_t now_us, Outbox& out);
void node_event(ControllerNode& node, NodeEvent event, std::uint64_t now_us, Outbox& out);
void node_shutdown(ControllerNode& node, Outbox& out);
// The driver's transmit and receive error counters (bxCAN ESR.TEC/REC, SocketCAN CAN_ERR_CNT),
// for the next status; a target whose driver has none never calls it (counters_valid false).
void node_error_counters(ControllerNode& node, std::uint8_t tec, std::uint8_t rec);

// True when the last command is at rest (zero velocity): after node_shutdown() the target keeps
// running cycles until this holds, so the arm is left holding, not moving.
bool node_at_rest(const ControllerNode& node);

// The fault code the status frame and EMCY carry: the node fault if any, else the rt::Fault.
std::uint8_t node_fault_code(const ControllerNode& node);

}  // namespace btdmp::rt::can
