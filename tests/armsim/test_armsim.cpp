// btdmp armsim over the in-process loopback: the real controller node (rt::can::ControllerNode over
// the rt controller) and the ODE arm exchange frames exactly as on a bus. Checked: each scenario
// succeeds on both buses, the commanded trajectory is `btdmp sim`'s to the wire's quantisation,
// and under injected faults (loss, blackout, corrupted CRCs) the controller holds in time,
// reports, keeps its limits and resumes only after ResetFault.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "btdmp/armsim/arm.hpp"
#include "btdmp/armsim/check.hpp"
#include "btdmp/armsim/loopback.hpp"
#include "btdmp/learn/learn.hpp"

namespace {

using namespace btdmp;
namespace can = rt::can;

// Models learned once per run from tools/demos with the learner's defaults (as tests/sim).
const learn::LearnedModel& learned(const std::string& name) {
  static const std::map<std::string, learn::LearnedModel> models = [] {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                      ("btdmp-armsim-tests-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    std::map<std::string, learn::LearnedModel> m;
    for (const char* s : {"O1", "O2", "O3"}) {
      const std::string csv = std::string(BTDMP_DEMOS_DIR) + "/" + s + ".csv";
      m[s] = learn::learn_files({csv}, (dir / (std::string(s) + ".json")).string(), {});
    }
    std::filesystem::remove_all(dir);
    return m;
  }();
  return models.at(name);
}

struct Poses {
  std::vector<plant::Pose> commanded;
};

sim::TrialConfig trial(plant::Scenario s, std::uint64_t seed, Poses* record) {
  sim::TrialConfig c;
  c.scenario = s;
  c.seed = seed;
  if (record != nullptr)
    c.on_step = [record](const sim::StepRecord& r) { record->commanded.push_back(r.commanded); };
  return c;
}

struct Run {
  armsim::ArmResult arm;
  std::vector<can::Frame> controller_frames;  // everything the node sent, before any fault
  can::NodeCounters counters{};
  std::uint32_t bad_crc = 0;
};

Run run_loopback(const sim::SimModel& m, const sim::TrialConfig& tc, can::Bus bus,
                 std::uint32_t period_us, armsim::LoopbackConfig lc = {},
                 armsim::ArmConfig ac = {}) {
  const sim::TrialScene probe(m.model(), m.names(), tc);
  const std::uint32_t watchdog = lc.controller.watchdog_us;
  const bool own_watchdog = watchdog != rt::Config{}.watchdog_us;
  lc.controller = probe.controller_config();
  if (own_watchdog) lc.controller.watchdog_us = watchdog;
  lc.controller.period_us = period_us;
  lc.node.link.bus = bus;
  Run run;
  lc.on_controller_frame = [&run](const can::Frame& f, std::uint64_t) {
    run.controller_frames.push_back(f);
  };
  armsim::Loopback loop(m.model(), lc);
  ac.link.bus = bus;
  ac.period_us = period_us;
  ac.model_hash = m.model().hash;
  run.arm = armsim::run_arm(loop, m.model(), m.names(), tc, ac);
  run.counters = loop.node().counters;
  run.bad_crc = loop.node().rx.counts[static_cast<int>(can::RxResult::BadCrc)];
  return run;
}

// Largest position and orientation difference over the cycles both trajectories have.
struct Gap {
  double position = 0, angle = 0;
  std::size_t cycles = 0;
};
Gap gap(const Poses& a, const Poses& b) {
  Gap g;
  g.cycles = std::min(a.commanded.size(), b.commanded.size());
  for (std::size_t i = 0; i < g.cycles; ++i) {
    g.position = std::max(g.position, (a.commanded[i].p - b.commanded[i].p).norm());
    g.angle = std::max(g.angle, a.commanded[i].q.angularDistance(b.commanded[i].q));
  }
  return g;
}

}  // namespace

TEST_CASE("armsim over the loopback succeeds in O1, O2, O3 on both buses, on sim's trajectory",
          "[armsim]") {
  for (const char* name : {"O1", "O2", "O3"}) {
    const sim::SimModel m(learned(name));
    const plant::Scenario s = *plant::parse_scenario(name);
    Poses ref;
    const sim::TrialResult direct = sim::run_trial(m.model(), m.names(), trial(s, 3, &ref));
    REQUIRE(direct.success);
    for (const can::Bus bus : {can::Bus::Fd, can::Bus::Classic}) {
      INFO(name << (bus == can::Bus::Fd ? " FD" : " classic"));
      Poses got;
      // Classic at 1 kHz (beyond its 50 % load budget, but the loopback has no bus) so that the
      // controller runs sim's cycle; its own 2 ms cycle is the next test.
      const Run r = run_loopback(m, trial(s, 3, &got), bus, 1000);
      CHECK(r.arm.trial.success);
      CHECK(r.arm.trial.actions == direct.actions);
      CHECK(r.arm.missing_setpoints == 0);
      CHECK(r.arm.e2e_errors == 0);
      CHECK(r.arm.setpoints == r.arm.cycles);
      // The end waits for a status frame (every 10 cycles) to show the root's Success.
      CHECK(std::abs(r.arm.trial.duration - direct.duration) <= 0.010 + 1e-9);
      const Gap g = gap(got, ref);
      CHECK(g.cycles + 10 >= ref.commanded.size());
      // Bounds (docs/can.md, "btdmp armsim"): two quanta of the wire, the controller reading
      // quantised feedback and the arm applying the decoded setpoint (FD 0.5 um each, classic
      // 8 um; quaternion <= 7e-5 rad), plus the plant's response to the quantised command.
      // Measured at seed 3: FD 0.94 um, 5.3e-5 rad; classic 17.2 um, 3.8e-5 rad.
      CHECK(g.position <= (bus == can::Bus::Fd ? 2e-6 : 25e-6));
      CHECK(g.angle <= 2e-4);
    }
  }
}

TEST_CASE("armsim on classic CAN at its own 2 ms cycle succeeds", "[armsim]") {
  const sim::SimModel m(learned("O1"));
  const Run r = run_loopback(m, trial(plant::Scenario::O1, 2, nullptr), can::Bus::Classic, 2000);
  INFO(r.arm.trial.reason);
  CHECK(r.arm.trial.success);
  CHECK(r.arm.missing_setpoints == 0);
  CHECK(r.arm.e2e_errors == 0);
  // Two plant steps per cycle: the plant time is twice the cycles' count of milliseconds.
  CHECK(r.arm.trial.duration == Approx(r.arm.cycles * 0.002).margin(1e-9));
}

TEST_CASE("armsim: the controller refuses Start for another model", "[armsim]") {
  const sim::SimModel m(learned("O1"));
  const sim::SimModel other(learned("O2"));
  REQUIRE(m.model().hash != other.model().hash);
  const sim::TrialConfig tc = trial(plant::Scenario::O1, 1, nullptr);
  armsim::LoopbackConfig lc;
  lc.controller = sim::TrialScene(m.model(), m.names(), tc).controller_config();
  armsim::Loopback loop(other.model(), lc);
  armsim::ArmConfig ac;
  ac.model_hash = m.model().hash;
  CHECK_THROWS_WITH(armsim::run_arm(loop, m.model(), m.names(), tc, ac),
                    Catch::Contains("the controller did not start"));
  CHECK(loop.node().counters.refused == 1);
}

namespace {

// The controller's frames decoded in order: the setpoints (one per cycle it ran while not
// Stopped), the status messages and the EMCYs.
struct Decoded {
  std::vector<can::SetpointMsg> setpoints;
  std::vector<can::StatusMsg> statuses;
  std::vector<can::EmcyMsg> emcy;
};

Decoded decode(const std::vector<can::Frame>& frames, const can::Link& link) {
  Decoded d;
  can::Assembler sp{}, st{};
  can::assembler_init(sp, can::setpoint_parts(link));
  can::assembler_init(st, can::status_parts(link));
  can::SetpointMsg s{};
  can::StatusMsg status{};
  for (const can::Frame& f : frames) {
    const can::Part part = can::part_for_id(link, f.id);
    REQUIRE(part != can::Part::Count_);
    const std::uint8_t counter = can::part_spec(link, part).profile == can::Profile::None
                                     ? 0
                                     : can::e2e_counter(can::part_spec(link, part), f);
    if (can::setpoint_parts(link) & can::part_bit(part)) {
      REQUIRE(can::decode_setpoint(link, f, s) == can::CodecError::Ok);
      if (can::assembler_add(sp, part, counter)) d.setpoints.push_back(s);
    } else if (can::status_parts(link) & can::part_bit(part)) {
      REQUIRE(can::decode_status(link, f, status) == can::CodecError::Ok);
      if (can::assembler_add(st, part, counter)) d.statuses.push_back(status);
    } else if (part == can::Part::EmcyController) {
      can::EmcyMsg e{};
      REQUIRE(can::decode_emcy(link, f, e) == can::CodecError::Ok);
      d.emcy.push_back(e);
    }
  }
  return d;
}

double norm3(const rt::real* v) {
  return std::sqrt(double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2]);
}

// The setpoints at which a commanded step breaks the controller's limits, read back from the FD
// frames: speed and acceleration (velocity difference per cycle), linear and angular, and the
// position step. The margins are the wire's quanta: velocity 5e-5 m/s per axis, angular 5e-4
// rad/s, position 0.5 um.
bool is_feedback(const can::Frame& f) {
  return f.id == can::part_spec(can::Link{}, can::Part::FeedbackFd).id;
}

// A feedback outage (dropped or corrupted frames) over cycles [from, from + n) with a 10 ms
// watchdog: the controller holds at the watchdog, reports it, brakes inside its limits and
// resumes after the arm's ResetFault; the task still succeeds.
void check_outage(bool corrupt, std::uint32_t from, std::uint32_t n) {
  const sim::SimModel m(learned("O1"));
  armsim::LoopbackConfig lc;
  lc.controller.watchdog_us = 10'000;
  lc.tamper = [=](can::Frame& f, armsim::Hop hop, std::uint32_t cycle) {
    if (hop != armsim::Hop::ToController || !is_feedback(f) || cycle < from || cycle >= from + n)
      return true;
    f.data[0] ^= 0x01;  // the CRC's low byte
    return corrupt;
  };
  armsim::ArmConfig ac;
  ac.reset_faults = true;
  ac.reset_after = 50;
  const Run r = run_loopback(m, trial(plant::Scenario::O1, 1, nullptr), can::Bus::Fd, 1000, lc, ac);
  INFO(r.arm.trial.reason);
  CHECK(r.arm.trial.success);
  CHECK(r.bad_crc == (corrupt ? n : 0));
  CHECK(r.arm.faults == std::vector<std::string>{"stale-input"});
  CHECK(r.arm.resets == 1);
  const Decoded d = decode(r.controller_frames, can::Link{});
  // One EMCY for the fault (code 0x1000, fault StaleInput), one "error reset" when it clears.
  REQUIRE(d.emcy.size() == 2);
  CHECK(d.emcy[0].code == 0x1000);
  CHECK(d.emcy[0].fault == static_cast<std::uint8_t>(rt::Fault::StaleInput));
  CHECK(d.emcy[1].code == 0);
  // The last good feedback came before SYNC `from` (node time (from - 1) ms); the watchdog is 10
  // cycles: the hold must come at cycle from - 1 + 10 (age > 10 ms at the 11th) .. + 2.
  const std::uint32_t last_good = from - 1;
  CHECK(d.emcy[0].cycle >= last_good + 10);
  CHECK(d.emcy[0].cycle <= last_good + 10 + 2);
  // Statuses: Fault from the hold until the reset, never Running in between.
  std::size_t i = 0;
  while (i < d.statuses.size() && d.statuses[i].state != can::RunState::Fault) ++i;
  REQUIRE(i < d.statuses.size());
  std::size_t faulted = 0;
  for (; i < d.statuses.size() && d.statuses[i].state == can::RunState::Fault; ++i) {
    CHECK(d.statuses[i].fault == static_cast<std::uint8_t>(rt::Fault::StaleInput));
    ++faulted;
  }
  CHECK(faulted >= 5);  // 50 cycles of hold at one status per 10 cycles
  REQUIRE(i < d.statuses.size());
  CHECK(d.statuses[i].state == can::RunState::Running);
  CHECK(d.statuses[i].fault == 0);
  // Braking while held: the commanded speed never grows between the hold and the reset.
  const std::uint32_t stopped_cycles = r.counters.cycles - r.counters.setpoints;
  const std::size_t hold = d.emcy[0].cycle - stopped_cycles - 1;
  for (std::size_t k = hold + 1; k < hold + 50 && k < d.setpoints.size(); ++k)
    CHECK(norm3(d.setpoints[k].velocity) <= norm3(d.setpoints[k - 1].velocity) + 1e-4);
  CHECK(norm3(d.setpoints[hold + 45].velocity) == 0);
  // Every step keeps the limits, the one into the hold too: the fault hold brakes.
  const std::vector<std::size_t> over =
      armsim::limit_violations(d.setpoints, lc.controller.limits, 0.001, can::Bus::Fd);
  CHECK(over.empty());
}

}  // namespace

