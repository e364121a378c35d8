// The candump log reader, btdmp can-check's checks and btdmp replay, on frames written by hand
// and on a log recorded over the loopback.
#include <unistd.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "btdmp/armsim/arm.hpp"
#include "btdmp/armsim/candump.hpp"
#include "btdmp/armsim/check.hpp"
#include "btdmp/armsim/loopback.hpp"
#include "btdmp/learn/learn.hpp"

namespace {

using namespace btdmp;
namespace can = rt::can;

TEST_CASE("candump: classic, FD, extended, error and remote lines are read as written",
          "[armsim]") {
  const armsim::LogFrame c = armsim::parse_log_line("(1700000000.123456) vcan0 123#11223344");
  CHECK(c.time_us == 1700000000123456ull);
  CHECK(c.iface == "vcan0");
  CHECK(c.frame.id == 0x123);
  CHECK(c.frame.len == 4);
  CHECK(c.frame.flags == 0);
  CHECK(c.frame.data[0] == 0x11);
  CHECK(c.frame.data[3] == 0x44);

  // FD, flags digit 1 = BRS; 12 bytes is an FD length.
  const armsim::LogFrame f =
      armsim::parse_log_line("(0000000001.000002) can1 302##1000102030405060708090A0B");
  CHECK(f.time_us == 1000002);
  CHECK(f.frame.flags == (can::kFlagFd | can::kFlagBrs));
  CHECK(f.frame.len == 12);
  CHECK(f.frame.data[11] == 0x0B);
  CHECK(armsim::parse_log_line("(1.000000) x 302##0AA").frame.flags == can::kFlagFd);
  // can-utils 2023 (Debian 12's candump in the CAN VM) writes FDF too: flags 5 = FDF | BRS. This
  // line is armsim's first feedback frame as that candump logged it from vcan0.
  const armsim::LogFrame vm = armsim::parse_log_line(
      "(1797454957.104559) vcan0 302##514390020A107A52CF51A47024B7F9FF200000000");
  CHECK(vm.frame.flags == (can::kFlagFd | can::kFlagBrs));
  CHECK(vm.frame.len == 20);
  CHECK(vm.frame.data[0] == 0x14);
  CHECK(vm.frame.data[19] == 0x00);

  const armsim::LogFrame e = armsim::parse_log_line("(1.000000) vcan0 20000040#0000000000000000");
  CHECK(e.error_frame);
  CHECK(e.frame.id == 0x40);
  const armsim::LogFrame x = armsim::parse_log_line("(1.000000) vcan0 12345678#01");
  CHECK(x.frame.flags == can::kFlagExtended);
  CHECK(x.frame.id == 0x12345678);
  CHECK(armsim::parse_log_line("(1.000000) vcan0 123#R").remote);
  CHECK(armsim::parse_log_line("(1.000000) vcan0 080#").frame.len == 0);

  // What format_log_line writes reads back as the same frame.
  can::Frame fr{0x1C1, 32, can::kFlagFd | can::kFlagBrs, {}};
  for (int i = 0; i < 32; ++i) fr.data[i] = static_cast<std::uint8_t>(7 * i + 3);
  const std::string line = armsim::format_log_line(fr, 12'345'678, "vcan0");
  CHECK(line.rfind("(0000000012.345678) vcan0 1C1##1030A11", 0) == 0);
  const armsim::LogFrame back = armsim::parse_log_line(line);
  CHECK(back.frame.id == fr.id);
  CHECK(back.frame.len == fr.len);
  CHECK(back.frame.flags == fr.flags);
  CHECK(std::equal(fr.data, fr.data + 32, back.frame.data));
}

TEST_CASE("candump: malformed lines are errors naming the line", "[armsim]") {
  for (const char* bad :
       {"123#11", "(1.0) vcan0 123#11", "(1.000000) vcan0 12#11", "(1.000000) vcan0 123#112",
        "(1.000000) vcan0 123#1122334455667788AA", "(1.000000) vcan0 123##1001122334455667788",
        "(1.000000) vcan0 123#G1", "(x.000000) vcan0 123#11", "(1.000000) vcan0 123"}) {
    INFO(bad);
    CHECK_THROWS_AS(armsim::parse_log_line(bad), armsim::LogError);
  }
  std::istringstream log("(1.000000) vcan0 123#11\n\n(1.000001) vcan0 123#1\n");
  CHECK_THROWS_WITH(armsim::read_log(log, "x.log"), Catch::StartsWith("x.log:3: "));
}

// One trial over the loopback, every frame as the arm's --log would write it.
std::vector<armsim::LogFrame> recorded(can::Bus bus, const sim::SimModel& m) {
  sim::TrialConfig tc;
  tc.scenario = plant::Scenario::O1;
  tc.time_limit = 1.0;  // a second of the task is enough frames
  armsim::LoopbackConfig lc;
  lc.controller = sim::TrialScene(m.model(), m.names(), tc).controller_config();
  lc.controller.period_us = 1000;
  lc.node.link.bus = bus;
  armsim::Loopback loop(m.model(), lc);
  armsim::ArmConfig ac;
  ac.link.bus = bus;
  ac.model_hash = m.model().hash;
  std::ostringstream text;
  ac.on_frame = [&](const can::Frame& f, armsim::Direction, std::uint64_t t) {
    text << armsim::format_log_line(f, t, "loop0") << "\n";
  };
  armsim::run_arm(loop, m.model(), m.names(), tc, ac);
  std::istringstream in(text.str());
  return armsim::read_log(in, "recorded");
}

const sim::SimModel& model_o1() {
  static const sim::SimModel m = [] {
    const std::filesystem::path out =
        std::filesystem::temp_directory_path() /
        ("btdmp-armsim-check-" + std::to_string(::getpid()) + ".json");
    learn::LearnedModel lm =
        learn::learn_files({std::string(BTDMP_DEMOS_DIR) + "/O1.csv"}, out.string(), {});
    std::filesystem::remove(out);
    return sim::SimModel(lm);
  }();
  return m;
}

std::size_t index_of(const std::vector<armsim::LogFrame>& log, std::uint32_t id, std::size_t nth) {
  for (std::size_t i = 0; i < log.size(); ++i)
    if (log[i].frame.id == id && nth-- == 0) return i;
  FAIL("no such frame");
  return 0;
}

}  // namespace

