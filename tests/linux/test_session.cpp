// The controller daemon's decisions (targets/linux/src/session.cpp) behind a scripted bus: what
// it does per SYNC, on a full tx queue, a lost interface, error frames, kernel drops, late cycles
// and a shutdown. Expected values come from the protocol (docs/can.md) and the scripts, not from
// earlier runs.
#include <catch2/catch.hpp>
#include <string>

#include "linux_rig.hpp"

using namespace btdmp::linux_test;
namespace lt = btdmp::linux_target;

namespace {

struct Fixture {
  ControllerRig rig;
  ScriptedPort port;
  std::vector<std::string> log;
  lt::Session session;
  Arm arm;
  std::uint64_t now = 1'000'000;

  explicit Fixture(can::Pacing pacing = can::Pacing::Sync)
      : rig(pacing),
        session(rig.node, port, lt::SessionConfig{},
                [this](std::string_view s) { log.emplace_back(s); }),
        arm(rig.node.config.link) {}

  const can::Link& link() const { return rig.node.config.link; }
  std::uint32_t id(can::Part p) const { return can::part_spec(link(), p).id; }

  // Feedback at the reference start pose and the features of the first Sequence, then Start.
  void start() {
    queue_all(port, arm.feedback(btdmp::test::kReferenceStart));
    queue_all(port, arm.features(0b11));
    port.queue_frame(arm.command(can::CommandCode::Start, rig.core.model->hash));
    session.drain(now);
    REQUIRE(rig.node.state == can::RunState::Running);
  }
  // One bus period: SYNC, then the arm's feedback (as the arm sends it after the SYNC).
  void sync_period() {
    now += 1000;
    port.queue_frame(arm.next_sync());
    queue_all(port, arm.feedback(btdmp::test::kReferenceStart));
    session.drain(now);
    session.poll(now);
  }
};

// The last status message sent: each of its four frames decodes its own fields.
can::StatusMsg last_status(const Fixture& f) {
  can::StatusMsg s{};
  for (const can::Frame& fr : f.port.sent) {
    const can::Part p = can::part_for_id(f.link(), fr.id);
    if (can::status_parts(f.link()) & can::part_bit(p))
      REQUIRE(can::decode_status(f.link(), fr, s) == can::CodecError::Ok);
  }
  return s;
}

}  // namespace

TEST_CASE("SYNC pacing: one setpoint per SYNC, every frame valid for the arm", "[linux]") {
  Fixture f;
  f.start();
  f.port.sent.clear();
  const std::uint64_t out_before = f.session.stats().frames_out;
  for (int k = 0; k < 50; ++k) f.sync_period();
  CHECK(f.rig.node.counters.cycles == 50);
  CHECK(count_id(f.port.sent, f.id(can::Part::SetpointFd)) == 50);
  // The arm's receiver accepts every frame the controller sent, in order, without a gap.
  can::Receiver rx{};
  REQUIRE(can::receiver_init(rx, f.link(), can::Role::Arm, 1) == can::CodecError::Ok);
  for (const can::Frame& fr : f.port.sent) {
    INFO("id " << fr.id);
    CHECK(can::receive(rx, fr, nullptr) == can::RxResult::Ok);
  }
  CHECK(f.session.stats().frames_out - out_before == f.port.sent.size());
  CHECK(f.rig.node.rx.counts[static_cast<int>(can::RxResult::Ok)] == f.session.stats().frames_in);
}

TEST_CASE("a full tx queue drops the frame, counts a TxOverflow and never retries", "[linux]") {
  Fixture f;
  f.start();
  REQUIRE(f.rig.node.config.status_every == 10);
  for (int k = 1; k < 10; ++k) f.sync_period();
  f.port.sent.clear();
  const int calls_before = f.port.send_calls;
  // The 10th cycle after Start sends 5 frames (docs/can.md): the setpoint and the status message
  // (4 frames, due on cycles 10, 20, ... of the run). The kernel refuses all five.
  f.port.send_results = {sc::Status::NoBuffer, sc::Status::WouldBlock, sc::Status::NoBuffer,
                         sc::Status::NoBuffer, sc::Status::NoBuffer};
  f.now += 1000;
  f.port.queue_frame(f.arm.next_sync());
  f.session.drain(f.now);
  CHECK(f.port.send_calls - calls_before == 5);  // each tried once, none retried
  CHECK(f.port.sent.empty());
  CHECK(f.session.stats().tx_dropped == 5);
  CHECK(f.rig.node.counters.tx_overflow == 5);
  CHECK(f.rig.node.state == can::RunState::Running);  // a lost frame is no fault
  // The next cycle goes out: one setpoint, no status (due every 10 cycles).
  f.now += 1000;
  f.port.queue_frame(f.arm.next_sync());
  f.session.drain(f.now);
  CHECK(f.port.send_calls - calls_before == 6);
  REQUIRE(f.port.sent.size() == 1);
  CHECK(f.port.sent[0].id == f.id(can::Part::SetpointFd));
}

