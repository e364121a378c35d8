// btdmp-controller's main: options, the model, node_init, the socket, the real-time setup, the
// loop (SYNC-paced on poll(), or free-running on clock_nanosleep() absolute deadlines), and the
// shutdown on SIGINT/SIGTERM. Both programs run it: btdmp-controller (the model from JSON) and
// each btdmp_add_controller() executable (generated tables linked in).
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "btdmp/linux/options.hpp"
#include "btdmp/linux/session.hpp"
#include "btdmp/rt/controller.hpp"

namespace btdmp::linux_target {

// Where the controller's model comes from.
class ModelSource {
 public:
  virtual ~ModelSource() = default;
  virtual bool builtin() const = 0;  // linked-in tables: --model is refused
  // Loads (if needed) and rt::init()s the core; an error is one line naming the problem.
  virtual std::string init(const Options& options, const rt::Config& config) = 0;
  virtual rt::ControllerCore& core() = 0;
};

// The whole program; returns the exit code (kExitOk, kExitFailure, kExitUsage).
int controller_main(int argc, const char* const* argv, ModelSource& source);

// The two wait loops; each returns when a stop was requested (SIGINT, SIGTERM, request_stop())
// and the session's shutdown is done. The caller then calls Session::finish().
//   SYNC pacing: ppoll() on fd() (-1 while the interface is down) with a 0.5 ms timeout, so
//   node_poll runs at least every millisecond; every wake drains what is queued.
//   Free-running: clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) to deadlines one period apart,
//   so the period does not drift with the cycle's duration; a late cycle skips the deadlines it
//   overran (next_deadline) and is reported to the session.
void run_sync_paced(Session& session, const std::function<int()>& fd);
void run_free_running(Session& session, std::uint32_t period_us);
void request_stop();  // what the signal handler does
void clear_stop();

// The message for a failed real-time request (errno `error`): what was asked, why it failed and
// what grants it. The daemon prints it and goes on without.
std::string sched_fifo_error(int priority, int error);
std::string mlock_error(int error);

// rt::init's refusal as one line.
std::string init_error(const rt::InitResult& result);

}  // namespace btdmp::linux_target
