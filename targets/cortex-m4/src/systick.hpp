// SysTick at 1 kHz on the processor clock (ARMv7-M B3.3), shared by the boards.
#pragma once

#include <cstdint>

namespace btdmp::fw {

void systick_start(std::uint32_t cpu_hz);

}  // namespace btdmp::fw
