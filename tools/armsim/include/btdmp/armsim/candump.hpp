// candump log lines (`candump -l`): `(1700000000.123456) vcan0 123#11223344` for a classic frame,
// `123##<flags><data>` for CAN FD (flags one hex digit: 1 = BRS, 2 = ESI, 4 = FDF), 8 id digits
// for a 29-bit id, `123#R` for a remote frame.
#pragma once

#include <cstdint>
#include <istream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "btdmp/rt/can.hpp"

namespace btdmp::armsim {

struct LogFrame {
  std::uint64_t time_us = 0;  // the stamp, in microseconds
  std::string iface;
  rt::can::Frame frame{};
  bool error_frame = false;  // CAN_ERR_FLAG set in the id: a driver event, not a bus frame
  bool remote = false;
};

// A malformed log line; what() names the line number and the problem.
class LogError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One line (without its newline); throws LogError (without the line number).
LogFrame parse_log_line(std::string_view line);
// Every non-empty line of a log; throws LogError "LOG:N: ..." on the first bad line.
std::vector<LogFrame> read_log(std::istream& in, const std::string& name);
std::vector<LogFrame> read_log_file(const std::string& path);  // LogError if unreadable
// The line candump -l writes for the frame (no newline).
std::string format_log_line(const rt::can::Frame& frame, std::uint64_t time_us,
                            const std::string& iface);

}  // namespace btdmp::armsim
