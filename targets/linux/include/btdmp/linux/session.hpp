// The controller daemon's decisions, apart from the OS calls that wait (docs/can.md, "The Linux
// controller"): what to do with each received frame, error frame, failed send, lost interface and
// late cycle, and when a shutdown is done. The daemon (daemon.cpp) only waits (poll() or
// clock_nanosleep()) and calls these; the tests drive them with a scripted Port.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "btdmp/rt/can.hpp"
#include "btdmp/rt/can_node.hpp"
#include "btdmp/socketcan/socketcan.hpp"

namespace btdmp::linux_target {

// The bus as the session sees it: socketcan::Socket in the daemon, a script in the tests.
class Port {
 public:
  virtual ~Port() = default;
  virtual socketcan::Result send(const rt::can::Frame& frame) = 0;
  virtual socketcan::Result receive(socketcan::Received& out) = 0;
  virtual socketcan::Result reopen() = 0;
};

struct SessionConfig {
  std::uint32_t reopen_interval_us = 100'000;  // a lost interface is retried at most 10x/s
  std::uint32_t shutdown_limit_us = 500'000;   // longest wait for the arm to come to rest
  std::uint32_t max_frames_per_drain = 256;    // a flood cannot starve the cycle
};

// What the node's counters do not hold: the daemon's own view of the bus.
struct SessionStats {
  std::uint64_t frames_in = 0;     // protocol frames handed to node_receive
  std::uint64_t frames_out = 0;    // frames the kernel took
  std::uint64_t tx_dropped = 0;    // EAGAIN / ENOBUFS: dropped, not retried
  std::uint64_t tx_errors = 0;     // other send errors (frame dropped)
  std::uint64_t rx_dropped = 0;    // frames the kernel dropped for us (SO_RXQ_OVFL)
  std::uint64_t error_frames = 0;  // error frames received
  std::uint64_t down_dropped = 0;  // frames not sent because the interface was down
  std::uint32_t link_down = 0;     // times the interface was lost
  std::uint32_t reopen_attempts = 0;
  std::uint32_t late_cycles = 0;         // free-running: cycles that ended past the next deadline
  std::uint64_t skipped_periods = 0;     // free-running: periods skipped after those
  std::uint32_t fault_counts[256] = {};  // times each fault code became the reported one
};

// Free-running pacing: after running the cycle due at `deadline`, the next deadline and how many
// periods were lost. A cycle ending after the next deadline is late: the deadlines it overran are
// skipped (never run in a burst to catch up) and counted.
struct NextDeadline {
  std::uint64_t deadline;
  std::uint64_t skipped;  // 0 when on time
};
NextDeadline next_deadline(std::uint64_t deadline, std::uint64_t now, std::uint32_t period_us);

// The name of a fault code as the status frame carries it (rt::Fault or rt::can::NodeFault).
const char* fault_name(std::uint8_t code);

class Session {
 public:
  using Log = std::function<void(std::string_view)>;
  Session(rt::can::ControllerNode& node, Port& port, const SessionConfig& config, Log log);

  // Reads what is queued (at most max_frames_per_drain): frames to node_receive (a SYNC runs a
  // cycle there), error frames and kernel drops to node_event; sends what the node produced.
  void drain(std::uint64_t now_us);
  // node_poll (heartbeat, timeouts) and, while the interface is down, a bounded-rate reopen.
  void poll(std::uint64_t now_us);
  // Free-running pacing: one control cycle.
  void cycle(std::uint64_t now_us);
  // Free-running pacing: the cycle ended late, `skipped` periods lost (next_deadline).
  void late(std::uint64_t skipped, std::uint64_t now_us);
  // SIGINT/SIGTERM: hold. done() once the command is at rest or the limit passed; finish()
  // sends the last status frame.
  void begin_shutdown(std::uint64_t now_us);
  bool shutting_down() const { return shutting_down_; }
  bool done(std::uint64_t now_us) const;
  void finish(std::uint64_t now_us);

  bool link_down() const { return down_; }
  const SessionStats& stats() const { return stats_; }
  const rt::can::ControllerNode& node() const { return node_; }
  // One line: cycles, setpoints, rx counts by result, faults, losses.
  std::string summary() const;

 private:
  void send(rt::can::Outbox& out, std::uint64_t now_us);
  void event(rt::can::NodeEvent e, std::uint64_t now_us);
  void lost_link(const socketcan::Result& why, std::uint64_t now_us);
  void track_fault();

  rt::can::ControllerNode& node_;
  Port& port_;
  SessionConfig config_;
  Log log_;
  SessionStats stats_{};
  bool down_ = false;
  std::uint64_t next_reopen_us_ = 0;
  std::string last_reopen_error_;
  // EMCY frames the node produced while the interface was down: sent once it is back, so that
  // the arm learns of the fault (the status frames report it anyway, they are periodic).
  rt::can::Frame pending_emcy_[4]{};
  std::uint8_t pending_count_ = 0;
  std::uint8_t reported_fault_ = 0;
  bool shutting_down_ = false;
  std::uint64_t shutdown_started_us_ = 0;
};

}  // namespace btdmp::linux_target