TEST_CASE("can-check: a loopback log holds on both buses; each fault is found", "[armsim]") {
  for (const can::Bus bus : {can::Bus::Fd, can::Bus::Classic}) {
    const can::Link link{bus, 1, 2};
    INFO((bus == can::Bus::Fd ? "FD" : "classic"));
    const std::vector<armsim::LogFrame> log = recorded(bus, model_o1());
    const armsim::CheckReport r = armsim::check_log(log, link, armsim::protocol_dbc());
    CHECK(r.ok());
    CHECK(r.frames == log.size());
    CHECK(r.sync == 1000);  // 1 s at 1 kHz after Start
    CHECK(r.setpoints == 1000);
    CHECK(r.problems.empty());

    // The other bus's check: every cyclic frame is in the wrong layout.
    const can::Link other{bus == can::Bus::Fd ? can::Bus::Classic : can::Bus::Fd, 1, 2};
    CHECK(armsim::check_log(log, other, armsim::protocol_dbc()).invalid_frames > 1000);

    const std::uint32_t setpoint_id =
        can::part_spec(link,
                       bus == can::Bus::Fd ? can::Part::SetpointFd : can::Part::SetpointPosition)
            .id;
    const std::uint32_t feedback_id =
        can::part_spec(link,
                       bus == can::Bus::Fd ? can::Part::FeedbackFd : can::Part::FeedbackPosition)
            .id;
    {  // a lost setpoint frame: one SYNC period without one, and the arm's counter skips
      std::vector<armsim::LogFrame> l = log;
      l.erase(l.begin() + static_cast<long>(index_of(l, setpoint_id, 500)));
      const armsim::CheckReport c = armsim::check_log(l, link, armsim::protocol_dbc());
      CHECK(c.missing_setpoints == 1);
      CHECK(c.e2e_errors == 1);
      CHECK(!c.ok());
    }
    {  // a corrupted payload bit: the CRC fails, and the next frame's counter then skips one
      std::vector<armsim::LogFrame> l = log;
      l[index_of(l, feedback_id, 300)].frame.data[4] ^= 0x10;
      const armsim::CheckReport c = armsim::check_log(l, link, armsim::protocol_dbc());
      CHECK(c.e2e_errors == 2);
      CHECK(c.invalid_frames == 0);
      CHECK(!c.ok());
    }
    {  // a wrong length and an unknown id are invalid frames
      std::vector<armsim::LogFrame> l = log;
      l[index_of(l, feedback_id, 200)].frame.len = 7;
      l[index_of(l, feedback_id, 201)].frame.id = 0x555;
      const armsim::CheckReport c = armsim::check_log(l, link, armsim::protocol_dbc());
      CHECK(c.invalid_frames == 2);
    }
    {  // two setpoints in one SYNC period
      std::vector<armsim::LogFrame> l = log;
      const std::size_t sync = index_of(l, 0x080, 700);
      l.erase(l.begin() + static_cast<long>(sync));
      const armsim::CheckReport c = armsim::check_log(l, link, armsim::protocol_dbc());
      CHECK(c.extra_setpoints == 1);
      CHECK(!c.ok());
    }
  }
}

