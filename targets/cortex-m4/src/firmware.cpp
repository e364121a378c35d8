// The controller firmware: the generated model (fw_model.hpp, btdmp_add_model NAME fw) behind the
// CAN protocol's controller node (rt/can_node.hpp), on the board's CAN port. Paced by SYNC frames
// (default) or by SysTick at 1 kHz (-DBTDMP_FIRMWARE_PACING=systick). Everything is static and
// constinit: no constructor runs at reset, nothing is allocated.
#include "board.hpp"
#include "btdmp/rt/can_node.hpp"
#include "btdmp/rt/controller.hpp"
#include "can_port.hpp"
#include "fw_model.hpp"
#include "port_status.hpp"
#include "startup.hpp"
#include "trace_storage.hpp"

using namespace btdmp;
namespace can = btdmp::rt::can;

namespace {

constinit rt::ControllerCore core{};
constinit rt::NodeState nodes[fw_capacity.nodes > 0 ? fw_capacity.nodes : 1]{};
constinit rt::FeatureFilterStorage<fw_capacity.features> filter{};
constinit can::ControllerNode node{};
constinit can::Outbox outbox{};
fw::PortStatus last_status{};

// A frame the port cannot take is counted (TxOverflow adds no frame; were it to, the loop would
// send it too). No Outbox on the stack: it is 868 bytes.
void flush(std::uint64_t now_us) {
  for (std::uint8_t i = 0; i < outbox.count; ++i) {
    if (!fw::port_send(outbox.frames[i]))
      can::node_event(node, can::NodeEvent::TxOverflow, now_us, outbox);
  }
  outbox.count = 0;
}

#ifdef BTDMP_FW_PACING_SYSTICK
void event(can::NodeEvent e, std::uint64_t now_us) {
  can::node_event(node, e, now_us, outbox);
  flush(now_us);
}
#endif

// The driver's counters go to the status frame, its state changes become node events
// (port_status.hpp).
void check_port(std::uint64_t now_us) {
  fw::report_port_status(node, fw::port_status(), last_status, now_us, outbox);
  flush(now_us);
}

[[noreturn]] void halt() {
  for (;;) asm volatile("wfi");
}

}  // namespace

// A fault exception: the node goes to Fault (TargetFault) and holds, and its last status and an
// EMCY go out by polling. No more cycles run, so no setpoint follows: the arm holds on its own
// setpoint timeout as well.
void btdmp::fw::on_fault() {
  if (node.core == nullptr) halt();  // before node_init: nothing to report
  node.node_fault = can::NodeFault::TargetFault;
  node.state = can::RunState::Fault;
  outbox.count = 0;
  can::node_shutdown(node, outbox);
  can::Frame emcy{};
  const can::EmcyMsg msg{0xFF00, 0x01, node_fault_code(node), node.counters.cycles};
  if (can::encode_emcy(node.config.link, can::Part::EmcyController, msg, emcy) ==
          can::CodecError::Ok &&
      outbox.count < can::Outbox::kCapacity)
    outbox.frames[outbox.count++] = emcy;
  for (std::uint8_t i = 0; i < outbox.count; ++i) fw::port_send(outbox.frames[i]);
  halt();
}

int main() {
  fw::board_init();
  can::NodeConfig config;
#ifdef BTDMP_FW_PACING_SYSTICK
  config.pacing = can::Pacing::FreeRunning;
#endif
  config.sync_timeout_us = fw::kBoardSyncTimeoutUs;
  config.link.bus = fw::kBoardBus;
  if (!fw::port_init(config.link)) halt();
  rt::Config rt_config;
  // The control period is the board's SYNC period (fw::kBoardCycleHz).
  rt_config.period_us = 1'000'000u / fw::kBoardCycleHz;
  rt_config.watchdog_us = BTDMP_FW_WATCHDOG_US;
  rt_config.end_hold_us = BTDMP_FW_END_HOLD_US;
  const rt::Storage storage{nodes,        fw_capacity.nodes, fw::trace_log<fw_capacity.trace>(),
                            nullptr,      nullptr,           0,
                            filter.view()};
  if (!rt::init(core, fw_model(), fw_capacity, rt_config, storage).ok()) halt();
  if (can::node_init(node, core, config) != can::NodeError::Ok) halt();
  std::uint32_t last_tick = fw::board_ticks();
  [[maybe_unused]] const std::uint32_t ticks_per_cycle = 1000u / fw::kBoardCycleHz;
  for (;;) {
    const std::uint64_t now = fw::board_micros();
    can::Frame frame;
    bool received = false;
    while (fw::port_receive(frame)) {
      can::node_receive(node, frame, now, outbox);
      flush(now);
      received = true;
    }
    check_port(now);
#ifdef BTDMP_FW_PACING_SYSTICK
    // One cycle per control period: kBoardCycleHz below SysTick's 1 kHz (500 Hz: every other
    // tick) runs a cycle every ticks_per_cycle ticks; a whole period late is a deadline miss.
    const std::uint32_t tick = fw::board_ticks();
    if (tick - last_tick >= ticks_per_cycle) {
      if (tick - last_tick >= 2 * ticks_per_cycle) event(can::NodeEvent::DeadlineMiss, now);
      last_tick = tick;
      can::node_cycle(node, now, outbox);
      flush(now);
    }
#else
    (void)last_tick;
#endif
    can::node_poll(node, now, outbox);
    flush(now);
#ifdef BTDMP_FW_INJECT_FAULT
    // The fault-path test image: an undefined instruction once the node has announced itself
    // (a UsageFault, escalated to HardFault since it is not enabled).
    asm volatile("udf #0");
#endif
    if (!received) fw::port_wait();
  }
}
