// Semihosting calls: BKPT 0xAB with the operation in r0 and its argument in r1 (ARM's
// "Semihosting for AArch32 and AArch64", SYS_WRITE0 0x04, SYS_EXIT_EXTENDED 0x20).
#include "semihost.hpp"

namespace btdmp::fw::semihost {

namespace {

std::uint32_t call(std::uint32_t op, const void* arg) {
  register std::uint32_t r0 asm("r0") = op;
  register const void* r1 asm("r1") = arg;
  asm volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

}  // namespace

void write(const char* text) {
  call(0x04, text);
}

void write_uint(std::uint32_t value) {
  char digits[11];
  int n = 10;
  digits[n] = '\0';
  do {
    digits[--n] = static_cast<char>('0' + value % 10);  // 32-bit division by a constant
    value /= 10;
  } while (value != 0);
  write(digits + n);
}

void write_int(std::int32_t value) {
  if (value < 0) {
    write("-");
    write_uint(static_cast<std::uint32_t>(-(value + 1)) + 1u);
  } else {
    write_uint(static_cast<std::uint32_t>(value));
  }
}

void write_line(const char* name, std::int32_t value) {
  write(name);
  write(" ");
  write_int(value);
  write("\n");
}

std::uint32_t last_argument(std::uint32_t fallback) {
  char line[128] = {};
  struct {
    char* buffer;
    std::uint32_t length;
  } block{line, sizeof line - 1};
  if (call(0x15, &block) != 0) return fallback;  // SYS_GET_CMDLINE
  std::uint32_t n = 0, value = 0;
  bool digits = false;
  for (; n < block.length && line[n] != '\0'; ++n) {
    if (line[n] >= '0' && line[n] <= '9') {
      value = digits ? value * 10 + static_cast<std::uint32_t>(line[n] - '0')
                     : static_cast<std::uint32_t>(line[n] - '0');
      digits = true;
    } else if (line[n] == ' ') {
      digits = false;
    } else {
      digits = false;
      value = 0;  // a token with other characters is no number
    }
  }
  return n > 0 && (line[n - 1] >= '0' && line[n - 1] <= '9') ? value : fallback;
}

void write_hex(const std::uint8_t* bytes, std::uint32_t count) {
  constexpr char kHex[] = "0123456789abcdef";
  char chunk[2 * 64 + 2];
  for (std::uint32_t i = 0; i < count; i += 64) {
    std::uint32_t n = 0;
    for (std::uint32_t k = i; k < count && k < i + 64; ++k) {
      chunk[n++] = kHex[bytes[k] >> 4];
      chunk[n++] = kHex[bytes[k] & 0xF];
    }
    chunk[n++] = '\n';
    chunk[n] = '\0';
    write(chunk);
  }
}

void exit(int code) {
  // ADP_Stopped_ApplicationExit with the exit code as subcode: QEMU exits with that code.
  const std::uint32_t block[2] = {0x20026, static_cast<std::uint32_t>(code)};
  call(0x20, block);
  for (;;) {
  }
}

}  // namespace btdmp::fw::semihost

#include "cycle_meter.hpp"

void btdmp::fw::report_meter() {
  using namespace btdmp::fw;
  semihost::write_line("meter_calibration_steps_per_4000_nops",
                       static_cast<std::int32_t>(meter::calibrate()));
  semihost::write_line("meter_cycles", static_cast<std::int32_t>(meter::cycles()));
  semihost::write_line(
      "cycle_instructions_median",
      static_cast<std::int32_t>(meter::median_steps() * meter::kInstructionsPerStep));
  semihost::write_line(
      "cycle_instructions_worst",
      static_cast<std::int32_t>(meter::worst_steps() * meter::kInstructionsPerStep));
}
