// candump -l lines, both ways (candump.hpp). The format is can-utils' lib.c (sprint_canframe).
#include "btdmp/armsim/candump.hpp"

#include <charconv>
#include <cstdio>
#include <fstream>

namespace btdmp::armsim {
namespace {

constexpr std::uint32_t kErrFlag = 0x20000000u;
constexpr std::uint32_t kEffFlag = 0x80000000u;
constexpr std::uint8_t kFdLengths[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};

int hex(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool valid_fd_length(std::size_t n) {
  for (std::uint8_t l : kFdLengths)
    if (l == n) return true;
  return false;
}

std::uint64_t parse_stamp(std::string_view s) {
  // "(SECONDS.MICROS)"
  if (s.size() < 3 || s.front() != '(' || s.back() != ')') throw LogError("bad timestamp");
  s = s.substr(1, s.size() - 2);
  const std::size_t dot = s.find('.');
  if (dot == std::string_view::npos || s.size() - dot - 1 != 6) throw LogError("bad timestamp");
  std::uint64_t sec = 0, usec = 0;
  const auto a = std::from_chars(s.data(), s.data() + dot, sec);
  const auto b = std::from_chars(s.data() + dot + 1, s.data() + s.size(), usec);
  if (a.ec != std::errc() || a.ptr != s.data() + dot || b.ec != std::errc() ||
      b.ptr != s.data() + s.size())
    throw LogError("bad timestamp");
  return sec * 1'000'000 + usec;
}

void parse_data(std::string_view d, LogFrame& out) {
  if (d.size() % 2 != 0) throw LogError("odd number of data digits");
  const std::size_t n = d.size() / 2;
  const bool fd = out.frame.flags & rt::can::kFlagFd;
  if (fd ? !valid_fd_length(n) : n > 8) throw LogError("bad data length " + std::to_string(n));
  for (std::size_t i = 0; i < n; ++i) {
    const int hi = hex(d[2 * i]), lo = hex(d[2 * i + 1]);
    if (hi < 0 || lo < 0) throw LogError("bad data digit");
    out.frame.data[i] = static_cast<std::uint8_t>(hi << 4 | lo);
  }
  out.frame.len = static_cast<std::uint8_t>(n);
}

void parse_frame(std::string_view f, LogFrame& out) {
  const std::size_t hash = f.find('#');
  if (hash == std::string_view::npos) throw LogError("no '#' in the frame");
  const std::string_view id = f.substr(0, hash);
  if (id.size() != 3 && id.size() != 8) throw LogError("id must have 3 or 8 hex digits");
  std::uint32_t v = 0;
  for (char c : id) {
    if (hex(c) < 0) throw LogError("bad id digit");
    v = v << 4 | static_cast<std::uint32_t>(hex(c));
  }
  std::string_view rest = f.substr(hash + 1);
  if (id.size() == 8) {
    out.error_frame = (v & kErrFlag) != 0;
    out.frame.flags |= rt::can::kFlagExtended;
    v &= ~(kErrFlag | kEffFlag);
  }
  out.frame.id = v;
  if (!rest.empty() && rest.front() == '#') {  // FD: '#', flags digit, data
    if (rest.size() < 2 || hex(rest[1]) < 0) throw LogError("bad FD flags");
    out.frame.flags |= rt::can::kFlagFd;
    if (hex(rest[1]) & 1) out.frame.flags |= rt::can::kFlagBrs;
    rest = rest.substr(2);
  } else if (!rest.empty() && (rest.front() == 'R' || rest.front() == 'r')) {
    out.remote = true;
    return;
  }
  parse_data(rest, out);
}

}  // namespace

LogFrame parse_log_line(std::string_view line) {
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.remove_suffix(1);
  const std::size_t a = line.find(' ');
  if (a == std::string_view::npos) throw LogError("expected '(TIME) IFACE FRAME'");
  const std::size_t b = line.find(' ', a + 1);
  if (b == std::string_view::npos) throw LogError("expected '(TIME) IFACE FRAME'");
  LogFrame out;
  out.time_us = parse_stamp(line.substr(0, a));
  out.iface = std::string(line.substr(a + 1, b - a - 1));
  std::string_view frame = line.substr(b + 1);
  // candump -l may append a direction flag (" T" / " R") to a frame.
  if (const std::size_t sp = frame.find(' '); sp != std::string_view::npos)
    frame = frame.substr(0, sp);
  parse_frame(frame, out);
  return out;
}

std::vector<LogFrame> read_log(std::istream& in, const std::string& name) {
  std::vector<LogFrame> frames;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    try {
      frames.push_back(parse_log_line(line));
    } catch (const LogError& e) {
      throw LogError(name + ":" + std::to_string(number) + ": " + e.what());
    }
  }
  return frames;
}

std::vector<LogFrame> read_log_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw LogError("cannot read '" + path + "'");
  return read_log(in, path);
}

std::string format_log_line(const rt::can::Frame& frame, std::uint64_t time_us,
                            const std::string& iface) {
  char head[48];
  std::snprintf(head, sizeof head, "(%010llu.%06llu) ",
                static_cast<unsigned long long>(time_us / 1'000'000),
                static_cast<unsigned long long>(time_us % 1'000'000));
  char id[16];
  if (frame.flags & rt::can::kFlagExtended)
    std::snprintf(id, sizeof id, "%08X", static_cast<unsigned>(frame.id));
  else
    std::snprintf(id, sizeof id, "%03X", static_cast<unsigned>(frame.id));
  std::string s = std::string(head) + iface + " " + id + "#";
  if (frame.flags & rt::can::kFlagFd) {
    s += '#';
    s += "0123456789ABCDEF"[(frame.flags & rt::can::kFlagBrs) ? 1 : 0];
  }
  static const char* digits = "0123456789ABCDEF";
  for (std::uint8_t i = 0; i < frame.len; ++i) {
    s += digits[frame.data[i] >> 4];
    s += digits[frame.data[i] & 15];
  }
  return s;
}

}  // namespace btdmp::armsim
