// QEMU mps2-an386: a 25 MHz Cortex-M4F (QEMU's SYSCLK for the AN385/AN386 images), SysTick on
// the processor clock.
#include "board.hpp"
#include "systick.hpp"

namespace btdmp::fw {

const rt::can::Bus kBoardBus = rt::can::Bus::Fd;
const std::uint32_t kBoardSyncTimeoutUs = 0;

void board_init() {
  systick_start(25'000'000);
}

}  // namespace btdmp::fw
