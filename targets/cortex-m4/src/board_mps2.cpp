// QEMU mps2-an386: a 25 MHz Cortex-M4F (QEMU's SYSCLK for the AN385/AN386 images), SysTick on
// the processor clock.
#include "board.hpp"
#include "systick.hpp"

namespace btdmp::fw {

// CAN FD frames (their 1 um / 1/32767 wire steps let the episode's command be compared with the
// host build's within 1e-5 m) at the STM32's 500 Hz rather than FD's 1 kHz: QEMU's UART moves
// one character per main-loop round trip, so an emulated second costs wall time in proportion
// to the SLCAN characters, and 500 Hz halves them (docs/porting.md). The QEMU episodes run
// armsim with --period-us 2000 to match (host.cmake).
const rt::can::Bus kBoardBus = rt::can::Bus::Fd;
const std::uint32_t kBoardCycleHz = 500;
const std::uint32_t kBoardSyncTimeoutUs = 0;

void board_init() {
  systick_start(25'000'000);
}

}  // namespace btdmp::fw
