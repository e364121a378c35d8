// What a board provides the firmware: clocks, the 1 kHz SysTick and a microsecond clock, and the
// board's choices for the protocol. One implementation per board (src/board_*.cpp).
#pragma once

#include <cstdint>

#include "btdmp/rt/can.hpp"

namespace btdmp::fw {

// Clocks and the SysTick interrupt at 1 kHz (the free-running pacing and the clock).
void board_init();
// Monotonic microseconds since board_init (SysTick milliseconds + the current count).
std::uint64_t board_micros();
// SysTick interrupts since board_init.
std::uint32_t board_ticks();

// Faults the node when no SYNC came for this long; 0 = not monitored (QEMU: its clock follows
// the host's wall time, which must not pace or fault an emulated episode).
extern const std::uint32_t kBoardSyncTimeoutUs;
// The bus the board's CAN port carries: bxCAN is classic CAN 2.0 (docs/can.md); SLCAN carries
// CAN FD frames.
extern const rt::can::Bus kBoardBus;
// The control rate (SYNCs per second; the controller's period is its inverse). bxCAN: 500 Hz,
// the fastest classic rate under the 50 % load limit (rt::can::kClassicConfig).
extern const std::uint32_t kBoardCycleHz;

}  // namespace btdmp::fw
