// The CAN port on QEMU mps2-an386: SLCAN lines over UART0, a CMSDK APB UART at 0x40004000
// (ARM DDI 0479, "UART"; QEMU hw/char/cmsdk-apb-uart.c). QEMU has no CAN controller on any
// Cortex-M board; the host peer (btdmp armsim --slcan, or the ctest's peer) speaks SLCAN on the
// socket QEMU wires to the UART.
//
// Receive is interrupt driven: the UART holds one character (QEMU takes the next from the socket
// only once RXFULL is clear, one main-loop round trip per character), so the RX interrupt
// (IRQ 0) moves each character into a ring at once, and the main loop sleeps until a whole line
// is in the ring instead of waking, and touching the UART's registers, once per character.
#include <cstddef>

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

// Single producer (the ISR), single consumer (the main loop) on one core: each side writes only
// its own index, and an aligned 32-bit store is atomic. 512 characters: armsim sends a cycle's
// frames (at most ~100 characters on CAN FD) and waits for the setpoint before the next.
constexpr std::uint32_t kRing = 512;
static_assert((kRing & (kRing - 1)) == 0, "the indices wrap by masking");
struct RxRing {
  char chars[kRing];
  volatile std::uint32_t head;     // written by the ISR
  volatile std::uint32_t tail;     // written by the main loop
  volatile std::uint32_t lines;    // '\r' received (ISR), mod 2^32
  std::uint32_t lines_taken;       // '\r' consumed (main loop)
  volatile std::uint32_t dropped;  // characters lost: ring full or UART overrun (ISR)
};
RxRing ring{};

rt::slcan::Decoder decoder;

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

// Feeds the ring's characters to the decoder up to the first complete frame.
bool port_receive(rt::can::Frame& frame) {
  std::uint32_t tail = ring.tail;
  const std::uint32_t head = ring.head;
  bool got = false;
  while (tail != head && !got) {
    const char c = ring.chars[tail % kRing];
    ++tail;
    if (c == '\r') ++ring.lines_taken;
    got = rt::slcan::feed(decoder, c, frame) == rt::slcan::Result::Frame;
  }
  asm volatile("" ::: "memory");  // the character is read before the ISR may reuse its slot
  ring.tail = tail;
  return got;
}

// Interrupts masked between the check and WFI: a character arriving in between leaves the
// interrupt pending, and WFI returns at once. Sleeps again while only part of a line is there
// (the ISR woke the core for one character); SysTick wakes it too, so the loop's clock and
// node_poll still run at least once a millisecond.
void port_wait() {
  asm volatile("cpsid i" ::: "memory");
  if (ring.lines == ring.lines_taken) asm volatile("wfi" ::: "memory");
  asm volatile("cpsie i" ::: "memory");
}

PortStatus port_status() {
  PortStatus s;
  s.rx_overruns = ring.dropped + decoder.errors;  // a malformed line is a lost frame
  return s;
}

}  // namespace btdmp::fw

// UART0 RX: clear the interrupt first, then drain, so that a character arriving while the
// handler runs either is read here or raises the interrupt again.
extern "C" void Irq0_Handler() {
  using namespace btdmp::fw;
  uart0().intstatus = kIntRx;
  std::uint32_t head = ring.head;
  for (;;) {
    const std::uint32_t state = uart0().state;
    if (state & kRxOverrun) {
      uart0().state = kRxOverrun;  // write 1 to clear
      ring.dropped = ring.dropped + 1;
    }
    if (!(state & kRxFull)) break;
    const char c = static_cast<char>(uart0().data & 0xFF);
    if (head - ring.tail == kRing) {
      ring.dropped = ring.dropped + 1;
      continue;
    }
    ring.chars[head % kRing] = c;
    ++head;
    asm volatile("" ::: "memory");  // the character is stored before head publishes it
    ring.head = head;
    if (c == '\r') ring.lines = ring.lines + 1;
  }
}
