// The daemon's wait loops (run_sync_paced on ppoll, run_free_running on clock_nanosleep) on a
// real file descriptor: a Unix SOCK_SEQPACKET pair stands in for the CAN socket (one datagram =
// one rt::can::Frame), a second thread plays the arm. What is checked holds however loaded the
// machine is: counts and orderings, never durations.
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <thread>

#include "btdmp/linux/daemon.hpp"
#include "linux_rig.hpp"

using namespace btdmp::linux_test;
namespace lt = btdmp::linux_target;

namespace {

class PairPort : public lt::Port {
 public:
  PairPort() { REQUIRE(socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK, 0, fds_) == 0); }
  ~PairPort() override {
    ::close(fds_[0]);
    ::close(fds_[1]);
  }
  int loop_fd() const { return fds_[0]; }
  void feed(const can::Frame& f) { ::send(fds_[1], &f, sizeof f, 0); }

  sc::Result send(const can::Frame& frame) override {
    sent.push_back(frame);
    return {};
  }
  sc::Result receive(sc::Received& out) override {
    out = sc::Received{};
    can::Frame f{};
    if (::recv(fds_[0], &f, sizeof f, 0) != static_cast<ssize_t>(sizeof f))
      return sc::Result{sc::Status::WouldBlock, EAGAIN, {}};
    out.kind = sc::Received::Kind::Frame;
    out.frame = f;
    syncs_read += f.id == can::part_spec(can::Link{}, can::Part::Sync).id;
    return {};
  }
  sc::Result reopen() override { return {}; }

  // Written by the loop's thread only, read after it returned.
  std::vector<can::Frame> sent;
  std::uint32_t syncs_read = 0;

 private:
  int fds_[2] = {-1, -1};
};

}  // namespace

TEST_CASE("the SYNC loop steps on every SYNC and stops at rest after a stop request", "[linux]") {
  ControllerRig rig(can::Pacing::Sync);
  PairPort port;
  lt::Session session(rig.node, port, lt::SessionConfig{}, [](std::string_view) {});
  Arm arm(rig.node.config.link);
  lt::clear_stop();

  std::atomic<bool> loop_done{false};
  std::atomic<int> syncs{0};
  std::thread feeder([&] {
    for (const can::Frame& f : arm.feedback(btdmp::test::kReferenceStart)) port.feed(f);
    for (const can::Frame& f : arm.features(0b11)) port.feed(f);
    port.feed(arm.command(can::CommandCode::Start, rig.core.model->hash));
    // 100 periods under way, then the stop; SYNCs go on (as the arm's would) until the loop
    // has brought the arm to rest, or 2000 periods at most.
    for (int k = 0; k < 2100 && !loop_done; ++k) {
      if (k == 100) lt::request_stop();
      port.feed(arm.next_sync());
      for (const can::Frame& f : arm.feedback(btdmp::test::kReferenceStart)) port.feed(f);
      ++syncs;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  lt::run_sync_paced(session, [&port] { return port.loop_fd(); });
  loop_done = true;
  feeder.join();
  session.finish(1);
  lt::clear_stop();

  const can::NodeCounters& c = rig.node.counters;
  CHECK(rig.node.state == can::RunState::Hold);
  CHECK(can::node_at_rest(rig.node));
  CHECK(c.cycles == port.syncs_read);  // one cycle per SYNC read, none without one
  CHECK(c.cycles <= static_cast<std::uint32_t>(syncs.load()));
  CHECK(c.cycles > 0);
  CHECK(c.setpoints == c.cycles);  // started before the first SYNC: one setpoint per SYNC
  CHECK(count_id(port.sent, can::part_spec(rig.node.config.link, can::Part::SetpointFd).id) ==
        c.setpoints);
  CHECK(rig.node.rx.counts[static_cast<int>(can::RxResult::Ok)] == session.stats().frames_in);
  // Start's 3 frames, then SYNC + feedback per period (the last feedback may be unread).
  CHECK(session.stats().frames_in + 1 >= 3 + 2 * c.cycles);
}

TEST_CASE("the free-running loop never runs more cycles than periods passed", "[linux]") {
  ControllerRig rig(can::Pacing::FreeRunning);
  PairPort port;
  lt::Session session(rig.node, port, lt::SessionConfig{}, [](std::string_view) {});
  lt::clear_stop();
  std::thread stopper([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    lt::request_stop();
  });
  const auto t0 = std::chrono::steady_clock::now();
  lt::run_free_running(session, 1000);
  const auto elapsed_us =
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0)
          .count();
  stopper.join();
  lt::clear_stop();

  const std::uint64_t cycles = rig.node.counters.cycles;
  const std::uint64_t periods = static_cast<std::uint64_t>(elapsed_us) / 1000;
  INFO("cycles " << cycles << ", skipped " << session.stats().skipped_periods << ", periods "
                 << periods);
  CHECK(cycles >= 1);
  // Each deadline on the grid is either run once or skipped, never run in a burst to catch up.
  CHECK(cycles + session.stats().skipped_periods <= periods + 1);
  CHECK(rig.node.counters.deadline_misses == session.stats().late_cycles);
  // Stopped the whole time: at rest, so the stop ended it at the first cycle after the request.
  CHECK(rig.node.state == can::RunState::Stopped);
}
