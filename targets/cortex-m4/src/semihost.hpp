// ARM semihosting (QEMU's -semihosting): text to the host's stdout and an exit code, for the
// QEMU self-tests. No printf: its float and 64-bit paths would pull in the helpers the post-link
// check forbids.
#pragma once

#include <cstdint>

namespace btdmp::fw::semihost {

void write(const char* text);
void write_uint(std::uint32_t value);
void write_int(std::int32_t value);
// Text, then "name value\n".
void write_line(const char* name, std::int32_t value);
[[noreturn]] void exit(int code);
// The last number on the command line QEMU passes (-append N), or `fallback`.
std::uint32_t last_argument(std::uint32_t fallback);
// Bytes as hex digits, 64 per line.
void write_hex(const std::uint8_t* bytes, std::uint32_t count);

}  // namespace btdmp::fw::semihost

namespace btdmp::fw {
// The cycle meter's figures as "name value" lines (instructions = steps x 40).
void report_meter();
}  // namespace btdmp::fw
