#include "cycle_meter.hpp"

namespace btdmp::fw::meter {

namespace {

struct SysTickRegs {
  volatile std::uint32_t ctrl, load, val, calib;
};
SysTickRegs& systick() {
  return *reinterpret_cast<SysTickRegs*>(0xE000E010);
}
constexpr std::uint32_t kBins = 1024;  // up to 40,960 instructions per cycle; beyond: last bin
std::uint32_t histogram[kBins];
std::uint32_t begin_val = 0, worst = 0, count = 0;
bool recording = false;
std::uint8_t record_steps[kRecordCapacity];
std::uint32_t record_count = 0;

}  // namespace

void start() {
  systick().ctrl = 0;
  systick().load = 0xFFFFFF;
  systick().val = 0;
  systick().ctrl = 0x5;  // processor clock, no interrupt, enable
}

void begin() {
  begin_val = systick().val;
}

void end() {
  const std::uint32_t steps = (begin_val - systick().val) & 0xFFFFFF;  // counts down, wraps
  if (steps > worst) worst = steps;
  ++histogram[steps < kBins ? steps : kBins - 1];
  ++count;
  if (recording && record_count < kRecordCapacity)
    record_steps[record_count++] = static_cast<std::uint8_t>(steps < 255 ? steps : 255);
}

void shift(std::uint32_t j) {
  // nop, subs, bne: 3 instructions per pass; cbz skips the loop for j = 0.
  asm volatile(
      "cbz %0, 2f\n"
      "1: nop\n"
      "subs %0, %0, #1\n"
      "bne 1b\n"
      "2:\n"
      : "+l"(j)
      :
      : "cc");
}

void record() {
  recording = true;
}

const std::uint8_t* recorded(std::uint32_t& n) {
  n = record_count;
  return record_steps;
}

std::uint32_t calibrate() {
  const std::uint32_t a = systick().val;
  asm volatile(".rept 4000\n nop\n .endr" ::: "memory");
  const std::uint32_t b = systick().val;
  return (a - b) & 0xFFFFFF;
}

std::uint32_t worst_steps() {
  return worst;
}

std::uint32_t median_steps() {
  std::uint32_t seen = 0;
  for (std::uint32_t i = 0; i < kBins; ++i) {
    seen += histogram[i];
    if (2 * seen >= count && count > 0) return i;
  }
  return 0;
}

std::uint32_t cycles() {
  return count;
}

}  // namespace btdmp::fw::meter
