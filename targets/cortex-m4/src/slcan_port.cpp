// The CAN port on QEMU mps2-an386: SLCAN lines over UART0, a CMSDK APB UART at 0x40004000
// (ARM DDI 0479, "UART"; QEMU hw/char/cmsdk-apb-uart.c). QEMU has no CAN controller on any
// Cortex-M board; the host peer (btdmp armsim --slcan, or the ctest's peer) speaks SLCAN on the
// socket QEMU wires to the UART.
//
// The main loop reads the UART itself, one character per wake-up. Draining it into a ring in
// the RX interrupt instead was measured to make no difference in QEMU (docs/porting.md: the
// cost is QEMU's main-loop round trip per character) and would cost RAM the 5 KiB budget does
// not have; on a real CMSDK UART at a high baud rate a ring would be needed to ride out a
// control cycle.
#include "btdmp/rt/slcan.hpp"
#include "can_port.hpp"

namespace btdmp::fw {

namespace {

struct CmsdkUart {
  volatile std::uint32_t data;
  volatile std::uint32_t state;  // bit 0 TX full, bit 1 RX full, bit 2 TX overrun, bit 3 RX overrun
  volatile std::uint32_t ctrl;   // bit 0 TX enable, bit 1 RX enable
  volatile std::uint32_t intstatus;
  volatile std::uint32_t bauddiv;
};
constexpr std::uint32_t kTxFull = 1u << 0, kRxFull = 1u << 1, kRxOverrun = 1u << 3;
constexpr std::uint32_t kCtrlTxRx = 0x3, kCtrlRxInterrupt = 1u << 3, kIntRx = 1u << 1;
volatile std::uint32_t& nvic_iser0() {
  return *reinterpret_cast<volatile std::uint32_t*>(0xE000E100);
}
CmsdkUart& uart0() {
  return *reinterpret_cast<CmsdkUart*>(0x40004000);
}

rt::slcan::Decoder decoder;
std::uint32_t uart_overruns = 0;

}  // namespace

bool port_init(const rt::can::Link&) {
  uart0().bauddiv = 16;  // the smallest divisor the UART accepts; QEMU ignores the rate
  uart0().ctrl = kCtrlTxRx | kCtrlRxInterrupt;
  nvic_iser0() = 1u << 0;  // UART0 RX is IRQ 0 on mps2-an386 (QEMU hw/arm/mps2.c)
  return true;
}

bool port_send(const rt::can::Frame& frame) {
  char line[rt::slcan::kMaxLine];
  const std::size_t n = rt::slcan::encode(frame, line, sizeof line);
  if (n == 0) return false;
  for (std::size_t i = 0; i < n; ++i) {
    while (uart0().state & kTxFull) {
    }
    uart0().data = static_cast<std::uint8_t>(line[i]);
  }
  return true;
}

bool port_receive(rt::can::Frame& frame) {
  while (uart0().state & kRxFull) {
    const char c = static_cast<char>(uart0().data & 0xFF);
    if (rt::slcan::feed(decoder, c, frame) == rt::slcan::Result::Frame) return true;
  }
  if (uart0().state & kRxOverrun) {
    uart0().state = kRxOverrun;  // write 1 to clear
    ++uart_overruns;
  }
  return false;
}

// Interrupts masked between the check and WFI: a character arriving in between leaves the
// interrupt pending, and WFI returns at once.
void port_wait() {
  asm volatile("cpsid i" ::: "memory");
  if (!(uart0().state & kRxFull)) asm volatile("wfi" ::: "memory");
  asm volatile("cpsie i" ::: "memory");
}

PortStatus port_status() {
  PortStatus s;
  s.rx_overruns = uart_overruns + decoder.errors;  // a malformed line is a lost frame
  return s;
}

}  // namespace btdmp::fw

// The RX interrupt only wakes the core: clear it; the main loop reads the character.
extern "C" void Irq0_Handler() {
  btdmp::fw::uart0().intstatus = btdmp::fw::kIntRx;
}
