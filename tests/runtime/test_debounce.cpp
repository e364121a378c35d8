// Condition debouncing and the no-progress guard (docs/controller.md, "Debounce and the
// no-progress fault"): schedules computed by hand from the rule "a change is seen at the first
// sample at least debounce_us after the first sample that showed it".
#include <cstring>
#include <vector>

#include <catch2/catch.hpp>

#include "btdmp/rt/controller.hpp"
#include "btdmp/rt/testing.hpp"
#include "reference_model.hpp"

using namespace btdmp;
using rt::Fault;
using rt::Status;

namespace {

// A one-node tree, Condition "feature 0 is true": the root status is what the tree sees of
// feature 0, cycle by cycle. No actions, no DMPs.
const rt::Node kCondNodes[] = {{rt::NodeKind::Condition, 0, 0, 0}};
const rt::ConditionSpec kCondSpecs[] = {{0, rt::CompareOp::IsTrue, rt::real(0.5)}};
constexpr rt::Capacity kCondCap{1, 1, 1, 2, 64, 1};

rt::Model condition_model(const std::uint32_t* debounce_us) {
  rt::Model m{kCondNodes, 1, kCondSpecs, 1, nullptr, 0, nullptr, 0, nullptr, 0, nullptr, 0, 2, 1};
  m.debounce_us = debounce_us;
  return m;
}

// Fallback [Condition "feature 0 is true", Action 0]: while feature 0 is false the tree starts
// Action 0, and starts it again after every Success (a loop when the action changes nothing).
const rt::Node kLoopNodes[] = {{rt::NodeKind::Fallback, 1, 2, 0},
                               {rt::NodeKind::Condition, 0, 0, 0},
                               {rt::NodeKind::Action, 0, 0, 0}};
const rt::ActionSpec kLoopActions[] = {{0, 1}};
const std::uint16_t kLoopChain[] = {0};
// One position dimension, one basis function: goal, centre, width, weight.
const rt::real kLoopParams[] = {rt::real(0.1), 1, 1, 0};
const rt::DmpSpec kLoopDmps[] = {{1, false, 1, 4, 100, 1, 0, 1, 3}};
constexpr rt::Capacity kLoopCap{3, 1, 1, 2, 64, 2};

rt::Model loop_model(const std::uint32_t* debounce_us, std::uint16_t max_repeats) {
  rt::Model m{kLoopNodes,  3, kCondSpecs, 1, kLoopActions, 1, kLoopChain, 1, kLoopDmps, 1,
              kLoopParams, 4, 2,          2};
  m.debounce_us = debounce_us;
  m.max_repeats = max_repeats;
  return m;
}

rt::Config config(std::uint32_t period_us) {
  rt::Config c;
  c.period_us = period_us;
  c.watchdog_us = 2 * period_us;
  c.limits.max_speed = 100;
  c.limits.max_acceleration = 1e4;
  return c;
}

template <rt::Capacity C>
struct Rig {
  rt::Controller<C> ctl;
  rt::Inputs in{};
  rt::Outputs out{};
  std::uint32_t period_us;

  Rig(const rt::Model& model, std::uint32_t period) : period_us(period) {
    REQUIRE(ctl.init(model, config(period)) == rt::InitError::Ok);
  }
  rt::StepResult step() {
    in.now_us += period_us;
    in.stamp_us = in.now_us;
    return ctl.step(in, out);
  }
};

// Steps `raw.size()` cycles with feature 0 = raw[k] and returns the cycles the tree saw it true.
std::vector<bool> seen(const std::uint32_t* debounce_us, std::uint32_t period_us,
                       const std::vector<int>& raw) {
  const rt::Model m = condition_model(debounce_us);
  Rig<kCondCap> rig(m, period_us);
  std::vector<bool> out;
  for (const int v : raw) {
    rig.in.features[0] = rt::real(v);
    rig.step();
    out.push_back(rig.out.status == Status::Success);
  }
  return out;
}

std::vector<int> pulse(std::size_t length, std::size_t from, std::size_t to) {
  std::vector<int> v(length, 0);
  for (std::size_t k = from; k < to && k < length; ++k) v[k] = 1;
  return v;
}

std::size_t first_true(const std::vector<bool>& v) {
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (v[k]) return k;
  }
  return v.size();
}

}  // namespace

