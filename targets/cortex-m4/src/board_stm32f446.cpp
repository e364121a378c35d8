// NUCLEO-F446RE: 168 MHz from the ST-LINK's 8 MHz MCO (HSE bypass), PLL M 8, N 336, P 2;
// AHB 168 MHz, APB1 42 MHz (the bxCAN clock), APB2 84 MHz, flash 5 wait states (RM0390 6.3,
// 3.4.1). CAN1 on PA11 (RX) / PA12 (TX), alternate function 9.
#include "board.hpp"
#include "systick.hpp"

namespace btdmp::fw {

namespace {

volatile std::uint32_t& reg(std::uintptr_t a) {
  return *reinterpret_cast<volatile std::uint32_t*>(a);
}
constexpr std::uintptr_t kRcc = 0x40023800, kFlashAcr = 0x40023C00, kGpioA = 0x40020000;

bool wait(std::uintptr_t a, std::uint32_t mask, std::uint32_t want) {
  for (std::uint32_t i = 0; i < 1'000'000; ++i)
    if ((reg(a) & mask) == want) return true;
  return false;
}

}  // namespace

const rt::can::Bus kBoardBus = rt::can::Bus::Classic;
const std::uint32_t kBoardCycleHz = rt::can::kClassicConfig.cycle_hz;
const std::uint32_t kBoardSyncTimeoutUs = 50'000;

void board_init() {
  reg(kRcc + 0x00) |= (1u << 18) | (1u << 16);  // HSEBYP, HSEON
  const bool hse = wait(kRcc + 0x00, 1u << 17, 1u << 17);
  if (hse) {
    reg(kFlashAcr) = (reg(kFlashAcr) & ~0xFu) | 5u | (1u << 8) | (1u << 9) | (1u << 10);
    // PLLCFGR: M 8, N 336, P 2 (00), source HSE, Q 7.
    reg(kRcc + 0x04) = 8u | (336u << 6) | (0u << 16) | (1u << 22) | (7u << 24);
    reg(kRcc + 0x00) |= 1u << 24;  // PLLON
    if (wait(kRcc + 0x00, 1u << 25, 1u << 25)) {
      // CFGR: HPRE /1, PPRE1 /4 (101), PPRE2 /2 (100), SW PLL.
      reg(kRcc + 0x08) = (5u << 10) | (4u << 13) | 2u;
      wait(kRcc + 0x08, 0xCu, 0x8u);
    }
  }
  reg(kRcc + 0x30) |= 1u << 0;   // AHB1ENR: GPIOA
  reg(kRcc + 0x40) |= 1u << 25;  // APB1ENR: CAN1
  // PA11, PA12: alternate function (MODER 10), AF9 (AFRH bits 12-19).
  reg(kGpioA + 0x00) = (reg(kGpioA + 0x00) & ~(0xFu << 22)) | (0xAu << 22);
  reg(kGpioA + 0x24) = (reg(kGpioA + 0x24) & ~(0xFFu << 12)) | (0x99u << 12);
  // Without the PLL (no HSE) the core runs on the 16 MHz HSI: SysTick still ticks at 1 kHz,
  // and bxCAN's timing is wrong, so init would not find the bus.
  systick_start(hse ? 168'000'000 : 16'000'000);
}

}  // namespace btdmp::fw
