// The 1 kHz tick and the microsecond clock on top of it.
#include "systick.hpp"

#include "board.hpp"

namespace {

struct SysTickRegs {
  volatile std::uint32_t ctrl, load, val, calib;
};
SysTickRegs& systick() {
  return *reinterpret_cast<SysTickRegs*>(0xE000E010);
}
volatile std::uint32_t ticks = 0;
std::uint32_t cycles_per_us = 1;

}  // namespace

extern "C" void SysTick_Handler() {
  ticks = ticks + 1;
}

namespace btdmp::fw {

void systick_start(std::uint32_t cpu_hz) {
  cycles_per_us = cpu_hz / 1'000'000;
  systick().load = cpu_hz / 1000 - 1;
  systick().val = 0;
  systick().ctrl = 0x7;  // processor clock, interrupt, enable
}

std::uint32_t board_ticks() {
  return ticks;
}

std::uint64_t board_micros() {
  // Read the tick count on both sides of the counter: a tick in between means the counter
  // wrapped, so read again.
  for (;;) {
    const std::uint32_t before = ticks;
    const std::uint32_t val = systick().val;
    if (ticks == before) {
      const std::uint32_t elapsed = (systick().load - val) / cycles_per_us;  // 32-bit division
      return std::uint64_t{before} * 1000u + elapsed;
    }
  }
}

}  // namespace btdmp::fw
