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

}  // namespace btdmp::fw::semihost

namespace btdmp::fw {
// The cycle meter's figures as "name value" lines (instructions = steps x 40).
void report_meter();
}  // namespace btdmp::fw
