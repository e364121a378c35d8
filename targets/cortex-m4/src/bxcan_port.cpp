// The CAN port on the STM32F446RE: CAN1 (0x40006400) through the register-level driver.
#include "bxcan.hpp"
#include "can_port.hpp"

namespace btdmp::fw {

namespace {

// Volatile loads and stores into the peripheral's register block.
struct Mmio {
  std::uintptr_t base;
  std::uint32_t read(bxcan::Reg r) { return *reinterpret_cast<volatile std::uint32_t*>(base + r); }
  void write(bxcan::Reg r, std::uint32_t v) {
    *reinterpret_cast<volatile std::uint32_t*>(base + r) = v;
  }
};

Mmio can1{0x40006400};
bxcan::Counters counters;

}  // namespace

bool port_init(const rt::can::Link& link) {
  return bxcan::init(can1, link);
}

bool port_send(const rt::can::Frame& frame) {
  return bxcan::send(can1, frame);
}

bool port_receive(rt::can::Frame& frame) {
  return bxcan::receive(can1, frame, counters);
}

void port_wait() {}

PortStatus port_status() {
  return bxcan::port_status(can1, counters);
}

}  // namespace btdmp::fw