TEST_CASE("armsim: a 20 ms feedback blackout holds at the watchdog, resumes after ResetFault",
          "[armsim]") {
  check_outage(false, 2000, 20);
}

TEST_CASE("armsim: corrupted feedback CRCs are rejected, hold at the watchdog, resume after reset",
          "[armsim]") {
  check_outage(true, 3000, 30);
}

TEST_CASE("armsim: a 20 ms blackout under the watchdog (66 ms) is ridden through", "[armsim]") {
  const sim::SimModel m(learned("O1"));
  armsim::LoopbackConfig lc;
  lc.tamper = [](can::Frame& f, armsim::Hop hop, std::uint32_t cycle) {
    return !(hop == armsim::Hop::ToController && is_feedback(f) && cycle >= 2000 && cycle < 2020);
  };
  const Run r = run_loopback(m, trial(plant::Scenario::O1, 1, nullptr), can::Bus::Fd, 1000, lc);
  CHECK(r.arm.trial.success);
  CHECK(r.arm.faults.empty());
  CHECK(decode(r.controller_frames, can::Link{}).emcy.empty());
}

TEST_CASE("armsim: 10 % frame loss both ways keeps the limits and the task", "[armsim]") {
  const sim::SimModel m(learned("O1"));
  std::mt19937_64 rng(12);
  std::uint32_t dropped = 0;
  armsim::LoopbackConfig lc;
  lc.tamper = [&](can::Frame&, armsim::Hop, std::uint32_t cycle) {
    if (cycle < 5) return true;  // Start and its answer go through; the run does not
    const bool drop = std::uniform_real_distribution<double>(0, 1)(rng) < 0.1;
    dropped += drop;
    return !drop;
  };
  const Run r = run_loopback(m, trial(plant::Scenario::O1, 1, nullptr), can::Bus::Fd, 1000, lc);
  INFO(r.arm.trial.reason);
  CHECK(r.arm.trial.success);
  CHECK(r.arm.faults.empty());  // no outage reaches the 66 ms watchdog
  // A lost SYNC or a lost setpoint: about 19 % of the cycles keep the last command.
  CHECK(r.arm.missing_setpoints > r.arm.cycles / 10);
  CHECK(r.arm.missing_setpoints < r.arm.cycles * 3 / 10);
  CHECK(dropped > 0);
  const Decoded d = decode(r.controller_frames, can::Link{});
  CHECK(d.emcy.empty());
  CHECK(armsim::limit_violations(d.setpoints, rt::Limits{}, 0.001, can::Bus::Fd).empty());
}
