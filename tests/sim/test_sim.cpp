// btdmp::sim: learned models of the committed demos run by the runtime against the ODE plant.
#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "btdmp/learn/learn.hpp"
#include "btdmp/learn/model_bt.hpp"
#include "btdmp/sim/sim.hpp"

namespace {

using namespace btdmp;

// Models learned once per test run from tools/demos with the learner's defaults, as
// `btdmp learn` and `btdmp merge` make them.
class Models {
 public:
  static const learn::LearnedModel& get(const std::string& name) {
    static Models m;
    return m.models_.at(name);
  }

 private:
  Models() {
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("btdmp-sim-tests-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    std::vector<learn::LearnedModel> singles;
    for (const char* s : {"O1", "O2", "O3"}) {
      const std::string csv = std::string(BTDMP_DEMOS_DIR) + "/" + s + ".csv";
      models_[s] = learn::learn_files({csv}, (dir / (std::string(s) + ".json")).string(), {});
      singles.push_back(models_[s]);
    }
    models_["combined"] = learn::merge_models(singles, {"O1", "O2", "O3"}).model;
    std::filesystem::remove_all(dir);
  }
  std::map<std::string, learn::LearnedModel> models_;
};

sim::TrialConfig trial(plant::Scenario s, std::uint64_t seed) {
  sim::TrialConfig c;
  c.scenario = s;
  c.seed = seed;
  return c;
}

bool ran(const sim::TrialResult& r, const std::string& prefix) {
  return std::any_of(r.actions.begin(), r.actions.end(),
                     [&](const std::string& a) { return a.rfind(prefix, 0) == 0; });
}

}  // namespace

TEST_CASE("the single-demo O1 model succeeds in O1", "[sim]") {
  const sim::SimModel m(Models::get("O1"));
  int ok = 0;
  std::string failures;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const sim::TrialResult r =
        sim::run_trial(m.model(), m.names(), trial(plant::Scenario::O1, seed));
    ok += r.success ? 1 : 0;
    if (!r.success) failures += "seed " + std::to_string(seed) + ": " + r.reason + "\n";
  }
  INFO(failures);
  CHECK(ok >= 9);  // measured 10/10 (25/25 over seeds 1-25, docs/sim.md)
  CHECK(plant::Plant::ode_message_count() == 0);
}

TEST_CASE("the combined model switches to O2 when S1 becomes occupied during the scoop", "[sim]") {
  const sim::SimModel m(Models::get("combined"));
  sim::TrialConfig c = trial(plant::Scenario::O1, 1);
  c.disturbances.push_back(sim::parse_disturbance_spec("S1-occupied@1.0"));
  const sim::TrialResult r = sim::run_trial(m.model(), m.names(), c);
  INFO(r.reason);
  CHECK(r.success);  // judged against S2: the duck occupies S1 at the end
  CHECK(ran(r, "O2_"));
  CHECK(!ran(r, "O1_t1"));  // O1's carry to S1 never started
}

TEST_CASE("a trial is deterministic for its seed", "[sim]") {
  const sim::SimModel m(Models::get("O1"));
  sim::TrialConfig c = trial(plant::Scenario::O1, 7);
  c.time_limit = 4.0;
  const sim::TrialResult a = sim::run_trial(m.model(), m.names(), c);
  const sim::TrialResult b = sim::run_trial(m.model(), m.names(), c);
  CHECK(a == b);
  c.seed = 8;
  sim::TrialResult other = sim::run_trial(m.model(), m.names(), c);
  other.seed = a.seed;  // the seed field differs by construction: compare what the trial did
  CHECK(!(other == a));
}

TEST_CASE("disturbance specs KIND@SECONDS are parsed, bad ones rejected with a named error",
          "[sim]") {
  const sim::ScheduledDisturbance d = sim::parse_disturbance_spec("OBS-free@2.5");
  CHECK(d.kind == plant::Disturbance::ObstacleFree);
  CHECK(d.at == 2.5);
  CHECK(sim::parse_disturbance_spec("ball-drop@0").kind == plant::Disturbance::BallDrop);
  for (const char* bad :
       {"OBS", "OBS@", "@1", "obstacle@1", "OBS@-1", "OBS@1s", "OBS@nan", "S1-occupied@1@2"}) {
    INFO(bad);
    REQUIRE_THROWS_AS(sim::parse_disturbance_spec(bad), sim::SimError);
    try {
      sim::parse_disturbance_spec(bad);
    } catch (const sim::SimError& e) {
      CHECK(std::string(e.what()).find(std::string("bad --disturb '") + bad + "'") == 0);
    }
  }
}

TEST_CASE("a model feature the plant lacks is an error naming it", "[sim]") {
  const sim::SimModel m(Models::get("O1"));
  sim::ModelNames names = m.names();
  std::replace(names.features.begin(), names.features.end(), std::string("OBS"),
               std::string("OBSTACLE"));
  CHECK_THROWS_WITH(sim::run_trial(m.model(), names, trial(plant::Scenario::O1, 1)),
                    Catch::Contains("model feature 'OBSTACLE' is not provided by the plant"));
}