TEST_CASE("debounce at 1 kHz: a 5 ms flicker is never seen, a lasting change 5 ms after") {
  const std::uint32_t d[] = {5000, 0};
  // Flicker at cycles 10..14: five samples, the last 4 ms after the first, so it never reaches
  // 5 ms. A 6-sample pulse (20..25) is seen from cycle 25, exactly 5 ms after it began, and its
  // end (raw false from 26) is debounced too: seen at 31.
  std::vector<int> raw = pulse(60, 10, 15);
  for (std::size_t k = 20; k < 26; ++k) raw[k] = 1;
  for (std::size_t k = 40; k < 60; ++k) raw[k] = 1;  // lasting from cycle 40
  const std::vector<bool> s = seen(d, 1000, raw);
  for (std::size_t k = 0; k < 60; ++k) {
    const bool expected = (k >= 25 && k <= 30) || k >= 45;
    INFO("cycle " << k);
    CHECK(s[k] == expected);
  }
  // The change back (true -> false) is debounced the same way.
  std::vector<int> back(40, 1);
  for (std::size_t k = 10; k < 40; ++k) back[k] = 0;
  const std::vector<bool> b = seen(d, 1000, back);
  for (std::size_t k = 0; k < 40; ++k) CHECK(b[k] == (k < 15));
}

TEST_CASE("debounce at other periods: the first sample at least the time after the change") {
  const std::uint32_t d[] = {5000, 0};
  // 2.5 ms period: 5 ms is exactly two periods, seen two samples after the change.
  CHECK(first_true(seen(d, 2500, pulse(20, 6, 20))) == 8);
  // 3 ms period: two samples (0 and 3 ms) fall short of 5 ms, the third (6 ms) is seen.
  CHECK(first_true(seen(d, 3000, pulse(20, 6, 20))) == 8);
  CHECK(first_true(seen(d, 3000, pulse(20, 6, 8))) == 20);  // a 2-sample flicker: never
  // 0.25 ms period (4 kHz): 20 periods.
  CHECK(first_true(seen(d, 250, pulse(60, 6, 60))) == 26);
  CHECK(first_true(seen(d, 250, pulse(60, 6, 26))) == 60);
}

TEST_CASE("debounce: the first sample is taken as is, a zero time and no table see every sample") {
  const std::uint32_t d[] = {5000, 0};
  CHECK(seen(d, 1000, {1, 1, 0, 1}) == std::vector<bool>{true, true, true, true});
  const std::uint32_t zero[] = {0, 0};
  const std::vector<int> raw = {0, 1, 0, 0, 1, 1, 0, 1};
  std::vector<bool> expected;
  for (const int v : raw) expected.push_back(v != 0);
  CHECK(seen(zero, 1000, raw) == expected);
  CHECK(seen(nullptr, 1000, raw) == expected);
}

