// The CAN driver interface the firmware runs on, the same for bxCAN (STM32F4, src/bxcan_port.cpp)
// and SLCAN over a UART (QEMU mps2-an386, src/slcan_port.cpp): polled, non-blocking, frames as
// rt::can::Frame. The firmware turns status changes into node events (bus-off, error-passive,
// overruns).
#pragma once

#include <cstdint>

#include "btdmp/rt/can.hpp"

namespace btdmp::fw {

struct PortStatus {
  bool has_error_counters = false;  // the port has a CAN controller's counters (bxCAN; not SLCAN)
  std::uint8_t tec = 0;             // transmit error counter (bxCAN ESR.TEC; 0 on SLCAN)
  std::uint8_t rec = 0;             // receive error counter (ESR.REC)
  bool error_passive = false;
  bool bus_off = false;
  std::uint32_t rx_overruns = 0;  // frames lost on receive (FIFO overrun, UART overrun, bad line)
};

// Sets the port up for the link's receive set (acceptance filters on bxCAN); false on failure.
bool port_init(const rt::can::Link& link);
// Queues one frame; false when there is no room (a TX overflow for the node).
bool port_send(const rt::can::Frame& frame);
// The next received frame, if any.
bool port_receive(rt::can::Frame& frame);
PortStatus port_status();
// Sleeps until a frame may have arrived or the next SysTick (SLCAN: WFI on the UART's RX
// interrupt, which keeps QEMU's emulated CPU from spinning on the UART); returns at once where
// the port is polled (bxCAN).
void port_wait();

}  // namespace btdmp::fw