TEST_CASE("a lost interface holds, retries at a bounded rate, reports once back", "[linux]") {
  Fixture f;
  f.start();
  f.port.queue_status(sc::Status::Down);
  f.session.drain(f.now);
  CHECK(f.session.link_down());
  CHECK(f.rig.node.state == can::RunState::Fault);
  CHECK(can::node_fault_code(f.rig.node) == static_cast<std::uint8_t>(can::NodeFault::LinkDown));
  REQUIRE(f.log.size() == 2);
  CHECK(f.log[0].find("vcan0: receive: interface down; holding") == 0);
  CHECK(f.log[1].find("fault 0x44 (CAN interface down) at cycle 0: holding") == 0);

  // Down for 1 s, polled every ms: reopen tried at most once per 100 ms, the same error logged
  // once.
  f.port.sent.clear();
  for (int i = 0; i < 12; ++i) f.port.reopen_results.push_back(sc::Status::Down);
  const std::uint64_t down_at = f.now;
  for (int ms = 1; ms <= 1000; ++ms) f.session.poll(down_at + 1000u * ms);
  CHECK(f.port.reopen_calls == 10);  // at 100, 200, ..., 1000 ms
  CHECK(f.port.sent.empty());        // nothing goes out while down (heartbeats are dropped)
  CHECK(f.session.stats().down_dropped > 0);
  REQUIRE(f.log.size() == 3);
  CHECK(f.log[2] == "vcan0: interface is not up: Network is down");

  // Back: the EMCY the node raised while down goes out first, naming LinkDown.
  f.port.reopen_results.clear();
  f.session.poll(down_at + 1'100'000);
  CHECK_FALSE(f.session.link_down());
  REQUIRE_FALSE(f.port.sent.empty());
  REQUIRE(f.port.sent[0].id == f.id(can::Part::EmcyController));
  can::EmcyMsg e{};
  REQUIRE(can::decode_emcy(f.link(), f.port.sent[0], e) == can::CodecError::Ok);
  CHECK(e.fault == static_cast<std::uint8_t>(can::NodeFault::LinkDown));
  CHECK(e.code == 0x8100);  // CiA 301 communication error
  // The fault stays latched until a reset command; then the node resumes.
  f.sync_period();
  CHECK(f.rig.node.state == can::RunState::Fault);
  f.now += 100;
  f.port.queue_frame(f.arm.command(can::CommandCode::ResetFault));
  f.session.drain(f.now);
  CHECK(f.rig.node.state == can::RunState::Running);
  CHECK(f.session.stats().link_down == 1);
  CHECK(f.session.stats().fault_counts[static_cast<int>(can::NodeFault::LinkDown)] == 1);
}

TEST_CASE("a send that finds the interface down takes the same path", "[linux]") {
  Fixture f;
  f.start();
  f.port.send_results = {sc::Status::Down};
  f.sync_period();
  CHECK(f.session.link_down());
  CHECK(f.rig.node.state == can::RunState::Fault);
  CHECK(f.session.stats().link_down == 1);
}

TEST_CASE("error frames: bus-off holds, error-passive is counted, kernel drops too", "[linux]") {
  Fixture f;
  f.start();
  sc::ErrorInfo passive{};
  passive.error_passive = true;
  f.port.queue_error(passive);
  f.session.drain(f.now);
  CHECK(f.rig.node.counters.error_passive == 1);
  CHECK(f.rig.node.state == can::RunState::Running);

  f.port.queue_frame(f.arm.next_sync(), 7);  // the kernel dropped 7 frames before this one
  f.session.drain(f.now + 1000);
  CHECK(f.session.stats().rx_dropped == 7);
  CHECK(f.rig.node.counters.rx_overflow == 1);

  sc::ErrorInfo off{};
  off.bus_off = true;
  f.port.sent.clear();
  f.port.queue_error(off);
  f.session.drain(f.now + 1500);
  CHECK(f.rig.node.counters.bus_off == 1);
  CHECK(f.rig.node.state == can::RunState::Fault);
  CHECK(count_id(f.port.sent, f.id(can::Part::EmcyController)) == 1);
  CHECK(last_status(f).fault == static_cast<std::uint8_t>(can::NodeFault::BusOff));
  CHECK(f.session.stats().error_frames == 2);
}