TEST_CASE("a debounce of 0 keeps the controller bit for bit as without a table") {
  const std::uint32_t zero[6] = {};
  rt::Model filtered = test::reference_model();
  filtered.debounce_us = zero;
  using Ctl = rt::Controller<test::kReferenceCapacity>;
  Ctl a, b;
  rt::Config c;
  c.limits.max_speed = 100;
  c.limits.max_acceleration = 1e4;
  c.limits.max_angular_speed = 100;
  c.limits.max_angular_acceleration = 1e4;
  REQUIRE(a.init(test::reference_model(), c).ok());
  REQUIRE(b.init(filtered, c).ok());
  rt::Inputs in{};
  for (int i = 0; i < 3; ++i) in.position[i] = test::kReferenceStart[i];
  for (int i = 0; i < 4; ++i) in.quaternion[i] = test::kReferenceStart[3 + i];
  std::uint32_t lcg = 12345;
  int switches = 0;
  for (int k = 0; k < 3000; ++k) {
    if (k % 37 == 0) {  // a new random feature vector now and then: the tree switches branches
      for (int f = 0; f < 6; ++f) {
        lcg = lcg * 1664525u + 1013904223u;
        in.features[f] = rt::real((lcg >> 16) & 1u);
      }
    }
    in.now_us += 1000;
    in.stamp_us = in.now_us;
    rt::Outputs oa{}, ob{};
    REQUIRE(a.step(in, oa) == b.step(in, ob));
    REQUIRE(std::memcmp(oa.position, ob.position, sizeof oa.position) == 0);
    REQUIRE(std::memcmp(oa.velocity, ob.velocity, sizeof oa.velocity) == 0);
    REQUIRE(std::memcmp(oa.quaternion, ob.quaternion, sizeof oa.quaternion) == 0);
    REQUIRE(oa.active_action == ob.active_action);
    REQUIRE(oa.status == ob.status);
    REQUIRE(oa.fault == ob.fault);
    if (k > 0 && oa.active_action != rt::kNoAction) ++switches;
  }
  CHECK(switches > 0);  // the run played motion, not only held
}

TEST_CASE("validate rejects a debounce time above kMaxDebounceUs, naming the feature") {
  const std::uint32_t d[] = {0, rt::kMaxDebounceUs + 1};
  const rt::ModelCheck r = rt::validate(condition_model(d), kCondCap);
  CHECK(r == rt::ModelError::BadDebounce);
  CHECK(r.table == rt::Table::Features);
  CHECK(r.index == 1);
  CHECK(r.found == rt::kMaxDebounceUs + 1);
  CHECK(r.allowed == rt::kMaxDebounceUs);
  const std::uint32_t ok[] = {rt::kMaxDebounceUs, 0};
  CHECK(rt::validate(condition_model(ok), kCondCap).ok());
  CHECK(std::string(rt::to_string(rt::Table::Features)) == "feature");
}

namespace {

// Runs the loop model: each time Action 0 plays, reports it finished at once (Success) and steps
// on; `between(start)` runs while the start-th play is under way. Returns the plays before the
// fault, or -1 when no fault came within `limit` plays.
template <class F>
int plays_until_fault(Rig<kLoopCap>& rig, int limit, F between) {
  int plays = 0;
  for (int k = 0; k < 10 * limit; ++k) {
    const rt::StepResult r = rig.step();
    if (r == rt::StepResult::Fault) return plays;
    if (rig.out.active_action == 0) {
      between(plays);
      ++plays;
      rt::ControllerTestHook::finish_action(rig.ctl, Status::Success);
    }
    if (plays > limit) break;
  }
  return -1;
}

}  // namespace

TEST_CASE("an action that succeeds without changing the state faults after max_repeats") {
  const rt::Model m = loop_model(nullptr, 2);
  Rig<kLoopCap> rig(m, 1000);
  // The first play and two ineffective repeats run; the third repeat is refused.
  CHECK(plays_until_fault(rig, 20, [](int) {}) == 3);
  CHECK(rig.out.fault == Fault::NoProgress);
  CHECK(rig.out.active_action == rt::kNoAction);
  CHECK(std::string(rt::to_string(Fault::NoProgress)).find("no progress") == 0);
  // Recorded in the trace, as the last event of the fault's cycle.
  const rt::TraceLog& t = rig.ctl.trace();
  bool traced = false;
  for (std::uint16_t i = 0; i < t.size(); ++i) {
    traced |= t.at(i).kind == rt::TraceKind::Fault &&
              t.at(i).value == static_cast<std::uint8_t>(Fault::NoProgress);
  }
  CHECK(traced);
  // Holds: the command stays where it was, the fault stays latched.
  rt::real held = rig.out.position[0];
  for (int k = 0; k < 20; ++k) {
    CHECK(rig.step() == rt::StepResult::Fault);
    CHECK(rig.out.position[0] == held);
    CHECK(rig.out.velocity[0] == 0);
  }
  // clear_fault starts the count afresh.
  rig.ctl.clear_fault();
  CHECK(plays_until_fault(rig, 20, [](int) {}) == 3);
}

