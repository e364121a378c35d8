// SLCAN (Lawicel) lines <-> frames (docs/can.md, "SLCAN"). Only standard (11-bit) data frames:
// the protocol uses no extended ids and no remote frames, so those lines are errors, not
// silently dropped frames. Adapter acknowledgements (a bare '\r', "z\r"/"Z\r" after a transmit)
// carry no frame and are skipped without counting.
#include "btdmp/rt/slcan.hpp"

namespace btdmp::rt::slcan {

namespace {

constexpr char kHex[] = "0123456789ABCDEF";

// The FD DLC codes 9-15 and the lengths they stand for; 0-8 are the length itself.
constexpr std::uint8_t kFdLengths[16] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};

// The DLC code of a length, or -1 when no DLC has that length (on classic CAN, above 8).
int dlc_of(std::uint8_t len, bool fd) {
  if (len <= 8) return len;
  if (!fd) return -1;
  for (int code = 9; code < 16; ++code)
    if (kFdLengths[code] == len) return code;
  return -1;
}

// A hex digit's value (either case), or -1.
int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

// Parses a complete line (without its '\r') into a frame; false when it is malformed.
bool parse(const char* line, std::uint8_t length, can::Frame& out) {
  if (length < 5) return false;  // type, 3 id digits, DLC
  std::uint8_t flags = 0;
  switch (line[0]) {
    case 't':
      break;
    case 'd':
      flags = can::kFlagFd;
      break;
    case 'b':
      flags = can::kFlagFd | can::kFlagBrs;
      break;
    default:
      return false;  // extended, remote or unknown line types
  }
  std::uint32_t id = 0;
  for (int i = 1; i <= 3; ++i) {
    const int v = hex_value(line[i]);
    if (v < 0) return false;
    id = id << 4 | static_cast<std::uint32_t>(v);
  }
  if (id > 0x7FF) return false;
  const int dlc = hex_value(line[4]);
  if (dlc < 0 || (flags == 0 && dlc > 8)) return false;
  const std::uint8_t len = kFdLengths[dlc];
  if (length != 5 + 2 * len) return false;
  can::Frame frame{};
  frame.id = id;
  frame.len = len;
  frame.flags = flags;
  for (std::uint8_t i = 0; i < len; ++i) {
    const int hi = hex_value(line[5 + 2 * i]);
    const int lo = hex_value(line[6 + 2 * i]);
    if (hi < 0 || lo < 0) return false;
    frame.data[i] = static_cast<std::uint8_t>(hi << 4 | lo);
  }
  out = frame;
  return true;
}

// Lines that carry no frame and are no error: an adapter's OK and its transmit acknowledgement.
bool is_acknowledgement(const char* line, std::uint8_t length) {
  return length == 0 || (length == 1 && (line[0] == 'z' || line[0] == 'Z'));
}

}  // namespace

std::size_t encode(const can::Frame& frame, char* out, std::size_t capacity) {
  if ((frame.flags & can::kFlagExtended) || frame.id > 0x7FF) return 0;
  const bool fd = (frame.flags & can::kFlagFd) != 0;
  const int dlc = dlc_of(frame.len, fd);
  if (dlc < 0) return 0;
  const std::size_t length = 1 + 3 + 1 + 2 * std::size_t{frame.len} + 1;
  if (out == nullptr || capacity < length) return 0;
  out[0] = !fd ? 't' : (frame.flags & can::kFlagBrs) ? 'b' : 'd';
  out[1] = kHex[frame.id >> 8 & 0xF];
  out[2] = kHex[frame.id >> 4 & 0xF];
  out[3] = kHex[frame.id & 0xF];
  out[4] = kHex[dlc];
  for (std::size_t i = 0; i < frame.len; ++i) {
    out[5 + 2 * i] = kHex[frame.data[i] >> 4];
    out[6 + 2 * i] = kHex[frame.data[i] & 0xF];
  }
  out[length - 1] = '\r';
  return length;
}

Result feed(Decoder& decoder, char c, can::Frame& out) {
  if (c == '\n') return Result::Pending;  // some peers end lines "\r\n"; the '\r' ends it
  if (c == '\r' || c == '\a') {           // '\a' (BEL) is an adapter's error reply: ends a line too
    const bool overflow = decoder.overflow;
    const std::uint8_t length = decoder.length;
    decoder.length = 0;
    decoder.overflow = false;
    if (c == '\r' && !overflow) {
      if (is_acknowledgement(decoder.line, length)) return Result::Pending;
      if (parse(decoder.line, length, out)) return Result::Frame;
    }
    ++decoder.errors;
    return Result::Error;
  }
  if (decoder.length >= kMaxLine - 1) {  // room for the longest line without its '\r'
    decoder.overflow = true;
    return Result::Pending;
  }
  decoder.line[decoder.length++] = c;
  return Result::Pending;
}

}  // namespace btdmp::rt::slcan
