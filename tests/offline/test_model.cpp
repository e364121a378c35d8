// model.json: round trip, clear errors on bad models, atomic writes, and a failing learn that
// leaves no model behind.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "btdmp/extras/plot.hpp"
#include "btdmp/extras/synthetic.hpp"
#include "btdmp/learn/learn.hpp"

using namespace btdmp::learn;
namespace fs = std::filesystem;

namespace {

// A fresh directory under the system temp dir, removed at scope exit.
struct TempDir {
  fs::path path;
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "btdmp-test-XXXXXX").string();
    path = ::mkdtemp(tmpl.data());
  }
  ~TempDir() { fs::remove_all(path); }
  std::vector<std::string> files() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(path)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }
};

LearnOptions small_grid() {
  LearnOptions o;
  o.grid.basis = {20, 40};
  o.grid.alpha = {2, 4};
  return o;
}

std::string write_demo(const fs::path& dir, const std::string& name, const Demo& demo) {
  std::string path = (dir / name).string();
  std::ofstream out(path);
  write_demo_csv(out, demo);
  return path;
}

std::string error_of_model(const nlohmann::json& j) {
  try {
    model_from_json(j, "m.json");
  } catch (const ModelFileError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_CASE("model: learn -> save -> load gives back every field") {
  TempDir dir;
  const std::string a = write_demo(dir.path, "A.csv", make_synthetic_demo(1));
  const std::string b = write_demo(dir.path, "B.csv", make_synthetic_demo(2));
  const std::string out = (dir.path / "model.json").string();
  const LearnedModel m = learn_files({a, b}, out, small_grid());
  REQUIRE(fs::exists(out));
  CHECK(m.features == std::vector<std::string>{"holding"});
  CHECK(m.actions.size() == 4);  // each synthetic demo has one condition change
  CHECK(m.actions[0].conditions.at("holding") == 0.0);
  CHECK(m.actions[1].conditions.at("holding") == 1.0);
  CHECK(m.actions[0].id == "A_t0");
  CHECK(m.dmps.front().id == "A_t0_s0");

  LearnedModel loaded = load_model(out);
  CHECK(model_to_json(loaded) == model_to_json(m));
  // Spot checks on the typed fields, not only the JSON.
  REQUIRE(loaded.dmps.size() == m.dmps.size());
  for (std::size_t i = 0; i < m.dmps.size(); ++i) {
    CHECK(loaded.dmps[i].params.weights == m.dmps[i].params.weights);
    CHECK(loaded.dmps[i].params.goal == m.dmps[i].params.goal);
    CHECK(loaded.dmps[i].start.angular_velocity == m.dmps[i].start.angular_velocity);
    CHECK(loaded.dmps[i].segment.last == m.dmps[i].segment.last);
  }
  CHECK(loaded.report.trajectories.size() == 4);
  CHECK(loaded.report.settings.basis == std::vector<int>{20, 40});

  // The optional BT and the BT stage's report survive too.
  BtNode root;
  root.kind = BtKind::Fallback;
  BtNode act;
  act.kind = BtKind::Action;
  act.action = "A_t0";
  root.children.push_back(act);
  loaded.bt = root;
  loaded.report.bt = {{"levels", 3}};
  save_model(loaded, out);
  const LearnedModel again = load_model(out);
  REQUIRE(again.bt.has_value());
  CHECK(again.bt->kind == BtKind::Fallback);
  CHECK(again.bt->children.at(0).action == "A_t0");
  CHECK(again.report.bt == nlohmann::json{{"levels", 3}});
  CHECK(dir.files() == std::vector<std::string>{"A.csv", "B.csv", "model.json"});
}

TEST_CASE("model: a chained rollout starts each DMP where the previous one ended") {
  const Demo demo = make_synthetic_demo(3);
  LearnOptions o = small_grid();
  o.segment.epsilon = 0.0008;  // tight, and the bare epsilon: several segments per trajectory
  o.segment.noise_factor = 0;
  o.smooth.enabled = false;  // the synthetic demo's noise is what splits it here
  const LearnedModel m = learn_model({demo}, o);
  const ActionChain& chain = m.actions.front();
  REQUIRE(chain.dmps.size() >= 2);
  std::vector<std::size_t> handovers;
  const PoseSeries roll = rollout_chain(m, chain, 1, &handovers);
  CHECK(handovers.size() == chain.dmps.size() - 1);
  const std::size_t samples = m.report.trajectories.front().last + 1;
  CHECK(roll.size() == samples);
  // Follows the demo closely, across hand-overs.
  for (std::size_t k = 0; k < samples; ++k) {
    const auto r = static_cast<Eigen::Index>(k);
    CHECK((roll.position.row(r) - demo.pose.position.row(r)).norm() < 0.01);
  }
  // The SVG has one panel per dimension, the demo and the rollout in each, and a marker per
  // hand-over and trajectory change.
  const std::vector<PlotPanel> panels = demo_vs_model_panels(m, demo);
  REQUIRE(panels.size() == 7);
  const std::size_t markers = panels[0].markers.size();
  std::size_t handover_total = 0;
  for (const TrajectoryReport& t : m.report.trajectories) handover_total += t.boundaries.size();
  CHECK(markers == handover_total + (m.actions.size() - 1));
  const std::string svg = render_svg("test", panels);
  std::size_t polylines = 0;
  for (std::size_t p = svg.find("<polyline"); p != std::string::npos;
       p = svg.find("<polyline", p + 1))
    ++polylines;
  CHECK(polylines == 14);
  CHECK(svg.rfind("</svg>") != std::string::npos);
}

TEST_CASE("model: malformed models are refused with the path of the problem") {
  const LearnedModel m = learn_model({make_synthetic_demo(4)}, small_grid());
  const nlohmann::json good = model_to_json(m);
  CHECK(error_of_model(good) == "no error");

  nlohmann::json j = good;
  j["format"] = "something-else";
  CHECK(error_of_model(j) ==
        "m.json: top level: not a btdmp model (\"format\" must be \"btdmp-model\")");
  j = good;
  j["version"] = 2;
  CHECK(error_of_model(j) == "m.json: version: unsupported version 2 (this build reads 1)");
  j = good;
  j["dmps"][0].erase("weights");
  CHECK(error_of_model(j) == "m.json: dmps[0].weights: missing");
  j = good;
  j["dmps"][0]["weights"][1].erase(0);
  CHECK(error_of_model(j).rfind("m.json: dmps[0].weights[1]: expected ", 0) == 0);
  j = good;
  j["dmps"][0]["goal"][3] = 2.0;  // the quaternion's w (3 position values come first)
  CHECK(error_of_model(j) == "m.json: dmps[0].goal: goal quaternion is not unit");
  j = good;
  j["dmps"][0]["centres"][0] = 1.5;
  CHECK(error_of_model(j) ==
        "m.json: dmps[0].centres[0]: centres must be non-increasing in (0, 1]");
  j = good;
  j["actions"][0]["dmps"][0] = "nope";
  CHECK(error_of_model(j) == "m.json: actions[0].dmps[0]: unknown DMP id 'nope'");
  j = good;
  j["actions"][0]["conditions"]["mystery"] = 1;
  CHECK(error_of_model(j) == "m.json: actions[0].conditions: unknown feature 'mystery'");
  j = good;
  j["dmps"][0]["tau"] = -1;
  CHECK(error_of_model(j) == "m.json: dmps[0].tau: must be > 0");
  CHECK(error_of_model(nlohmann::json::array()) == "m.json: top level: expected a JSON object");
}

TEST_CASE("model: a failing learn leaves no model.json (and no temporary file) behind") {
  TempDir dir;
  const std::string good = write_demo(dir.path, "good.csv", make_synthetic_demo(8));
  const std::string bad = (dir.path / "bad.csv").string();
  std::ofstream(bad) << "t,x,y\n0,0,0\n0.1,0,nan\n";
  const std::string out = (dir.path / "model.json").string();
  CHECK_THROWS_AS(learn_files({good, bad}, out, small_grid()), DemoError);
  CHECK_FALSE(fs::exists(out));
  CHECK(dir.files() == std::vector<std::string>{"bad.csv", "good.csv"});

  // An existing model stays exactly as it was.
  std::ofstream(out) << "previous model";
  CHECK_THROWS_AS(learn_files({bad}, out, small_grid()), DemoError);
  std::ifstream in(out);
  std::stringstream text;
  text << in.rdbuf();
  CHECK(text.str() == "previous model");

  // Demos with different condition columns are refused before anything is written.
  const std::string other = (dir.path / "other.csv").string();
  {
    SyntheticOptions so;
    so.condition = false;
    std::ofstream o(other);
    write_demo_csv(o, make_synthetic_demo(9, so));
  }
  CHECK_THROWS_AS(learn_files({good, other}, out, small_grid()), DemoError);
  CHECK(dir.files() == std::vector<std::string>{"bad.csv", "good.csv", "model.json", "other.csv"});
}

TEST_CASE("model: save refuses non-finite numbers and never leaves a partial file") {
  TempDir dir;
  LearnedModel m = learn_model({make_synthetic_demo(10)}, small_grid());
  const std::string out = (dir.path / "model.json").string();
  save_model(m, out);
  const std::string before = [&] {
    std::ifstream in(out);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }();
  m.dmps[1].params.weights[3] = std::nan("");
  std::string got;
  try {
    save_model(m, out);
  } catch (const ModelFileError& e) {
    got = e.what();
  }
  CHECK(got == out + ": dmps[1].weights[0][3]: not finite; model not written");
  std::ifstream in(out);
  std::stringstream after;
  after << in.rdbuf();
  CHECK(after.str() == before);
  CHECK(dir.files() == std::vector<std::string>{"model.json"});

  // Writing into a directory that does not exist fails cleanly.
  CHECK_THROWS_AS(save_model(learn_model({make_synthetic_demo(10)}, small_grid()),
                             (dir.path / "missing" / "m.json").string()),
                  ModelFileError);
  // Renaming over a directory fails after the temporary file was written: it is removed.
  fs::create_directory(dir.path / "adir");
  m.dmps[1].params.weights[3] = 0;
  CHECK_THROWS_AS(save_model(m, (dir.path / "adir").string()), ModelFileError);
  CHECK(dir.files() == std::vector<std::string>{"adir", "model.json"});
}

TEST_CASE("model: load_model reports unreadable files and bad JSON") {
  TempDir dir;
  const std::string p = (dir.path / "x.json").string();
  CHECK_THROWS_WITH(load_model(p), p + ": cannot open file");
  std::ofstream(p) << "{ not json";
  CHECK_THROWS_WITH(load_model(p), Catch::Matchers::StartsWith(p + ": not valid JSON: "));
}

TEST_CASE("model: the learner's decisions are in the report, and older files still load") {
  Demo d = make_synthetic_demo(3);
  d.source = "F.csv";
  d.conditions(40, 0) = 1.0 - d.conditions(40, 0);  // one 1-sample flicker of "holding"
  const LearnedModel m = learn_model({d}, small_grid());
  REQUIRE(m.report.conditions.size() == 1);
  const ConditionReport& c = m.report.conditions[0];
  CHECK(c.feature == "holding");
  CHECK(c.flickers == 1);
  CHECK(c.flicker_samples == 1);
  CHECK(c.longest_flicker_seconds == Approx(1.0 / 30));
  CHECK(c.proposed_debounce_seconds == Approx(2.0 / 30));  // one period above the flicker
  for (const TrajectoryReport& t : m.report.trajectories) {
    CHECK(t.noise_floor > 0);
    // The threshold comes from the floor of the series fitted, which smoothing has lowered.
    CHECK(t.smoothing_half_window >= 2);
    CHECK(t.smoothed_noise_floor > 0);
    CHECK(t.smoothed_noise_floor < t.noise_floor);
    CHECK(t.threshold == Approx(segment_threshold(SegmentOptions{}, t.smoothed_noise_floor)));
  }
  const nlohmann::json j = model_to_json(m);
  CHECK(model_to_json(model_from_json(j)) == j);

  // A model.json written before these fields: none of them, and it loads with zeros.
  nlohmann::json old = j;
  {
    nlohmann::json no_shared = j;
    for (auto& x : no_shared["report"]["conditions"]) x.erase("debounce_shared");
    CHECK(!model_from_json(no_shared).report.conditions.at(0).debounce_shared);
  }
  old["report"].erase("conditions");
  for (const char* k : {"noise_factor", "score_points", "min_condition_samples",
                        "min_condition_seconds", "smooth"}) {
    old["report"]["settings"].erase(k);
  }
  for (auto& t : old["report"]["trajectories"]) {
    t.erase("noise_floor");
    t.erase("threshold");
    t.erase("smoothing_half_window");
    t.erase("smoothed_noise_floor");
  }
  const LearnedModel o = model_from_json(old);
  CHECK(o.report.conditions.empty());
  CHECK(o.report.settings.noise_factor == 0.0);
  CHECK(o.report.settings.min_condition_samples == 0);
  CHECK(o.report.trajectories.at(0).noise_floor == 0.0);
  CHECK(o.report.trajectories.at(0).smoothing_half_window == 0);
  CHECK(!o.report.settings.smooth);
  CHECK(o.dmps.size() == m.dmps.size());
}
