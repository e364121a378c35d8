// Condition flicker: short runs of a condition value are sensor noise, removed before the demo is
// split, so that a flickering demo gives the dataset D and the tree of the clean one.
#include <catch2/catch.hpp>

#include <filesystem>
#include <random>
#include <sstream>

#include "btdmp/learn/learn.hpp"
#include "btdmp/learn/model_bt.hpp"

using namespace btdmp::learn;
namespace fs = std::filesystem;

namespace {

const fs::path kDemos = fs::path(__FILE__).parent_path() / ".." / ".." / "tools" / "demos";

// A 1-D demo at 10 Hz whose single condition column S holds `values`.
Demo column_demo(const std::vector<double>& values) {
  std::ostringstream text;
  text << "t,x,S\n";
  for (std::size_t k = 0; k < values.size(); ++k) {
    text << static_cast<double>(k) * 0.1 << ',' << k << ',' << values[k] << '\n';
  }
  std::istringstream in(text.str());
  DemoOptions o;
  o.min_samples = 3;
  return parse_demo(in, "demo.csv", o);
}

std::vector<double> column(const Demo& d) {
  std::vector<double> v;
  for (Eigen::Index k = 0; k < d.conditions.rows(); ++k) v.push_back(d.conditions(k, 0));
  return v;
}

// The teacher's flip model (tools/plant, SensorConfig::flip_prob): in every frame, every binary
// feature reads inverted with probability p, independently.
Demo with_flips(Demo d, double p, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (Eigen::Index k = 0; k < d.conditions.rows(); ++k) {
    for (Eigen::Index f = 0; f < d.conditions.cols(); ++f) {
      if (u(rng) < p) d.conditions(k, f) = 1.0 - d.conditions(k, f);
    }
  }
  return d;
}

// The DMP grid does not matter for D and the tree: a small one keeps the test fast.
LearnOptions fast_options() {
  LearnOptions o;
  o.grid.basis = {20};
  o.grid.alpha = {4};
  return o;
}

LearnedModel learn_with_tree(const Demo& d) {
  LearnedModel m = learn_model({d}, fast_options());
  learn_model_bt(m);
  return m;
}

std::size_t changes(const Demo& d) {
  std::size_t n = 0;
  for (Eigen::Index k = 1; k < d.conditions.rows(); ++k) {
    n += d.conditions.row(k) != d.conditions.row(k - 1) ? 1 : 0;
  }
  return n;
}

}  // namespace

TEST_CASE("flicker: runs shorter than the minimum take the value held before them") {
  // Worked by hand with min_condition_samples = 3: the 1-sample run at 3 and the 2-sample run
  // at 8-9 go; the run of 3 ones at 14-16 stays (it is not shorter than 3).
  Demo d = column_demo({0, 0, 0, 1, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 1, 1, 1, 0, 0, 0});
  const ConditionCleaning c = clean_conditions(d);
  CHECK(column(d) ==
        std::vector<double>{0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 0, 0, 0});
  CHECK(c.min_samples == 3);
  CHECK(c.sample_period == Approx(0.1));
  REQUIRE(c.features.size() == 1);
  CHECK(c.features[0].feature == "S");
  CHECK(c.features[0].flickers == 2);
  CHECK(c.features[0].flicker_samples == 3);
  CHECK(c.features[0].longest_flicker == 2);
  CHECK(c.features[0].shortest_run == 3);  // the inner run 14-16
}

TEST_CASE("flicker: a short first run takes the value after it; a genuine change stays") {
  Demo d = column_demo({1, 0, 0, 0, 0, 2, 2, 2, 2, 2, 2});
  const ConditionCleaning c = clean_conditions(d);
  CHECK(column(d) == std::vector<double>{0, 0, 0, 0, 0, 2, 2, 2, 2, 2, 2});
  CHECK(c.features[0].flickers == 1);
  CHECK(c.features[0].shortest_run == 0);  // two runs: no inner one
}

TEST_CASE("flicker: at a genuine change the change goes where the fewest samples disagree") {
  // 0 0 0 0 | 1 1 0 | 1 ...: a change at sample 4 disagrees with 1 sample (6), at 6 or 7 with 2.
  Demo d = column_demo({0, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1});
  clean_conditions(d);
  CHECK(column(d) == std::vector<double>{0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1});
  // 0 0 0 0 | 1 1 0 0 | 1 ...: at 4 or at 8 both disagree with 2 samples; the tie keeps the latest.
  Demo e = column_demo({0, 0, 0, 0, 1, 1, 0, 0, 1, 1, 1, 1});
  const ConditionCleaning c = clean_conditions(e);
  CHECK(column(e) == std::vector<double>{0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1});
  CHECK(c.features[0].flickers == 1);
  CHECK(c.features[0].flicker_samples == 2);
}