TEST_CASE("error frames: the state and CAN_ERR_CNT counters reach the status frame", "[linux]") {
  Fixture f;
  f.start();
  f.port.sent.clear();
  for (int k = 0; k < 10; ++k) f.sync_period();  // a periodic status before any error frame
  can::StatusMsg s = last_status(f);
  CHECK(s.bus.state == can::BusState::NotReported);
  CHECK_FALSE(s.bus.counters_valid);
  CHECK(s.bus.tec == 0);
  CHECK(s.bus.rec == 0);

  sc::ErrorInfo passive{};
  passive.error_passive = true;
  passive.has_counters = true;
  passive.tx_errors = 136;  // TEC above 127: error passive (ISO 11898-1)
  passive.rx_errors = 9;
  f.port.queue_error(passive);
  f.session.drain(f.now);
  f.port.sent.clear();
  for (int k = 0; k < 10; ++k) f.sync_period();
  s = last_status(f);
  CHECK(s.bus.state == can::BusState::ErrorPassive);
  CHECK(s.bus.counters_valid);
  CHECK(s.bus.tec == 136);
  CHECK(s.bus.rec == 9);

  // Bus-off sends a status at once; it carries the counters of the same error frame.
  sc::ErrorInfo off{};
  off.bus_off = true;
  off.has_counters = true;
  off.tx_errors = 255;
  off.rx_errors = 12;
  f.port.sent.clear();
  f.port.queue_error(off);
  f.session.drain(f.now + 500);
  s = last_status(f);
  CHECK(s.bus.state == can::BusState::BusOff);
  CHECK(s.bus.tec == 255);
  CHECK(s.bus.rec == 12);
}

TEST_CASE("a flood is read at most 256 frames per drain", "[linux]") {
  Fixture f;
  can::Frame junk{};
  junk.id = 0x555;
  junk.len = 8;
  for (int i = 0; i < 1000; ++i) f.port.queue_frame(junk);
  f.session.drain(f.now);
  CHECK(f.port.receive_calls == 256);
  CHECK(f.port.reads.size() == 744);
  CHECK(f.rig.node.rx.counts[static_cast<int>(can::RxResult::UnexpectedId)] == 256);
}

TEST_CASE("shutdown: hold until at rest, then the last status frame", "[linux]") {
  Fixture f;
  f.start();
  for (int k = 0; k < 200; ++k) f.sync_period();  // moving along the first DMP
  REQUIRE_FALSE(can::node_at_rest(f.rig.node));
  f.session.begin_shutdown(f.now);
  int cycles = 0;
  while (!f.session.done(f.now) && cycles < 1000) {
    f.sync_period();
    ++cycles;
  }
  CHECK(can::node_at_rest(f.rig.node));
  CHECK(cycles < 500);  // came to rest on its own, before the 0.5 s limit
  f.port.sent.clear();
  f.session.finish(f.now);
  REQUIRE(f.port.sent.size() == 4);  // the status message: main, counters, model, bus
  CHECK(last_status(f).state == can::RunState::Hold);
}

