// Instructions per control cycle in QEMU. Run with `-icount shift=0`, QEMU's virtual clock
// advances 1 ns per instruction, and SysTick (processor clock, 25 MHz on mps2-an386) counts
// down one step per 40 ns: the SysTick steps between begin() and end(), times 40, are the
// instructions executed in between, to within one step (+-40 instructions). calibrate()
// measures a block of exactly 4000 NOPs to check the ratio. Worst and median over all cycles
// measured (a histogram, so no per-cycle storage). Self-tests only: the firmware owns SysTick.
#pragma once

#include <cstdint>

namespace btdmp::fw::meter {

void start();  // SysTick free-running, no interrupt
void begin();
void end();
std::uint32_t calibrate();  // SysTick steps over 4000 NOPs (100 at 1 ns per instruction)
std::uint32_t worst_steps();
std::uint32_t median_steps();
std::uint32_t cycles();
constexpr std::uint32_t kInstructionsPerStep = 40;  // 25 MHz SysTick, 1 GHz icount clock

}  // namespace btdmp::fw::meter
