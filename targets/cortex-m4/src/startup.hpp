// What the startup code offers the firmware, and the hook it calls on a fault.
#pragma once

#include <cstdint>

namespace btdmp::fw {

std::uint32_t stack_size();        // bytes reserved for the stack (boards/*.ld)
std::uint32_t stack_high_water();  // bytes of it ever used (painted at reset)

// Called from the fault handlers (HardFault, MemManage, BusFault, UsageFault and unexpected
// exceptions) with interrupts as the fault left them; the firmware holds the arm and reports.
void on_fault();

}  // namespace btdmp::fw