TEST_CASE("tracking-error statistics are the median and population std", "[sim]") {
  const sim::ErrorStats s = sim::error_stats({0.006, 0.001, 0.003, 0.002});
  CHECK(s.median == Approx(0.0025));
  CHECK(s.std == Approx(std::sqrt(3.5e-6)));  // mean 0.003; squares 9, 4, 0, 1 (e-6) / 4
  CHECK(sim::error_stats({0.5, 0.1, 0.2}).median == 0.2);
  CHECK(sim::error_stats({}) == sim::ErrorStats{});

  // A 20-step trial: the recorded errors are those of the poses the trace sees.
  const sim::SimModel m(Models::get("O1"));
  sim::TrialConfig c = trial(plant::Scenario::O1, 1);
  c.time_limit = 0.02;
  std::vector<double> tr, rot;
  c.on_step = [&](const sim::StepRecord& step) {
    REQUIRE(step.action >= 0);  // O1_t0 plays from the first cycle: every step counts
    tr.push_back((step.commanded.p - step.actual.p).norm());
    rot.push_back(step.commanded.q.angularDistance(step.actual.q));
  };
  const sim::TrialResult r = sim::run_trial(m.model(), m.names(), c);
  CHECK(r.reason == "timeout");
  REQUIRE(tr.size() == 20);
  CHECK(r.translation_error == tr);
  CHECK(r.orientation_error == rot);
  const sim::Summary sum = sim::summarize({r});
  CHECK(sum.translation == sim::error_stats(tr));
  CHECK(sum.orientation == sim::error_stats(rot));
  CHECK(sum.success_rate == 0.0);
}

TEST_CASE("sim: the ideal profile is the default trial bit for bit, realistic sets its figures",
          "[sim]") {
  const sim::SimModel m(Models::get("O1"));
  const sim::TrialConfig plain = trial(plant::Scenario::O1, 4);
  sim::TrialConfig ideal = plain;
  sim::apply_profile(ideal, plant::Profile::Ideal);
  CHECK(ideal.profile == plant::Profile::Ideal);
  CHECK(ideal.flip_prob == plain.flip_prob);
  CHECK(ideal.ball_jitter == plain.ball_jitter);
  CHECK(sim::run_trial(m.model(), m.names(), ideal) == sim::run_trial(m.model(), m.names(), plain));
  sim::TrialConfig real = plain;
  sim::apply_profile(real, plant::Profile::Realistic);
  CHECK(real.profile == plant::Profile::Realistic);
  CHECK(real.flip_prob == 0.01);
  CHECK(real.ball_jitter == 0.02);
}

TEST_CASE("sim: the default end hold is max(0.1 s, largest debounce + largest latency + a frame)",
          "[sim]") {
  const sim::SimModel m(Models::get("O1"));
  rt::Model model = m.model();  // the learned tables, with a debounce table of our own
  std::vector<std::uint32_t> debounce(model.feature_count, 0);
  REQUIRE(debounce.size() >= 2);
  const auto hold_us = [&](plant::Profile p, std::optional<double> explicit_hold = {}) {
    sim::TrialConfig c = trial(plant::Scenario::O1, 1);
    sim::apply_profile(c, p);
    c.end_hold = explicit_hold;
    return sim::TrialScene(model, m.names(), c).controller_config().end_hold_us;
  };
  // By hand, camera at 30 Hz; realistic latency up to 2 frames, ideal 0.
  SECTION("no debounce table: the 0.1 s floor under both profiles") {
    CHECK(sim::default_end_hold(model, plant::Profile::Ideal) == 0.1);
    CHECK(hold_us(plant::Profile::Ideal) == 100'000u);
    // Realistic: 0 + 2/30 + 1/30 = 0.1 s, the floor again.
    CHECK(hold_us(plant::Profile::Realistic) == 100'000u);
  }
  SECTION("66 ms debounce (the realistic models' proposal), on one feature of several") {
    debounce[1] = 66'000;
    debounce[0] = 33'000;
    model.debounce_us = debounce.data();
    // Realistic: 0.066 + 2/30 + 1/30 = 0.166 s. Ideal: 0.066 + 1/30 = 0.0993 s, below the floor.
    CHECK(sim::default_end_hold(model, plant::Profile::Realistic) == Approx(0.166).margin(1e-12));
    CHECK(hold_us(plant::Profile::Realistic) == 166'000u);
    CHECK(hold_us(plant::Profile::Ideal) == 100'000u);
    SECTION("an explicit end hold wins, 0 included") {
      CHECK(hold_us(plant::Profile::Realistic, 0.25) == 250'000u);
      CHECK(hold_us(plant::Profile::Realistic, 0.0) == 0u);
    }
  }
  SECTION("a 200 ms debounce on the last feature") {
    debounce.back() = 200'000;
    model.debounce_us = debounce.data();
    // Ideal: 0.2 + 1/30 = 0.23333 s; realistic: 0.2 + 3/30 = 0.3 s.
    CHECK(hold_us(plant::Profile::Ideal) == 233'333u);
    CHECK(hold_us(plant::Profile::Realistic) == 300'000u);
  }
}
