// Instructions per control cycle in QEMU. Run with `-icount shift=0`, QEMU's virtual clock
// advances 1 ns per instruction, and SysTick (processor clock, 25 MHz on mps2-an386) counts
// down one step per 40 ns: the SysTick steps between begin() and end(), times 40, are the
// instructions executed in between, to within one step (+-40 instructions). calibrate()
// measures a block of exactly 4000 NOPs to check the ratio. Worst and median over all cycles
// measured (a histogram). Self-tests only: the firmware owns SysTick.
//
// Exact counts: every run executes the same instructions, so delaying the start by j
// instructions shifts the SysTick phase of every measurement by j. Over 40 runs whose shifts
// cover all residues mod 40, the steps of one measurement add up to exactly its instruction
// count (sum over j of floor((a + j + n) / 40) - floor((a + j) / 40) = n). shift(j) delays by
// 3j + c instructions (3 per loop pass, coprime with 40); record() keeps every measurement's
// steps for tools/size-report to add up.
#pragma once

#include <cstdint>

namespace btdmp::fw::meter {

void start();                 // SysTick free-running, no interrupt
void shift(std::uint32_t j);  // 3j (+ a constant) instructions
// Keeps each measurement's steps (saturating at 255) from now on, up to kRecordCapacity.
void record();
inline constexpr std::uint32_t kRecordCapacity = 32768;
const std::uint8_t* recorded(std::uint32_t& count);
void begin();
void end();
std::uint32_t calibrate();  // SysTick steps over 4000 NOPs (100 at 1 ns per instruction)
std::uint32_t worst_steps();
std::uint32_t median_steps();
std::uint32_t cycles();
constexpr std::uint32_t kInstructionsPerStep = 40;  // 25 MHz SysTick, 1 GHz icount clock

}  // namespace btdmp::fw::meter
