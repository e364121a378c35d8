// btdmp-controller: the OS side (docs/can.md, "The Linux controller"). The decisions are in
// session.cpp; this file waits, reads the clock, handles signals and sets up real time.
#include "btdmp/linux/daemon.hpp"

#include <poll.h>
#include <sched.h>
#include <sys/mman.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string_view>

#include "btdmp/linux/session.hpp"
#include "btdmp/socketcan/socketcan.hpp"

namespace btdmp::linux_target {
namespace {

// Set by the signal handler (a lock-free atomic is async-signal-safe) and by request_stop() from
// any thread.
std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free);

extern "C" void on_stop_signal(int) {
  g_stop = true;
}

// No SA_RESTART: poll() and clock_nanosleep() return at once with EINTR, and the loop notices.
void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

std::uint64_t monotonic_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000u +
         static_cast<std::uint64_t>(ts.tv_nsec) / 1000u;
}

void log_line(std::string_view text) {
  std::fprintf(stderr, "btdmp-controller: %.*s\n", static_cast<int>(text.size()), text.data());
}

class SocketPort : public Port {
 public:
  explicit SocketPort(socketcan::Socket& socket) : socket_(socket) {}
  socketcan::Result send(const rt::can::Frame& frame) override { return socket_.send(frame); }
  socketcan::Result receive(socketcan::Received& out) override { return socket_.receive(out); }
  socketcan::Result reopen() override { return socket_.reopen(); }

 private:
  socketcan::Socket& socket_;
};

// What was granted, for the start-up line ("" when nothing was asked or granted).
std::string apply_realtime(const Options& o) {
  std::string granted;
  if (o.mlock) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0)
      granted += ", memory locked";
    else
      log_line(mlock_error(errno));
  }
  if (o.sched_fifo > 0) {
    sched_param p{};
    p.sched_priority = o.sched_fifo;
    if (sched_setscheduler(0, SCHED_FIFO, &p) == 0)
      granted += ", SCHED_FIFO " + std::to_string(o.sched_fifo);
    else
      log_line(sched_fifo_error(o.sched_fifo, errno));
  }
  return granted;
}

std::string describe(const Options& o, const rt::ControllerCore& core) {
  char line[256];
  std::snprintf(line, sizeof line,
                "%s (%s), node %u, arm %u, %s pacing, period %u us, watchdog %u us, model %012llx",
                o.interface.c_str(), o.bus == rt::can::Bus::Fd ? "CAN FD" : "classic CAN",
                unsigned{o.node}, unsigned{o.arm_node},
                o.pacing == rt::can::Pacing::Sync ? "SYNC" : "free-running",
                unsigned{core.config.period_us}, unsigned{core.config.watchdog_us},
                static_cast<unsigned long long>(core.model->hash & rt::can::kHashMask));
  return line;
}

int fail(int code, const std::string& message) {
  std::fprintf(stderr, "btdmp-controller: error: %s\n", message.c_str());
  return code;
}

}  // namespace

void run_sync_paced(Session& s, const std::function<int()>& fd) {
  for (;;) {
    std::uint64_t now = monotonic_us();
    if (g_stop) s.begin_shutdown(now);
    if (s.done(now)) return;
    pollfd p{fd(), POLLIN, 0};
    const timespec timeout{0, 500'000};
    const int n = ppoll(&p, s.link_down() ? 0 : 1, &timeout, nullptr);
    now = monotonic_us();
    if (n > 0) s.drain(now);
    s.poll(now);
  }
}

void run_free_running(Session& s, std::uint32_t period_us) {
  std::uint64_t deadline = monotonic_us() + period_us;
  for (;;) {
    const timespec at{static_cast<time_t>(deadline / 1'000'000u),
                      static_cast<long>(deadline % 1'000'000u) * 1000};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &at, nullptr) == EINTR && !g_stop) {
    }
    std::uint64_t now = monotonic_us();
    if (g_stop) s.begin_shutdown(now);
    s.drain(now);
    s.poll(now);
    s.cycle(now);
    if (s.done(now)) return;
    now = monotonic_us();
    const NextDeadline next = next_deadline(deadline, now, period_us);
    if (next.skipped > 0) s.late(next.skipped, now);
    deadline = next.deadline;
  }
}

void request_stop() {
  g_stop = true;
}

void clear_stop() {
  g_stop = false;
}

std::string sched_fifo_error(int priority, int error) {
  return "--sched-fifo " + std::to_string(priority) +
         ": sched_setscheduler(SCHED_FIFO) failed: " + std::strerror(error) +
         (error == EPERM ? " (needs CAP_SYS_NICE or an RLIMIT_RTPRIO of at least the priority)"
                         : "") +
         "; running under the default scheduler";
}

std::string mlock_error(int error) {
  return std::string("--mlock: mlockall(MCL_CURRENT | MCL_FUTURE) failed: ") +
         std::strerror(error) +
         (error == EPERM || error == ENOMEM
              ? " (needs CAP_IPC_LOCK or an RLIMIT_MEMLOCK above the process size)"
              : "") +
         "; pages may fault in during the cycle";
}

std::string init_error(const rt::InitResult& r) {
  if (r.error == rt::InitError::BadModel)
    return std::string("the runtime rejects the model: ") + rt::to_string(r.model.error) + " in " +
           rt::to_string(r.model.table) + " " + std::to_string(r.model.index);
  return std::string("the runtime rejects the configuration: ") + rt::to_string(r.error);
}

int controller_main(int argc, const char* const* argv, ModelSource& source) {
  const ParseResult args = parse_options(argc, argv, source.builtin());
  if (args.options.help) {
    std::fputs(usage(argc > 0 ? argv[0] : "btdmp-controller", source.builtin()).c_str(), stdout);
    return kExitOk;
  }
  if (!args.ok()) return fail(kExitUsage, args.error);
  const Options& o = args.options;
  if (const std::string e = source.init(o, controller_config(o)); !e.empty())
    return fail(kExitUsage, e);
  if (const std::string e = require_interface(o); !e.empty()) return fail(kExitUsage, e);
  static rt::can::ControllerNode node;  // large; static so it is not on the stack
  if (const rt::can::NodeError e = rt::can::node_init(node, source.core(), node_config(o));
      e != rt::can::NodeError::Ok)
    return fail(kExitUsage,
                std::string("the CAN node rejects the model or options: ") + rt::can::to_string(e));

  socketcan::Socket socket;
  const socketcan::Options so{
      o.interface, o.bus == rt::can::Bus::Fd,
      socketcan::receive_filters(node.config.link, rt::can::Role::Controller), true};
  if (const socketcan::Result r = socket.open(so); !r.ok()) return fail(kExitFailure, r.message);
  install_signal_handlers();
  const std::string granted = apply_realtime(o);
  log_line(describe(o, source.core()) + granted);

  SocketPort port(socket);
  Session session(node, port, SessionConfig{}, log_line);
  if (o.pacing == rt::can::Pacing::Sync)
    run_sync_paced(session, [&socket] { return socket.fd(); });
  else
    run_free_running(session, period_us(o));
  session.finish(monotonic_us());
  socket.close();
  std::printf("btdmp-controller: %s\n", session.summary().c_str());
  std::fflush(stdout);
  return kExitOk;
}

}  // namespace btdmp::linux_target