TEST_CASE("shutdown without SYNCs ends at the 0.5 s limit", "[linux]") {
  Fixture f;
  f.start();
  for (int k = 0; k < 200; ++k) f.sync_period();
  f.session.begin_shutdown(f.now);
  CHECK_FALSE(f.session.done(f.now + 499'999));
  CHECK(f.session.done(f.now + 500'000));
}

TEST_CASE("a stopped controller is at rest: shutdown is done at once", "[linux]") {
  Fixture f;
  f.session.begin_shutdown(f.now);
  CHECK(f.session.done(f.now));
}

TEST_CASE("free-running deadlines: on time, late, skipped periods", "[linux]") {
  // Ran the cycle due at 10'000 with a 1000 us period.
  CHECK(lt::next_deadline(10'000, 10'400, 1000).deadline == 11'000);
  CHECK(lt::next_deadline(10'000, 10'400, 1000).skipped == 0);
  CHECK(lt::next_deadline(10'000, 11'000, 1000).skipped == 0);  // exactly at the next: on time
  const lt::NextDeadline late = lt::next_deadline(10'000, 11'001, 1000);
  CHECK(late.deadline == 12'000);
  CHECK(late.skipped == 1);
  const lt::NextDeadline later = lt::next_deadline(10'000, 13'500, 1000);
  CHECK(later.deadline == 14'000);  // 11, 12 and 13 ms overrun: skipped, not run in a burst
  CHECK(later.skipped == 3);
}

TEST_CASE("free-running: node_cycle per period, a late cycle is a DeadlineMiss", "[linux]") {
  Fixture f(can::Pacing::FreeRunning);
  f.session.cycle(f.now);  // stopped: the node's clock starts (feedback is stamped with it)
  f.start();
  f.port.sent.clear();
  for (int k = 0; k < 20; ++k) {
    f.now += 1000;
    queue_all(f.port, f.arm.feedback(btdmp::test::kReferenceStart));
    f.session.drain(f.now);
    f.session.cycle(f.now);
  }
  CHECK(f.rig.node.counters.cycles == 21);
  CHECK(count_id(f.port.sent, f.id(can::Part::SetpointFd)) == 20);
  f.session.late(3, f.now);
  CHECK(f.rig.node.counters.deadline_misses == 1);
  CHECK(f.session.stats().skipped_periods == 3);
  for (int k = 0; k < 10; ++k) f.session.cycle(f.now += 1000);  // the next status is due
  INFO("status of cycle " << last_status(f).cycle);
  CHECK(last_status(f).deadline_misses == 1);
}

TEST_CASE("the summary line reports counts by receive result and the faults", "[linux]") {
  Fixture f;
  f.start();
  can::Frame bad = f.arm.next_sync();
  f.sync_period();
  std::vector<can::Frame> fb = f.arm.feedback(btdmp::test::kReferenceStart);
  fb[0].data[0] ^= 0xFF;  // the CRC field: 2 frames with a bad CRC
  f.port.queue_frame(fb[0]);
  f.port.queue_frame(fb[0]);
  bad.len = 2;  // SYNC with a wrong length
  f.port.queue_frame(bad);
  f.session.drain(f.now);
  sc::ErrorInfo off{};
  off.bus_off = true;
  f.port.queue_error(off);
  f.session.drain(f.now);
  const std::string s = f.session.summary();
  INFO(s);
  CHECK(s.find("cycles 1, setpoints 1, commands 1 (refused 0); rx ok 5,") == 0);  // 3 + 2
  CHECK(s.find("bad-crc 2") != std::string::npos);
  CHECK(s.find("wrong-length 1") != std::string::npos);
  CHECK(s.find("faults CAN controller bus-off x1;") != std::string::npos);
  CHECK(s.find("bus-off 1") != std::string::npos);
}

TEST_CASE("free-running: feedback before the first cycle is not stale at that cycle", "[linux]") {
  // The arm's feedback and Start reach the node before its first node_cycle (they were queued
  // when the daemon first drained the socket): the feedback is as old as its arrival, not as
  // old as the node's clock before any cycle.
  Fixture f(can::Pacing::FreeRunning);
  f.start();
  f.now += 1000;
  f.session.cycle(f.now);
  CHECK(f.rig.core.fault == btdmp::rt::Fault::None);
  CHECK(f.rig.node.state == can::RunState::Running);
}

TEST_CASE("SYNC timeout: runs from the Start, not from a SYNC seen while stopped", "[linux]") {
  // An arm in lockstep sends SYNC, waits for the controller's answer, then sends Start: on a slow
  // machine (the CAN VM under TCG) that took 300 ms, and the first poll after Start held the arm
  // with SyncLost at once.
  Fixture f;
  f.port.queue_frame(f.arm.next_sync());
  f.session.drain(f.now);
  f.now += 300'000;
  f.start();
  f.session.poll(f.now + 1000);
  CHECK(f.rig.node.state == can::RunState::Running);
  // Running, the timeout holds as before: no SYNC for more than 50 ms.
  f.session.poll(f.now + 50'000);
  CHECK(f.rig.node.state == can::RunState::Running);
  f.session.poll(f.now + 50'001);
  CHECK(f.rig.node.state == can::RunState::Fault);
  CHECK(can::node_fault_code(f.rig.node) == static_cast<std::uint8_t>(can::NodeFault::SyncLost));
}
