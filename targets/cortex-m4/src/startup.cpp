// Reset and fault entry of the Cortex-M4F firmware (both boards): the vector table, the reset
// handler (copy .data, zero .bss, paint the stack, enable the FPU, run constructors if any remain,
// call main) and the fault handlers. The symbols come from boards/sections.ld.
#include <cstdint>

#include "startup.hpp"

extern "C" {
extern std::uint32_t __data_start__[], __data_end__[], __data_load__[];
extern std::uint32_t __bss_start__[], __bss_end__[];
extern std::uint32_t __stack_bottom__[], __stack_top__[];
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
int main();
void Reset_Handler();
void Fault_Handler();
void Default_Handler();
// SysTick is the firmware's (1 kHz pacing and the clock); a weak default keeps other builds
// linkable.
void SysTick_Handler() __attribute__((weak, alias("Default_Handler")));
// The first device interrupt: mps2-an386's UART0 RX (the SLCAN port's wake-up); on the
// STM32F446 the window watchdog, which nothing enables.
void Irq0_Handler() __attribute__((weak, alias("Default_Handler")));
}

namespace {

constexpr std::uint32_t kStackPaint = 0xC5C5C5C5u;
volatile std::uint32_t& reg(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}
constexpr std::uintptr_t kCpacr = 0xE000ED88;  // coprocessor access control (ARMv7-M B3.2.20)

}  // namespace

namespace btdmp::fw {

std::uint32_t stack_size() {
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(__stack_top__) -
                                    reinterpret_cast<std::uintptr_t>(__stack_bottom__));
}

// The stack grows down from __stack_top__; the lowest word that lost its paint is the deepest
// the stack has reached.
std::uint32_t stack_high_water() {
  const std::uint32_t* p = __stack_bottom__;
  while (p < __stack_top__ && *p == kStackPaint) ++p;
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(__stack_top__) -
                                    reinterpret_cast<std::uintptr_t>(p));
}

}  // namespace btdmp::fw

// Plain word loops: the compiler must not turn them into memcpy/memset calls before .data and
// .bss exist, and nothing here may touch the FPU before CPACR enables it.
__attribute__((optimize("no-tree-loop-distribute-patterns"))) void Reset_Handler() {
  for (std::uint32_t *d = __data_start__, *s = __data_load__; d < __data_end__;) *d++ = *s++;
  for (std::uint32_t* d = __bss_start__; d < __bss_end__;) *d++ = 0;
  // Paint the stack below the reset handler's own frame (a few words; 64 bytes spare).
  std::uint32_t* sp;
  asm volatile("mov %0, sp" : "=r"(sp));
  for (std::uint32_t* d = __stack_bottom__; d < sp - 16;) *d++ = kStackPaint;
  reg(kCpacr) = reg(kCpacr) | (0xFu << 20);  // CP10, CP11: full access (the FPU)
  asm volatile("dsb\n isb" ::: "memory");
  // tools/size-report and the post-link check show that none remain: -fno-threadsafe-statics,
  // constinit controller state. Run them anyway, so a model that needs one still works.
  for (void (**f)() = __init_array_start; f < __init_array_end; ++f) (*f)();
  main();
  for (;;) asm volatile("wfi");
}

// HardFault, MemManage, BusFault, UsageFault: the firmware's hook puts the arm command in hold
// and sends a last status, then the core stops (the watchdog or a debugger takes it from there).
extern "C" void Fault_Handler() {
  btdmp::fw::on_fault();
  for (;;) asm volatile("nop");
}

extern "C" void Default_Handler() {
  btdmp::fw::on_fault();
  for (;;) asm volatile("nop");
}

// ARMv7-M: initial SP, 15 system exceptions, then the device IRQs (STM32F446: 97; mps2-an386
// uses fewer). The firmware polls its peripherals; only IRQ 0 may be enabled (the SLCAN port's
// wake-up). The other IRQ entries are null, so a stray one vectors to address 0 without the
// Thumb bit: a UsageFault that escalates to HardFault, i.e. the fault path.
using Vector = void (*)();
constexpr int kIrqCount = 97;
extern "C" __attribute__((section(".isr_vector"), used)) const Vector kVectors[16 + kIrqCount] = {
    reinterpret_cast<Vector>(__stack_top__),
    Reset_Handler,
    Default_Handler,  // NMI
    Fault_Handler,    // HardFault
    Fault_Handler,    // MemManage
    Fault_Handler,    // BusFault
    Fault_Handler,    // UsageFault
    nullptr,
    nullptr,
    nullptr,
    nullptr,
    Default_Handler,  // SVCall
    Default_Handler,  // DebugMonitor
    nullptr,
    Default_Handler,  // PendSV
    SysTick_Handler,
    Irq0_Handler,
};