TEST_CASE("max_repeats 0 never faults, 1 refuses the first ineffective repeat") {
  {
    const rt::Model m = loop_model(nullptr, 0);
    Rig<kLoopCap> rig(m, 1000);
    CHECK(plays_until_fault(rig, 50, [](int) {}) == -1);
  }
  const rt::Model m = loop_model(nullptr, 1);
  Rig<kLoopCap> rig(m, 1000);
  CHECK(plays_until_fault(rig, 20, [](int) {}) == 2);
}

TEST_CASE("a change of the features the tree sees resets the repeat count") {
  const rt::Model m = loop_model(nullptr, 2);
  Rig<kLoopCap> rig(m, 1000);
  // Feature 1 (read by no condition) changes during the third play: the count restarts, so
  // three more plays run before the fault: 6 in all.
  const int plays = plays_until_fault(rig, 30, [&](int play) {
    if (play == 2) rig.in.features[1] = 1;
  });
  CHECK(plays == 6);
}

TEST_CASE("a flicker shorter than the debounce does not reset the repeat count") {
  // Feature 1 debounced for 50 ms: a one-sample flicker during a play is never seen, so the
  // loop is still found after the first play and two repeats.
  const std::uint32_t d[] = {0, 50'000};
  const rt::Model m = loop_model(d, 2);
  Rig<kLoopCap> rig(m, 1000);
  int flicker_at = -1;
  const int plays = plays_until_fault(rig, 30, [&](int play) {
    if (play == 1) {
      rig.in.features[1] = 1;
      rig.step();  // one sample with the flicker: the play is still running
      rig.in.features[1] = 0;
      flicker_at = play;
    }
  });
  CHECK(flicker_at == 1);
  CHECK(plays == 3);
}

TEST_CASE("the loop is found when the action really plays its DMP to the end") {
  // tau = 1 s at 1 kHz: each play runs 1000 cycles, then the Fallback starts it again.
  const rt::Model m = loop_model(nullptr, 1);
  Rig<kLoopCap> rig(m, 1000);
  int plays = 0;
  bool was_playing = false;
  int fault_cycle = -1;
  for (int k = 0; k < 10'000 && fault_cycle < 0; ++k) {
    if (rig.step() == rt::StepResult::Fault) fault_cycle = k;
    const bool playing = rig.out.active_action == 0;
    if (playing && !was_playing) ++plays;
    was_playing = playing;
  }
  CHECK(plays == 2);  // the first play and one ineffective repeat
  CHECK(rig.out.fault == Fault::NoProgress);
  // Each play: the start cycle, 1000 integration cycles (the last one reports Success), then
  // the cycle whose tick reads the Success; the fault comes with the second restart.
  CHECK(fault_cycle > 2000);
  CHECK(fault_cycle < 2010);
}

TEST_CASE("the filter on three features at once, against a hand-computed schedule") {
  // P = 1 ms; feature 0 needs 2 ms, feature 1 none, feature 2 3 ms. Features 0 and 2 change
  // together at sample 1; feature 2 flickers back at sample 4, which restarts the wait of both.
  const std::uint32_t d[] = {2000, 0, 3000};
  rt::Model m = condition_model(d);
  m.feature_count = 3;
  rt::FeatureFilterStorage<3> storage;
  rt::FeatureFilter f = storage.view();
  const int raw[9][3] = {{0, 0, 0}, {1, 0, 1}, {1, 1, 1}, {1, 1, 1}, {1, 1, 0},
                         {1, 1, 1}, {1, 1, 1}, {1, 1, 1}, {1, 1, 1}};
  // What the tree sees after each sample, worked out from the rule (docs/controller.md):
  // 0: taken as is. 1: both changes pending (runs 0 ms). 2: feature 1 passes through at once.
  // 3: feature 0 has held 2 ms (settled), feature 2 only 2 of its 3 ms: nothing commits.
  // 4: feature 2 equals the seen 0 again, its run restarts (0 ms). 5: it differs again (0 ms).
  // 6, 7: 1 and 2 ms. 8: 3 ms, every debounced feature settled: 0 and 2 commit together.
  // (Each feature on its own would have let the tree see feature 0 alone from sample 3.)
  const int seen[9][3] = {{0, 0, 0}, {0, 0, 0}, {0, 1, 0}, {0, 1, 0}, {0, 1, 0},
                          {0, 1, 0}, {0, 1, 0}, {0, 1, 0}, {1, 1, 1}};
  // The change counter moves at the first sample and where any seen value changes.
  const bool moved[9] = {true, false, true, false, false, false, false, false, true};
  std::uint32_t generation = f.generation;
  for (int k = 0; k < 9; ++k) {
    rt::real in[3];
    for (int i = 0; i < 3; ++i) in[i] = rt::real(raw[k][i]);
    rt::debounce(f, m, in, 1000);
    INFO("sample " << k);
    for (int i = 0; i < 3; ++i) CHECK(f.value[i] == rt::real(seen[k][i]));
    CHECK((f.generation != generation) == moved[k]);
    generation = f.generation;
  }
  // reset: the next sample is taken as is, and counts as a change.
  rt::reset(f);
  const rt::real zeros[3] = {0, 0, 0};
  rt::debounce(f, m, zeros, 1000);
  CHECK(f.value[0] == 0);
  CHECK(f.value[2] == 0);
  CHECK(f.generation != generation);
}

namespace {

// Feeds `raw` (one row of feature_count values per sample) through a fresh filter and returns
// what the tree saw after each sample.
std::vector<std::vector<int>> filtered(const rt::Model& m, std::uint32_t period_us,
                                       const std::vector<std::vector<int>>& raw) {
  rt::FeatureFilterStorage<rt::kMaxFeatures> storage;
  rt::FeatureFilter f = storage.view();
  std::vector<std::vector<int>> out;
  for (const std::vector<int>& row : raw) {
    rt::real in[rt::kMaxFeatures] = {};
    for (std::size_t i = 0; i < row.size(); ++i) in[i] = rt::real(row[i]);
    rt::debounce(f, m, in, period_us);
    std::vector<int> v;
    for (std::size_t i = 0; i < row.size(); ++i) v.push_back(static_cast<int>(f.value[i]));
    out.push_back(v);
  }
  return out;
}

}  // namespace

TEST_CASE("a pick-up whose second feature flickers at the end of its wait is seen whole") {
  // The O3 recovery failure (docs/experiments.md): 1 kHz control, 30 Hz camera (a frame holds
  // 33 samples), S0 and SHOVEL both debounced 66 ms. At sample 100 S0 goes 1 -> 0 and SHOVEL
  // 0 -> 1 in the same frame; SHOVEL reads 0 in the frame of samples 166-198 (a flip), 1 after.
  // Per feature, S0 would be seen alone from 166 to 264: S0 = 0 with SHOVEL = 0, the state of
  // the ball in flight. Jointly: SHOVEL's relation to the seen 0 changes at 166 and at 199, so
  // it settles at 199 + 66 = 265, when both commit; until then the tree sees the old state.
  const std::uint32_t d[] = {66'000, 66'000};
  rt::Model m = condition_model(d);
  std::vector<std::vector<int>> raw;
  for (int k = 0; k < 400; ++k) {
    const int s0 = k < 100 ? 1 : 0;
    const int shovel = k < 100 || (k >= 166 && k <= 198) ? 0 : 1;
    raw.push_back({s0, shovel});
  }
  const std::vector<std::vector<int>> s = filtered(m, 1000, raw);
  for (int k = 0; k < 400; ++k) {
    INFO("sample " << k);
    CHECK(s[k] == (k < 265 ? std::vector<int>{1, 0} : std::vector<int>{0, 1}));
  }
}

TEST_CASE("a feature that never stops changing is sampled and held, and delays no other") {
  // Feature 0 takes the value k at sample k (a continuous reading), feature 1 (boolean) goes to
  // 1 at sample 2; both debounced 3 ms at 1 ms. Feature 0 differs from what the tree sees from
  // sample 1 on and is settled from 4 (0, 1, 2, 3 ms), but feature 1 has held its change only
  // 2 ms then, so nothing commits before 5, where both have: the tree sees (5, 1), feature 1
  // 3 ms after its change, as it would alone. Feature 0 then differs again from 6 (6 != 5),
  // settles at 9 and commits its value 9: a sample-and-hold refreshed every 4 samples.
  const std::uint32_t d[] = {3000, 3000};
  rt::Model m = condition_model(d);
  std::vector<std::vector<int>> raw;
  for (int k = 0; k < 14; ++k) raw.push_back({k, k >= 2 ? 1 : 0});
  const std::vector<std::vector<int>> want = {{0, 0}, {0, 0}, {0, 0}, {0, 0}, {0, 0},
                                              {5, 1}, {5, 1}, {5, 1}, {5, 1}, {9, 1},
                                              {9, 1}, {9, 1}, {9, 1}, {13, 1}};
  CHECK(filtered(m, 1000, raw) == want);
}

namespace {

// The rule restated over the whole history, for boolean features (an independent reference:
// no timers, only the definition). seen(k) = seen(k-1) with the features of time 0 passed
// through, and all debounced features set to raw(k) when one of them differs from seen(k-1) and
// each debounced f has read the same value at every sample of [k - m_f, k] after the first
// (m_f = the fewest periods that reach D_f): a sample m_f periods after the last change.
std::vector<std::vector<int>> reference(const std::vector<std::uint32_t>& d,
                                        std::uint32_t period_us,
                                        const std::vector<std::vector<int>>& raw) {
  std::vector<std::vector<int>> out{raw[0]};
  for (std::size_t k = 1; k < raw.size(); ++k) {
    std::vector<int> s = out.back();
    bool differs = false, settled = true;
    for (std::size_t f = 0; f < d.size(); ++f) {
      if (d[f] == 0) {
        s[f] = raw[k][f];
        continue;
      }
      differs |= raw[k][f] != s[f];
      const std::size_t m = (d[f] + period_us - 1) / period_us;
      for (std::size_t j = k >= m ? k - m : 0; j < k; ++j) settled &= raw[j][f] == raw[k][f];
    }
    if (differs && settled) {
      for (std::size_t f = 0; f < d.size(); ++f) s[f] = raw[k][f];
    }
    out.push_back(s);
  }
  return out;
}

}  // namespace

TEST_CASE("the filter equals the rule's reference on random flickering camera streams") {
  std::uint32_t lcg = 2024;
  const auto next = [&lcg](std::uint32_t n) {
    lcg = lcg * 1664525u + 1013904223u;
    return (lcg >> 8) % n;
  };
  const std::uint32_t periods[] = {1000, 2500, 3000};
  const std::uint32_t times[] = {0, 1000, 2500, 5000, 7000, 33'000, 66'000};
  int commits = 0, held_back = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const std::uint32_t period = periods[next(3)];
    const std::size_t n = 1 + next(6);
    std::vector<std::uint32_t> d(n);
    for (std::uint32_t& t : d) t = times[next(7)];
    // Camera frames of 1-40 samples; per frame each feature changes for good (5 %) or reads
    // inverted for that frame only (10 %).
    std::vector<int> truth(n);
    for (int& v : truth) v = static_cast<int>(next(2));
    std::vector<std::vector<int>> raw;
    while (raw.size() < 600) {
      std::vector<int> frame = truth;
      for (std::size_t f = 0; f < n; ++f) {
        const std::uint32_t r = next(100);
        if (r < 5)
          truth[f] = frame[f] = 1 - truth[f];
        else if (r < 15)
          frame[f] = 1 - frame[f];
      }
      for (std::uint32_t s = 1 + next(40); s > 0 && raw.size() < 600; --s) raw.push_back(frame);
    }
    std::vector<std::uint32_t> dm = d;
    dm.resize(rt::kMaxFeatures);
    rt::Model m = condition_model(dm.data());
    m.feature_count = static_cast<std::uint16_t>(n);
    const std::vector<std::vector<int>> got = filtered(m, period, raw);
    const std::vector<std::vector<int>> want = reference(d, period, raw);
    for (std::size_t k = 0; k < raw.size(); ++k) {
      INFO("trial " << trial << " sample " << k << " period " << period << " features " << n);
      REQUIRE(got[k] == want[k]);
      if (k > 0 && got[k] != got[k - 1]) ++commits;
      if (k > 0 && got[k] != raw[k]) ++held_back;
    }
  }
  CHECK(commits > 1000);    // the streams made the filter change its output often
  CHECK(held_back > 1000);  // and hold changes back often
}