TEST_CASE("flicker: two features read changing a sample apart change together") {
  // S0 leaves at sample 5 and SHOVEL arrives at sample 6 (one flicker moved it): the joint state
  // (0, 0) of sample 5 alone would be a 2-sample trajectory; it takes the state before it.
  std::ostringstream text;
  text << "t,x,S0,SHOVEL\n";
  for (int k = 0; k < 12; ++k) {
    text << k * 0.1 << ',' << k << ',' << (k < 5 ? 1 : 0) << ',' << (k >= 6 ? 1 : 0) << '\n';
  }
  std::istringstream in(text.str());
  Demo d = parse_demo(in, "demo.csv");
  const ConditionCleaning c = clean_conditions(d);
  CHECK(c.aligned == 1);
  const std::vector<Trajectory> tr = split_trajectories(d);
  REQUIRE(tr.size() == 2);
  CHECK(tr[0].last == 6);
  CHECK(tr[0].conditions == std::vector<double>{1, 0});
  CHECK(tr[1].conditions == std::vector<double>{0, 1});
}

TEST_CASE("flicker: the minimum is a sample count or a time over the median period") {
  DemoOptions o;
  CHECK(min_condition_run(o, 1.0 / 30) == 3);
  o.min_condition_seconds = 0.1;
  CHECK(min_condition_run(o, 1.0 / 30) == 3);  // 0.1 s at 30 Hz: 3 samples, not 4
  CHECK(min_condition_run(o, 0.001) == 100);
  CHECK(min_condition_run(o, 1.0) == 2);  // never below 2
  Demo d = column_demo({0, 0, 0, 0, 1, 1, 1, 0, 0, 0, 0});
  o.min_condition_seconds = 0.35;  // 4 samples at 10 Hz: the 3-sample run goes
  clean_conditions(d, o);
  CHECK(column(d) == std::vector<double>(11, 0.0));
}

TEST_CASE("flicker: with cleaning off a flicker is a trajectory too short to learn") {
  std::ostringstream text;
  text << "t,x,S1\n";
  for (int k = 0; k < 12; ++k) text << k * 0.1 << ',' << k << ',' << (k == 6 ? 1 : 0) << '\n';
  std::istringstream in(text.str());
  const Demo d = parse_demo(in, "demo.csv");
  CHECK(split_trajectories(d).size() == 1);  // the default removes it
  DemoOptions off;
  off.min_condition_samples = 0;
  std::string got;
  try {
    split_trajectories(d, off);
  } catch (const DemoError& e) {
    got = e.what();
  }
  // S1 turns 1 at sample 6 (line 8) and back at sample 7 (line 9): samples 6..7 are 2 samples.
  CHECK(got ==
        "demo.csv:9:0: conditions change again after only 2 samples (since line 8); a trajectory "
        "needs at least 3");
}

TEST_CASE("flicker: a flickering scoop demo gives the clean demo's D and tree") {
  const std::string scenario = GENERATE("O1", "O2", "O3");
  const double p = GENERATE(0.01, 0.02);
  const Demo clean = load_demo((kDemos / (scenario + ".csv")).string());
  const LearnedModel want = learn_with_tree(clean);
  const Dataset want_d = dataset_from_model(want);
  REQUIRE(want.bt.has_value());
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Demo flickering = with_flips(clean, p, seed);
    REQUIRE(changes(flickering) > changes(clean) + 4);  // the flips are there
    const LearnedModel got = learn_with_tree(flickering);
    const Dataset d = dataset_from_model(got);
    CHECK(d.features == want_d.features);
    CHECK(d.rows == want_d.rows);
    CHECK(d.labels == want_d.labels);
    REQUIRE(got.bt.has_value());
    nlohmann::json a, b;
    to_json(a, *got.bt);
    to_json(b, *want.bt);
    CHECK(a == b);
    // The report counts what was removed and proposes a debounce above the longest flicker.
    std::size_t flickers = 0;
    for (const ConditionReport& c : got.report.conditions) {
      flickers += c.flickers;
      if (c.flickers > 0) {
        CHECK(c.proposed_debounce_seconds > c.longest_flicker_seconds);
        if (c.shortest_run_seconds > 0) {
          CHECK(c.proposed_debounce_seconds <= 0.5 * c.shortest_run_seconds + 1e-12);
        }
      }
    }
    CHECK(flickers > 4);
  }
  for (const ConditionReport& c : want.report.conditions) {
    CHECK(c.flickers == 0);
    CHECK(c.proposed_debounce_seconds == 0.0);
  }
}

