// What the CAN port's status tells the controller node: its error counters for the status
// frame (StatusBus) and its state changes as node events (bus-off holds the arm, error-passive is
// counted, overruns are counted). Shared by the firmware (firmware.cpp) and its host tests
// (tests/cortex-m4), so the tests run the code that reaches the wire.
#pragma once

#include <cstdint>

#include "btdmp/rt/can_node.hpp"
#include "can_port.hpp"

namespace btdmp::fw {

// `last` is the status of the previous call (default-constructed before the first). Adds at
// most an EMCY and a status (bus-off) to `out`.
inline void report_port_status(rt::can::ControllerNode& node, const PortStatus& s, PortStatus& last,
                               std::uint64_t now_us, rt::can::Outbox& out) {
  namespace can = rt::can;
  // Counters first, so that the status a bus-off sends at once carries them. A driver with
  // counters knows its state: error-active from its first report unless the events below
  // say otherwise.
  if (s.has_error_counters) {
    can::node_error_counters(node, s.tec, s.rec);
    if (node.bus.state == can::BusState::NotReported)
      can::node_event(node, can::NodeEvent::ErrorActive, now_us, out);
  }
  if (s.bus_off && !last.bus_off) can::node_event(node, can::NodeEvent::BusOff, now_us, out);
  if (s.error_passive && !last.error_passive)
    can::node_event(node, can::NodeEvent::ErrorPassive, now_us, out);
  if ((!s.error_passive && last.error_passive) || (!s.bus_off && last.bus_off))
    can::node_event(node, can::NodeEvent::ErrorActive, now_us, out);
  if (s.rx_overruns != last.rx_overruns)
    can::node_event(node, can::NodeEvent::RxOverflow, now_us, out);
  last = s;
}

}  // namespace btdmp::fw
