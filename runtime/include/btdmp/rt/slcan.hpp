// SLCAN, the Lawicel ASCII protocol USB-CAN adapters speak, as a transport for the protocol's
// frames over a UART (the QEMU firmware build, docs/can.md "SLCAN"). Classic frames are
// `tIIILDD..\r`; CAN FD frames use the common extension `dIIILDD..\r` (no bit-rate switch) and
// `bIIILDD..\r` (with BRS), L being the FD DLC code 0-F. Pure functions, no heap.
#pragma once

#include <cstddef>
#include <cstdint>

#include "btdmp/rt/can.hpp"

namespace btdmp::rt::slcan {

// Longest line: type, 3 id digits, DLC, 64 data bytes as 128 hex digits, '\r'.
inline constexpr std::size_t kMaxLine = 1 + 3 + 1 + 128 + 1;

// Writes the frame as one line ending in '\r'; returns its length, or 0 when the frame cannot be
// written (29-bit id, length that is no DLC, capacity too small).
std::size_t encode(const can::Frame& frame, char* out, std::size_t capacity);

enum class Result : std::uint8_t {
  Pending,  // more characters needed
  Frame,    // a frame is complete in `out`
  Error,    // a malformed line ended here (counted); decoding resumes with the next line
};

// Incremental decoder: one character at a time, as a UART delivers them.
struct Decoder {
  char line[kMaxLine] = {};
  std::uint8_t length = 0;
  bool overflow = false;  // the current line is longer than kMaxLine: it ends as an Error
  std::uint32_t errors = 0;
};

Result feed(Decoder& decoder, char c, can::Frame& out);

}  // namespace btdmp::rt::slcan