TEST_CASE("guards: the proposed debounce in microseconds, rounded up and capped") {
  std::vector<ConditionReport> c(4);
  c[0].feature = "A";
  c[0].proposed_debounce_seconds = 0.3;  // 300000 us
  c[1].feature = "B";                    // no flicker: no entry
  c[2].feature = "C";
  c[2].proposed_debounce_seconds = 20.0;  // above rt::kMaxDebounceUs = 10 s
  c[3].feature = "D";
  c[3].proposed_debounce_seconds = 0.0000105;  // 10.5 us -> 11 us
  GuardOptions o;
  const RuntimeGuards g = runtime_guards(c, o);
  CHECK(g.debounce_us ==
        std::map<std::string, std::uint32_t>{{"A", 300000}, {"C", 10000000}, {"D", 11}});
  CHECK(g.max_repeats == 5);
  o.debounce = false;
  o.max_repeats = 2;
  const RuntimeGuards off = runtime_guards(c, o);
  CHECK(off.debounce_us.empty());
  CHECK(off.max_repeats == 2);
}

TEST_CASE("guards: a feature that never flickered takes the other features' debounce") {
  // 10 Hz. S: a 2-sample flicker at 10-11, then a genuine change at 22 (its proposal by hand:
  // 0.2 + 0.1 = 0.3 s). U: one genuine change at 30, no flicker seen: it is read by the same
  // perception, so it gets S's 0.3 s too, and the report says so.
  std::ostringstream text;
  text << "t,x,S,U\n";
  for (int k = 0; k < 42; ++k) {
    const int sv = (k == 10 || k == 11 || k >= 22) ? 1 : 0;
    text << k * 0.1 << ',' << k << ',' << sv << ',' << (k >= 30 ? 1 : 0) << '\n';
  }
  std::istringstream in(text.str());
  DemoOptions o;
  o.min_samples = 3;
  const Demo d = parse_demo(in, "two.csv", o);
  const LearnedModel m = learn_model({d}, fast_options());
  REQUIRE(m.report.conditions.size() == 2);
  CHECK(m.report.conditions[0].proposed_debounce_seconds == Approx(0.3));
  CHECK(!m.report.conditions[0].debounce_shared);
  CHECK(m.report.conditions[1].flickers == 0);
  CHECK(m.report.conditions[1].proposed_debounce_seconds == Approx(0.3));
  CHECK(m.report.conditions[1].debounce_shared);
  CHECK(m.runtime.debounce_us ==
        std::map<std::string, std::uint32_t>{{"S", 300000}, {"U", 300000}});
}

TEST_CASE("guards: learn writes the proposed debounce into model.json's runtime section") {
  // 10 Hz; a 2-sample flicker at 10-11 inside a run of 0, then a genuine change to 1. By hand:
  // longest flicker 0.2 s, proposal 0.2 + 0.1 = 0.3 s (no inner run bounds it) = 300000 us.
  std::vector<double> s(22, 0.0);
  s[10] = s[11] = 1;
  s.resize(42, 1.0);
  const Demo d = column_demo(s);
  LearnedModel m = learn_model({d}, fast_options());
  REQUIRE(m.report.conditions.size() == 1);
  CHECK(m.report.conditions[0].proposed_debounce_seconds == Approx(0.3));
  CHECK(m.runtime.debounce_us == std::map<std::string, std::uint32_t>{{"S", 300000}});
  CHECK(m.runtime.max_repeats == 5);
  learn_model_bt(m);
  const fs::path file = fs::temp_directory_path() / "btdmp_test_guards.json";
  save_model(m, file.string());
  const LearnedModel back = load_model(file.string());
  fs::remove(file);
  CHECK(back.runtime == m.runtime);

  LearnOptions off = fast_options();
  off.guards.debounce = false;
  off.guards.max_repeats = 0;
  const LearnedModel plain = learn_model({d}, off);
  CHECK(plain.runtime.debounce_us.empty());
  CHECK(plain.runtime.max_repeats == 0);
}