TEST_CASE("replay reproduces a loopback log's setpoints bit for bit, and finds a changed one",
          "[armsim]") {
  for (const can::Bus bus : {can::Bus::Fd, can::Bus::Classic}) {
    INFO((bus == can::Bus::Fd ? "FD" : "classic"));
    const can::Link link{bus, 1, 2};
    const std::vector<armsim::LogFrame> log = recorded(bus, model_o1());
    rt::Config config =
        sim::TrialScene(model_o1().model(), model_o1().names(), {}).controller_config();
    can::NodeConfig node;
    node.link = link;
    const armsim::ReplayReport r = armsim::replay_log(log, model_o1().model(), config, node);
    CHECK(r.replayed_setpoints == 1000);
    CHECK(r.logged_frames == (bus == can::Bus::Fd ? 1000u : 4000u));
    CHECK(r.mismatches == 0);

    std::vector<armsim::LogFrame> changed = log;
    const std::uint32_t id = can::part_spec(link, bus == can::Bus::Fd ? can::Part::SetpointFd
                                                                      : can::Part::SetpointVelocity)
                                 .id;
    changed[index_of(changed, id, 321)].frame.data[5] ^= 0x01;
    const armsim::ReplayReport c = armsim::replay_log(changed, model_o1().model(), config, node);
    CHECK(c.mismatches == 1);
    CHECK(c.first_mismatch == (bus == can::Bus::Fd ? 321 : 4 * 321 + 2));
  }
}

TEST_CASE("can-check: setpoints beyond the speed or acceleration limit are counted", "[armsim]") {
  // 1 mm per 1 ms period is 1 m/s, under the default 1.7 m/s; 3 mm is 3 m/s, over it. A velocity
  // step of 0.1 m/s in a period is 100 m/s^2, over the default 13 m/s^2.
  std::vector<can::SetpointMsg> sp(5);
  for (std::size_t i = 0; i < sp.size(); ++i) sp[i].quaternion[0] = 1;
  sp[1].position[0] = rt::real(0.001);
  sp[2].position[0] = rt::real(0.002);
  sp[3].position[0] = rt::real(0.005);  // the 3 mm jump
  sp[4].position[0] = rt::real(0.005);
  sp[4].velocity[1] = rt::real(0.1);  // the velocity step
  const std::vector<std::size_t> over =
      armsim::limit_violations(sp, rt::Limits{}, 0.001, can::Bus::Fd);
  CHECK(over == std::vector<std::size_t>{3, 4});
  // The same motion over 2 ms periods is within both (1.5 m/s, 50 m/s^2 is still over: index 4).
  CHECK(armsim::limit_violations(sp, rt::Limits{}, 0.002, can::Bus::Fd) ==
        std::vector<std::size_t>{4});
  // Two setpoints missing before index 3 (three 1 ms periods since index 2): 3 mm in 3 ms is
  // 1 m/s, within the limit; the velocity step at index 4 (one period) is still over.
  CHECK(armsim::limit_violations(sp, rt::Limits{}, 0.001, can::Bus::Fd, {1, 1, 1, 3, 1}) ==
        std::vector<std::size_t>{4});
  // A gap does not excuse a jump beyond what its periods allow: 3 mm in 2 ms is 1.5 m/s (under
  // 1.7), 4 mm would be 2 m/s (over).
  sp[3].position[0] = rt::real(0.006);
  CHECK(armsim::limit_violations(sp, rt::Limits{}, 0.001, can::Bus::Fd, {1, 1, 1, 2, 1}) ==
        std::vector<std::size_t>{3, 4});
}

TEST_CASE("can-check: the SYNC periods from the last accepted feedback to a stale-input EMCY",
          "[armsim]") {
  const can::Link link{};
  can::TxState tx{};
  std::vector<armsim::LogFrame> log;
  auto add = [&](const can::Frame& f) {
    armsim::LogFrame lf;
    lf.frame = f;
    log.push_back(lf);
  };
  can::Frame f{};
  auto sync = [&](std::uint8_t n) {
    REQUIRE(can::encode_sync(n, f) == can::CodecError::Ok);
    add(f);
  };
  can::FeedbackMsg fb{};
  fb.quaternion[0] = 1;
  can::FrameSet set{};
  REQUIRE(can::encode_feedback(link, fb, tx, set) == can::CodecError::Ok);
  add(set.frames[0]);
  for (std::uint8_t k = 1; k <= 4; ++k) sync(k);
  // A feedback the controller rejects (bad CRC) does not reset the count.
  REQUIRE(can::encode_feedback(link, fb, tx, set) == can::CodecError::Ok);
  set.frames[0].data[5] ^= 1;
  add(set.frames[0]);
  for (std::uint8_t k = 5; k <= 12; ++k) sync(k);
  REQUIRE(can::encode_emcy(
              link, can::Part::EmcyController,
              can::EmcyMsg{0x1000, 1, static_cast<std::uint8_t>(rt::Fault::StaleInput), 12},
              f) == can::CodecError::Ok);
  add(f);
  CHECK(armsim::check_log(log, link, armsim::protocol_dbc()).stale_hold_cycles == 12);
  // A reset during the same outage faults again at once: not a second latency.
  for (std::uint8_t k = 13; k <= 40; ++k) sync(k);
  add(f);
  CHECK(armsim::check_log(log, link, armsim::protocol_dbc()).stale_hold_cycles == 12);
  log.resize(log.size() - 29);
  log.pop_back();
  CHECK(armsim::check_log(log, link, armsim::protocol_dbc()).stale_hold_cycles == -1);
}