namespace {

// Sequence [feature 0 is false, feature 1 is false]: Success exactly while the tree sees both
// false (S0 = 0 with SHOVEL = 0: the ball in flight).
const rt::Node kBothFalseNodes[] = {{rt::NodeKind::Sequence, 1, 2, 0},
                                    {rt::NodeKind::Condition, 0, 0, 0},
                                    {rt::NodeKind::Condition, 0, 0, 1}};
const rt::ConditionSpec kBothFalseSpecs[] = {{0, rt::CompareOp::LessEq, rt::real(0.5)},
                                             {1, rt::CompareOp::LessEq, rt::real(0.5)}};
constexpr rt::Capacity kBothFalseCap{3, 1, 1, 2, 64, 2};

}  // namespace

TEST_CASE("through the controller, the tree never sees half of the flickering pick-up") {
  // The pick-up of the test above, fed to a controller whose tree succeeds only on S0 = 0 with
  // SHOVEL = 0. The raw input holds that state at cycles 166-198 (SHOVEL's flip), so without a
  // debounce the tree sees it there; with 66 ms on both features, never.
  const auto run = [](const std::uint32_t* d) {
    rt::Model m{kBothFalseNodes, 3, kBothFalseSpecs, 2, nullptr, 0, nullptr, 0,
                nullptr,         0, nullptr,         0, 2,       2};
    m.debounce_us = d;
    Rig<kBothFalseCap> rig(m, 1000);
    std::vector<int> both_false;
    for (int k = 0; k < 400; ++k) {
      rig.in.features[0] = rt::real(k < 100 ? 1 : 0);
      rig.in.features[1] = rt::real(k < 100 || (k >= 166 && k <= 198) ? 0 : 1);
      rig.step();
      if (rig.out.status == Status::Success) both_false.push_back(k);
    }
    return both_false;
  };
  const std::uint32_t none[] = {0, 0};
  std::vector<int> flip;
  for (int k = 166; k <= 198; ++k) flip.push_back(k);
  CHECK(run(none) == flip);
  const std::uint32_t d[] = {66'000, 66'000};
  CHECK(run(d).empty());
}

// The debounce's arrays are the caller's, sized for the model: init refuses a filtered model
// without them or with fewer entries than features, and needs none for an unfiltered model.
TEST_CASE("init asks for the debounce's storage only when the model filters, and checks its size") {
  const std::uint32_t d[] = {5000, 0};
  const rt::Model filtered = condition_model(d);  // 2 features
  const rt::Model plain = condition_model(nullptr);
  rt::ControllerCore core;
  rt::NodeState nodes[3];
  const rt::Config c = config(1000);
  rt::FeatureFilterStorage<1> small;
  rt::FeatureFilterStorage<2> exact;
  const auto with = [&](const rt::FeatureFilter& f) {
    return rt::Storage{nodes, 3, nullptr, nullptr, nullptr, 0, f};
  };
  CHECK(rt::init(core, filtered, kCondCap, c, with({})).error == rt::InitError::BadStorage);
  CHECK(rt::init(core, filtered, kCondCap, c, with(small.view())).error ==
        rt::InitError::BadStorage);
  CHECK(rt::init(core, filtered, kCondCap, c, with(exact.view())).ok());
  CHECK(core.filter.value == exact.value);
  CHECK(rt::init(core, plain, kCondCap, c, with({})).ok());
}
