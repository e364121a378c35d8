// btdmp experiments: the paper's experiments (Sec. 4) as one reproducible job on the simulator
// (tools/sim): Table 1 (each single-demo model in its own scenario), Table 2 (the combined model,
// a disturbance during the first DMP that changes the objective) and, with --recovery, the
// edited model's recovery from a ball dropped during the carry. Prints Markdown tables beside the
// paper's figures and writes experiments.md, experiments.json and SVG plots (docs/experiments.md).
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "btdmp/learn/model.hpp"
#include "btdmp/sim/sim.hpp"
#include "commands.hpp"

namespace btdmp::cli {
namespace {

using plant::Disturbance;
using plant::Scenario;

// ---- The paper's figures (Sec. 4, Tables 1 and 2, Sec. 4.4) ------------------------------------

struct PaperTable1Row {
  Scenario op;
  const char* label;
  double trans_med, trans_std, orient_med, orient_std, success;
};
constexpr PaperTable1Row kPaperTable1[] = {
    {Scenario::O1, "(O1) Place S1", 0.013, 0.026, 0.073, 0.124, 0.84},
    {Scenario::O2, "(O2) Place S2", 0.003, 0.012, 0.029, 0.059, 1.00},
    {Scenario::O3, "(O3) Place S1 w/OBS", 0.007, 0.040, 0.037, 0.135, 1.00},
};
constexpr double kPaperTable1Overall = 0.9467;  // printed as 94.7%

struct Table2Row {
  Scenario op;
  const char* disturbance;  // as the paper names it
  std::vector<Disturbance> kinds;
  Scenario new_objective;
  double paper_success;
};
const std::vector<Table2Row>& table2_rows() {
  static const std::vector<Table2Row> rows = {
      {Scenario::O1, "S1 occupied", {Disturbance::S1Occupied}, Scenario::O2, 1.0},
      {Scenario::O1, "OBS", {Disturbance::Obstacle}, Scenario::O3, 1.0},
      {Scenario::O2, "S1 free", {Disturbance::S1Free}, Scenario::O1, 1.0},
      {Scenario::O2,
       "S1 free & OBS",
       {Disturbance::S1Free, Disturbance::Obstacle},
       Scenario::O3,
       1.0},
      {Scenario::O3, "OBS free", {Disturbance::ObstacleFree}, Scenario::O1, 0.9},
      {Scenario::O3, "S1 occupied", {Disturbance::S1Occupied}, Scenario::O2, 1.0},
  };
  return rows;
}
constexpr double kPaperTable2Overall = 0.9833;
constexpr double kPaperRecovery = 1.0;  // "consistently responded to these failures in all trials"
constexpr int kPaperRecoveryTrials = 20;
constexpr const char* kPaperModelSize = "a BT composed of three DMPs";

const char* op_label(Scenario s) {
  for (const PaperTable1Row& r : kPaperTable1) {
    if (r.op == s) return r.label;
  }
  return "?";
}
std::string op_name(Scenario s) {
  return std::string(plant::scenario_name(s));
}

// ---- Arguments ---------------------------------------------------------------------------------

struct ExperimentArgs {
  std::vector<std::string> single;  // O1=MODEL.json
  std::string combined;
  std::string recovery;
  std::string out_dir;
  int trials = 25;
  int combined_trials = 10;
  int recovery_trials = 20;
  std::uint64_t seed = 1;
  std::string disturb_window = "0.5:1.5";
  std::string drop_window = "3.7:7.8";
  double time_limit = 30.0;
  double recovery_time_limit = 45.0;  // the drop, the sweep and the whole task again
  bool json = false;
};

struct Window {
  double lo = 0.0, hi = 0.0;
};

Window parse_window(const std::string& flag, const std::string& text) {
  const auto bad = [&] {
    return std::runtime_error("bad " + flag + " '" + text +
                              "': expected A:B seconds with 0 <= A <= B");
  };
  const std::size_t colon = text.find(':');
  if (colon == std::string::npos) throw bad();
  Window w;
  try {
    std::size_t n1 = 0, n2 = 0;
    const std::string a = text.substr(0, colon), b = text.substr(colon + 1);
    w.lo = std::stod(a, &n1);
    w.hi = std::stod(b, &n2);
    if (n1 != a.size() || n2 != b.size()) throw bad();
  } catch (const std::logic_error&) {
    throw bad();
  }
  if (!std::isfinite(w.lo) || !std::isfinite(w.hi) || w.lo < 0.0 || w.hi < w.lo) throw bad();
  return w;
}

std::string window_text(const Window& w) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g-%g s", w.lo, w.hi);
  return buf;
}

// ---- Seeded disturbance times ------------------------------------------------------------------

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// The disturbance time of one trial: uniform in the window, from the trial's seed and its row
// only (so it does not depend on the order or the process trials run in).
double draw_time(const Window& w, std::uint64_t trial_seed, std::uint64_t stream) {
  const std::uint64_t h = splitmix64(splitmix64(trial_seed) ^ splitmix64(0x5EED0000ull + stream));
  const double u = static_cast<double>(h >> 11) * 0x1.0p-53;  // [0, 1)
  return w.lo + u * (w.hi - w.lo);
}

// ---- Running trials ----------------------------------------------------------------------------

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct LoadedModel {
  std::string label;  // O1, combined, edited
  std::string path;
  learn::Model learned;
  std::unique_ptr<sim::SimModel> sim;
};

LoadedModel load(const std::string& label, const std::string& path) {
  LoadedModel m{label, path, learn::load_model(path), nullptr};
  if (!m.learned.bt) throw std::runtime_error(path + ": the model has no behaviour tree");
  m.sim = std::make_unique<sim::SimModel>(m.learned);
  return m;
}

// Trial 0's path for the side-view plot, subsampled.
struct PathSample {
  double t;
  plant::Vec3 commanded, actual, tip, ball;
};
struct PathRecord {
  std::vector<PathSample> samples;
  std::vector<std::pair<double, std::string>> action_starts;  // (t, action)
};

// One trial with what the tables report beyond sim::TrialResult.
struct Trial {
  sim::TrialResult result;
  double cpu = 0.0;
  std::optional<double> event_at;                // the scheduled disturbance time, if any
  std::string action_at_event;                   // action playing at the event ("" = holding)
  bool event_in_first_action = false;            // the first action of the trial was still playing
  std::vector<std::string> actions_after_event;  // action changes after the event, in order
};

Trial run_one(const LoadedModel& m, Scenario scenario, std::uint64_t seed,
              const std::vector<Disturbance>& kinds, std::optional<double> at, double time_limit,
              PathRecord* path) {
  sim::TrialConfig c;
  c.scenario = scenario;
  c.seed = seed;
  c.time_limit = time_limit;
  if (at) {
    for (const Disturbance d : kinds) c.disturbances.push_back({d, *at});
  }
  Trial trial;
  trial.event_at = at;
  const std::vector<std::string>& names = m.sim->names().actions;
  int first_action = -1, previous = -1;
  bool other_before_event = false, event_seen = false;
  std::uint64_t step = 0;
  c.on_step = [&](const sim::StepRecord& s) {
    if (s.action >= 0 && first_action < 0) first_action = s.action;
    const bool changed = s.action != previous && s.action >= 0;
    if (at && !event_seen && s.t >= *at - 1e-9) {
      event_seen = true;
      trial.action_at_event = s.action < 0 ? "" : names[static_cast<std::size_t>(s.action)];
      trial.event_in_first_action =
          s.action >= 0 && s.action == first_action && !other_before_event;
    } else if (at && event_seen && changed) {
      trial.actions_after_event.push_back(names[static_cast<std::size_t>(s.action)]);
    }
    if (s.action >= 0 && first_action >= 0 && s.action != first_action) other_before_event = true;
    if (path) {
      if (changed) path->action_starts.emplace_back(s.t, names[static_cast<std::size_t>(s.action)]);
      if (step % 10 == 0)
        path->samples.push_back(
            {s.t, s.commanded.p, s.actual.p, plant::tip_from_tracked(s.actual).p, s.ball});
    }
    previous = s.action;
    ++step;
  };
  const double c0 = cpu_seconds();
  trial.result = sim::run_trial(m.sim->model(), m.sim->names(), c);
  trial.cpu = cpu_seconds() - c0;
  return trial;
}

struct Row {
  std::string operation;  // paper label
  Scenario scenario = Scenario::O1;
  std::string disturbance;  // "" for Table 1
  std::string new_objective;
  const LoadedModel* model = nullptr;
  double paper_success = 0.0;
  std::vector<Trial> trials;
  sim::Summary summary;
  double cpu = 0.0;
};

int successes(const std::vector<Row>& rows) {
  int n = 0;
  for (const Row& r : rows) n += r.summary.successes;
  return n;
}
int trial_count(const std::vector<Row>& rows) {
  int n = 0;
  for (const Row& r : rows) n += r.summary.trials;
  return n;
}
double rate(const std::vector<Row>& rows) {
  const int n = trial_count(rows);
  return n == 0 ? 0.0 : static_cast<double>(successes(rows)) / n;
}

// What a row runs: `trials` trials of `row.scenario` with seeds seed0, seed0 + 1, ...; with a
// window, the disturbances `kinds` at a time drawn from it per trial (stream = the row).
struct RowPlan {
  std::vector<Disturbance> kinds;
  std::optional<Window> window;
  std::uint64_t stream = 0;
  int trials = 1;
  std::uint64_t seed0 = 1;
  double time_limit = 30.0;
  PathRecord* path = nullptr;  // trial 0's path, when set
};

void run_row(Row& row, const RowPlan& plan) {
  std::vector<sim::TrialResult> results;
  for (int i = 0; i < plan.trials; ++i) {
    const std::uint64_t seed = plan.seed0 + static_cast<std::uint64_t>(i);
    std::optional<double> at;
    if (plan.window) at = draw_time(*plan.window, seed, plan.stream);
    row.trials.push_back(run_one(*row.model, row.scenario, seed, plan.kinds, at, plan.time_limit,
                                 i == 0 ? plan.path : nullptr));
    results.push_back(row.trials.back().result);
    row.cpu += row.trials.back().cpu;
  }
  row.summary = sim::summarize(results);
}

// The operation an action belongs to, by the learner's naming (O2_t1 -> O2); "" when unnamed.
std::string action_operation(const std::string& action) {
  const std::size_t u = action.find('_');
  return u == std::string::npos ? "" : action.substr(0, u);
}

// Trials whose actions started after the disturbance all belong to the new objective.
int switched(const Row& row) {
  int n = 0;
  for (const Trial& t : row.trials) {
    bool ok = !t.actions_after_event.empty();
    for (const std::string& a : t.actions_after_event)
      ok = ok && action_operation(a) == row.new_objective;
    n += ok ? 1 : 0;
  }
  return n;
}

int in_first_action(const Row& row) {
  int n = 0;
  for (const Trial& t : row.trials) n += t.event_in_first_action ? 1 : 0;
  return n;
}

// Trials in which an action the edit added (not in the combined model) started after the drop.
int added_action_ran(const Row& row, const std::set<std::string>& added) {
  int n = 0;
  for (const Trial& t : row.trials) {
    bool ran = false;
    for (const std::string& a : t.actions_after_event) ran = ran || added.count(a) > 0;
    n += ran ? 1 : 0;
  }
  return n;
}

// "O1_t1 (18), O1_t2 (2)": the actions playing at the event, by count.
std::string actions_at_event(const Row& row) {
  std::map<std::string, int> counts;
  for (const Trial& t : row.trials)
    ++counts[t.action_at_event.empty() ? "holding" : t.action_at_event];
  std::string out;
  for (const auto& [name, n] : counts)
    out += (out.empty() ? "" : ", ") + name + " (" + std::to_string(n) + ")";
  return out;
}

std::string event_range(const Row& row) {
  double lo = 1e300, hi = -1e300;
  for (const Trial& t : row.trials) {
    if (t.event_at) lo = std::min(lo, *t.event_at), hi = std::max(hi, *t.event_at);
  }
  if (lo > hi) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f-%.2f", lo, hi);
  return buf;
}

// ---- Model sizes -------------------------------------------------------------------------------

void collect_actions(const learn::BtNode& n, std::set<std::string>& out) {
  if (n.kind == learn::BtKind::Action) out.insert(n.action);
  for (const learn::BtNode& c : n.children) collect_actions(c, out);
}

struct ModelSize {
  std::string label, path;
  std::size_t dmps = 0, actions = 0, tree_actions = 0, tree_dmps = 0, nodes = 0, depth = 0;
  std::size_t features = 0;
  std::optional<std::size_t> played;  // distinct actions started in trial 0 of its Table 1 row
};

ModelSize model_size(const LoadedModel& m) {
  ModelSize s;
  s.label = m.label;
  s.path = m.path;
  s.dmps = m.learned.dmps.size();
  s.actions = m.learned.actions.size();
  s.features = m.learned.features.size();
  s.nodes = learn::count_nodes(*m.learned.bt);
  s.depth = learn::tree_depth(*m.learned.bt);
  std::set<std::string> used;
  collect_actions(*m.learned.bt, used);
  s.tree_actions = used.size();
  for (const learn::ActionChain& a : m.learned.actions) {
    if (used.count(a.id)) s.tree_dmps += a.dmps.size();
  }
  return s;
}

// ---- Text --------------------------------------------------------------------------------------

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}
std::string pct(double r) {
  return fmt("%.1f%%", 100.0 * r);
}
std::string frac(int k, int n) {
  return std::to_string(k) + "/" + std::to_string(n) + " = " +
         pct(n == 0 ? 0.0 : static_cast<double>(k) / n);
}

std::string table1_markdown(const std::vector<Row>& rows) {
  std::ostringstream o;
  o << "| operation | translation med / std (m) | paper | orientation med / std (rad) | paper | "
       "success | paper |\n|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    const PaperTable1Row* p = nullptr;
    for (const PaperTable1Row& q : kPaperTable1) p = q.op == r.scenario ? &q : p;
    o << "| " << r.operation << " | " << fmt("%.5f", r.summary.translation.median) << " / "
      << fmt("%.5f", r.summary.translation.std) << " | " << fmt("%.3f", p->trans_med) << " / "
      << fmt("%.3f", p->trans_std) << " | " << fmt("%.4f", r.summary.orientation.median) << " / "
      << fmt("%.4f", r.summary.orientation.std) << " | " << fmt("%.3f", p->orient_med) << " / "
      << fmt("%.3f", p->orient_std) << " | " << frac(r.summary.successes, r.summary.trials) << " | "
      << fmt("%.0f%%", 100.0 * p->success) << " |\n";
  }
  o << "| **overall** | | | | | **" << frac(successes(rows), trial_count(rows)) << "** | **"
    << pct(kPaperTable1Overall) << "** |\n";
  return o.str();
}

std::string table2_markdown(const std::vector<Row>& rows, const Window& w) {
  std::ostringstream o;
  o << "| operation | disturbance | new obj. | # trials | success | paper | disturbance at (s) "
       "| in 1st DMP | switched to new obj. |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    o << "| " << r.operation << " | " << r.disturbance << " | " << r.new_objective << " | "
      << r.summary.trials << " | " << frac(r.summary.successes, r.summary.trials) << " | "
      << fmt("%.0f%%", 100.0 * r.paper_success) << " | " << event_range(r) << " | "
      << in_first_action(r) << "/" << r.summary.trials << " | " << switched(r) << "/"
      << r.summary.trials << " |\n";
  }
  o << "| **overall** | | | " << trial_count(rows) << " | **"
    << frac(successes(rows), trial_count(rows)) << "** | **" << pct(kPaperTable2Overall)
    << "** | uniform " << window_text(w) << " | | |\n";
  return o.str();
}

std::string recovery_markdown(const std::vector<Row>& rows, const Window& w,
                              const std::set<std::string>& added) {
  std::string added_text;
  for (const std::string& a : added) added_text += (added_text.empty() ? "" : ", ") + a;
  std::ostringstream o;
  o << "| operation | disturbance | # trials | success | paper | drop at (s) | action at the drop "
       "| added action ran ("
    << (added_text.empty() ? "none" : added_text) << ") |\n|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    o << "| " << r.operation << " | " << r.disturbance << " | " << r.summary.trials << " | "
      << frac(r.summary.successes, r.summary.trials) << " | | " << event_range(r) << " | "
      << actions_at_event(r) << " | " << added_action_ran(r, added) << "/" << r.summary.trials
      << " |\n";
  }
  o << "| **overall** | | " << trial_count(rows) << " | **"
    << frac(successes(rows), trial_count(rows)) << "** | **" << pct(kPaperRecovery) << "** ("
    << kPaperRecoveryTrials << " trials) | uniform " << window_text(w) << " | | |\n";
  return o.str();
}

std::string models_markdown(const std::vector<ModelSize>& sizes) {
  std::ostringstream o;
  o << "| model | file | DMPs learned | actions | BT nodes (depth) | DMPs the tree can play | "
       "actions played (trial 0) | paper |\n|---|---|---|---|---|---|---|---|\n";
  for (const ModelSize& s : sizes) {
    o << "| " << s.label << " | `" << s.path << "` | " << s.dmps << " | " << s.actions << " | "
      << s.nodes << " (" << s.depth << ") | " << s.tree_dmps << " | "
      << (s.played ? std::to_string(*s.played) : std::string("-")) << " | "
      << (s.label.size() == 2 && s.label[0] == 'O' ? kPaperModelSize : "") << " |\n";
  }
  return o.str();
}

// Failed trials, one line each (seed, reason, actions).
std::string failures_markdown(const std::vector<Row>& rows) {
  std::ostringstream o;
  for (const Row& r : rows) {
    for (const Trial& t : r.trials) {
      if (t.result.success) continue;
      std::string actions;
      for (const std::string& a : t.result.actions) actions += (actions.empty() ? "" : " ") + a;
      o << "- " << r.operation << (r.disturbance.empty() ? "" : " + " + r.disturbance) << ", seed "
        << t.result.seed;
      if (t.event_at) o << ", event at " << fmt("%.2f", *t.event_at) << " s";
      o << ": " << t.result.reason << " (" << fmt("%.1f", t.result.duration)
        << " s; actions: " << actions << ")\n";
    }
  }
  return o.str();
}

// ---- SVG ---------------------------------------------------------------------------------------

std::string esc(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else if (c == '"')
      out += "&quot;";
    else
      out.push_back(c);
  }
  return out;
}
std::string n2(double v) {
  return fmt("%.1f", v);
}

double nice_step(double span, int count) {
  const double raw = span / count;
  if (!(raw > 0)) return 1;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double r = raw / mag;
  return mag * (r < 1.5 ? 1 : r < 3 ? 2 : r < 7 ? 5 : 10);
}

// y-z side view of trial 0: the scene's boxes, the ball, the commanded and the actual path of
// the tracked point, and the action hand-overs. Equal scales on both axes.
std::string path_svg(const std::string& title, const PathRecord& rec, bool obstacle, bool duck,
                     const sim::Summary& summary) {
  // Equal scales; the range covers the paths, the ball and the stations, padded.
  double y_lo = plant::scene::kS0Volume.lo.y, y_hi = plant::scene::kS2Volume.hi.y, z_lo = 0.0,
         z_hi = 0.1;
  for (const PathSample& p : rec.samples) {
    for (const plant::Vec3& v : {p.commanded, p.actual, p.tip, p.ball}) {
      y_lo = std::min(y_lo, v.y()), y_hi = std::max(y_hi, v.y());
      z_lo = std::min(z_lo, v.z()), z_hi = std::max(z_hi, v.z());
    }
  }
  y_lo -= 0.03, y_hi += 0.03, z_lo -= 0.02, z_hi += 0.06;  // room for the legend
  const double left = 60, top = 50, plot_w = 840, bottom = 50;
  const double scale = plot_w / (y_hi - y_lo);
  const double plot_h = (z_hi - z_lo) * scale;
  const double width = left + plot_w + 20, height = top + plot_h + bottom;
  const auto X = [&](double y) { return left + (y - y_lo) * scale; };
  const auto Y = [&](double z) { return top + (z_hi - z) * scale; };
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << n2(width) << "\" height=\""
    << n2(height) << "\" viewBox=\"0 0 " << n2(width) << ' ' << n2(height)
    << "\" font-family=\"sans-serif\" font-size=\"11\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << left << "\" y=\"20\" font-size=\"14\">" << esc(title) << "</text>\n"
    << "<text x=\"" << left << "\" y=\"36\">tracking error (commanded vs actual) median "
    << fmt("%.2f", summary.translation.median * 1e3) << " mm, "
    << fmt("%.2f", summary.orientation.median * 1e3)
    << " mrad over the row: the two paths overlap at this scale</text>\n";
  const auto box = [&](const plant::Box& b, const char* fill, const char* label) {
    s << "<rect x=\"" << n2(X(b.lo.y)) << "\" y=\"" << n2(Y(b.hi.z)) << "\" width=\""
      << n2((b.hi.y - b.lo.y) * scale) << "\" height=\"" << n2((b.hi.z - b.lo.z) * scale)
      << "\" fill=\"" << fill << "\" stroke=\"#888\"/><text x=\"" << n2(X(0.5 * (b.lo.y + b.hi.y)))
      << "\" y=\"" << n2(Y(b.lo.z) + 14) << "\" text-anchor=\"middle\">" << label << "</text>\n";
  };
  s << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << plot_w << "\" height=\""
    << n2(plot_h) << "\" fill=\"none\" stroke=\"#444\"/>\n";
  s << "<line x1=\"" << left << "\" y1=\"" << n2(Y(0)) << "\" x2=\"" << left + plot_w << "\" y2=\""
    << n2(Y(0)) << "\" stroke=\"#444\"/>\n";
  box(plant::scene::kS0Volume, "#eef5ee", "S0");
  box(plant::scene::kS1Volume, "#eef5ee", duck ? "S1 (duck)" : "S1");
  box(plant::scene::kS2Volume, "#eef5ee", "S2");
  if (obstacle) box(plant::scene::kObstacle, "#f3dddd", "OBS");
  const double ystep = nice_step(y_hi - y_lo, 10), zstep = nice_step(z_hi - z_lo, 5);
  for (double v = std::ceil(y_lo / ystep) * ystep; v <= y_hi + 1e-9; v += ystep) {
    s << "<line x1=\"" << n2(X(v)) << "\" y1=\"" << n2(top + plot_h) << "\" x2=\"" << n2(X(v))
      << "\" y2=\"" << n2(top + plot_h + 4) << "\" stroke=\"#444\"/><text x=\"" << n2(X(v))
      << "\" y=\"" << n2(top + plot_h + 16) << "\" text-anchor=\"middle\">"
      << fmt("%.2f", std::abs(v) < 1e-9 ? 0.0 : v) << "</text>\n";
  }
  for (double v = std::ceil(z_lo / zstep) * zstep; v <= z_hi + 1e-9; v += zstep) {
    s << "<line x1=\"" << left - 4 << "\" y1=\"" << n2(Y(v)) << "\" x2=\"" << left << "\" y2=\""
      << n2(Y(v)) << "\" stroke=\"#444\"/><text x=\"" << left - 6 << "\" y=\"" << n2(Y(v) + 4)
      << "\" text-anchor=\"end\">" << fmt("%.2f", std::abs(v) < 1e-9 ? 0.0 : v) << "</text>\n";
  }
  s << "<text x=\"" << n2(left + plot_w / 2) << "\" y=\"" << n2(height - 10)
    << "\" text-anchor=\"middle\">y (m)</text><text x=\"14\" y=\"" << n2(top + plot_h / 2)
    << "\" transform=\"rotate(-90 14 " << n2(top + plot_h / 2) << ")\">z (m)</text>\n";
  const auto polyline = [&](auto get, const char* colour, double w, const char* dash) {
    s << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"" << w << "\"" << dash
      << " points=\"";
    for (const PathSample& p : rec.samples) {
      const plant::Vec3 v = get(p);
      s << n2(X(v.y())) << ',' << n2(Y(v.z())) << ' ';
    }
    s << "\"/>\n";
  };
  polyline([](const PathSample& p) { return p.tip; }, "#999999", 1.0, "");
  polyline([](const PathSample& p) { return p.ball; }, "#d98c1f", 1.2, " stroke-dasharray=\"3 3\"");
  polyline([](const PathSample& p) { return p.commanded; }, "#9ab8e6", 5.0, "");
  polyline([](const PathSample& p) { return p.actual; }, "#0b2f73", 1.2, "");
  // Hand-overs: where each action started (on the commanded path); a label close to the
  // previous one is left out.
  double last_x = -1e9, last_y = -1e9;
  for (const auto& [t, name] : rec.action_starts) {
    const auto it = std::lower_bound(rec.samples.begin(), rec.samples.end(), t,
                                     [](const PathSample& p, double v) { return p.t < v; });
    if (it == rec.samples.end()) continue;
    const double cx = X(it->commanded.y()), cy = Y(it->commanded.z());
    s << "<circle cx=\"" << n2(cx) << "\" cy=\"" << n2(cy) << "\" r=\"3.5\" fill=\"#c0392b\"/>\n";
    if (std::abs(cx - last_x) + std::abs(cy - last_y) < 30) continue;
    last_x = cx, last_y = cy;
    s << "<text x=\"" << n2(cx + 5) << "\" y=\"" << n2(cy - 5) << "\" fill=\"#c0392b\">"
      << esc(name) << " " << fmt("%.2f", t) << " s</text>\n";
  }
  // Legend.
  const double ly = top + 14;
  const struct {
    const char* label;
    const char* colour;
    double w;
  } legend[] = {{"commanded (runtime output)", "#9ab8e6", 5.0},
                {"actual tracked point (plant)", "#0b2f73", 1.2},
                {"shovel tip (actual)", "#999999", 1.0},
                {"ball centre", "#d98c1f", 1.2},
                {"action start", "#c0392b", 3.0}};
  double lx = left + 10;
  for (const auto& l : legend) {
    s << "<line x1=\"" << n2(lx) << "\" y1=\"" << n2(ly) << "\" x2=\"" << n2(lx + 24) << "\" y2=\""
      << n2(ly) << "\" stroke=\"" << l.colour << "\" stroke-width=\"" << l.w << "\"/><text x=\""
      << n2(lx + 30) << "\" y=\"" << n2(ly + 4) << "\">" << l.label << "</text>\n";
    lx += 50 + 6.2 * static_cast<double>(std::string(l.label).size());
  }
  s << "</svg>\n";
  return s.str();
}

struct Bar {
  std::string label;
  double ours;
  std::optional<double> paper;
};

std::string rates_svg(const std::vector<Bar>& bars) {
  const double left = 60, top = 50, plot_h = 260, group = 74, bottom = 90;
  const double plot_w = group * static_cast<double>(bars.size());
  const double width = left + plot_w + 20, height = top + plot_h + bottom;
  const auto Y = [&](double r) { return top + (1.0 - r) * plot_h; };
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << n2(width) << "\" height=\""
    << n2(height) << "\" viewBox=\"0 0 " << n2(width) << ' ' << n2(height)
    << "\" font-family=\"sans-serif\" font-size=\"11\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << left
    << "\" y=\"20\" font-size=\"14\">Success rate: simulation (ours) vs "
       "the paper (real robot)</text>\n";
  for (int k = 0; k <= 5; ++k) {
    const double r = 0.2 * k;
    s << "<line x1=\"" << left << "\" y1=\"" << n2(Y(r)) << "\" x2=\"" << n2(left + plot_w)
      << "\" y2=\"" << n2(Y(r)) << "\" stroke=\"#ddd\"/><text x=\"" << left - 6 << "\" y=\""
      << n2(Y(r) + 4) << "\" text-anchor=\"end\">" << fmt("%.0f%%", 100 * r) << "</text>\n";
  }
  for (std::size_t i = 0; i < bars.size(); ++i) {
    const Bar& b = bars[i];
    const double x0 = left + group * static_cast<double>(i) + 10, bw = 24;
    const auto bar = [&](double x, double r, const char* colour) {
      s << "<rect x=\"" << n2(x) << "\" y=\"" << n2(Y(r)) << "\" width=\"" << bw << "\" height=\""
        << n2(r * plot_h) << "\" fill=\"" << colour << "\"/><text x=\"" << n2(x + bw / 2)
        << "\" y=\"" << n2(Y(r) - 3) << "\" text-anchor=\"middle\" font-size=\"9\">"
        << fmt(std::abs(100 * r - std::round(100 * r)) < 0.05 ? "%.0f" : "%.1f", 100 * r)
        << "</text>\n";
    };
    bar(x0, b.ours, "#1f5fbf");
    if (b.paper) bar(x0 + bw + 2, *b.paper, "#aaaaaa");
    const double cx = x0 + bw, cy = top + plot_h + 12;
    s << "<text x=\"" << n2(cx) << "\" y=\"" << n2(cy)
      << "\" text-anchor=\"end\" transform=\"rotate(-35 " << n2(cx) << ' ' << n2(cy) << ")\">"
      << esc(b.label) << "</text>\n";
  }
  s << "<line x1=\"" << left << "\" y1=\"" << n2(Y(0)) << "\" x2=\"" << n2(left + plot_w)
    << "\" y2=\"" << n2(Y(0)) << "\" stroke=\"#444\"/>\n";
  const double ly = height - 12;
  s << "<rect x=\"" << left << "\" y=\"" << n2(ly - 9)
    << "\" width=\"12\" height=\"10\" "
       "fill=\"#1f5fbf\"/><text x=\""
    << left + 16 << "\" y=\"" << n2(ly) << "\">ours (simulation)</text><rect x=\"" << left + 140
    << "\" y=\"" << n2(ly - 9) << "\" width=\"12\" height=\"10\" fill=\"#aaaaaa\"/><text x=\""
    << left + 156 << "\" y=\"" << n2(ly) << "\">paper</text>\n</svg>\n";
  return s.str();
}

void write_text(const std::filesystem::path& p, const std::string& text) {
  learn::write_file_atomically(p.string(), text);
}

// ---- JSON --------------------------------------------------------------------------------------

nlohmann::json stats_json(const sim::ErrorStats& e) {
  return {{"median", e.median}, {"std", e.std}};
}

nlohmann::json row_json(const Row& r) {
  nlohmann::json trials = nlohmann::json::array();
  for (const Trial& t : r.trials) {
    nlohmann::json j = {
        {"seed", t.result.seed},     {"outcome", t.result.success ? "success" : "failure"},
        {"reason", t.result.reason}, {"duration", t.result.duration},
        {"cpu_seconds", t.cpu},      {"actions", t.result.actions}};
    if (t.event_at) {
      j["event_at"] = *t.event_at;
      j["action_at_event"] = t.action_at_event;
      j["event_in_first_action"] = t.event_in_first_action;
      j["actions_after_event"] = t.actions_after_event;
    }
    trials.push_back(std::move(j));
  }
  nlohmann::json j = {{"operation", r.operation},
                      {"scenario", op_name(r.scenario)},
                      {"model", r.model->path},
                      {"trials", r.summary.trials},
                      {"successes", r.summary.successes},
                      {"success_rate", r.summary.success_rate},
                      {"tracking_error",
                       {{"translation_m", stats_json(r.summary.translation)},
                        {"orientation_rad", stats_json(r.summary.orientation)}}},
                      {"cpu_seconds", r.cpu},
                      {"trial_results", trials}};
  if (!r.disturbance.empty()) j["disturbance"] = r.disturbance;
  if (!r.new_objective.empty()) {
    j["new_objective"] = r.new_objective;
    j["switched"] = switched(r);
    j["event_in_first_action"] = in_first_action(r);
  }
  return j;
}

// ---- The job -----------------------------------------------------------------------------------

int run_experiments(const ExperimentArgs& a) {
  namespace fs = std::filesystem;
  const double cpu0 = cpu_seconds();
  if (a.single.empty() && a.combined.empty()) {
    throw std::runtime_error("nothing to run: give --single and/or --combined");
  }
  if (a.trials < 1) throw std::runtime_error("--trials must be at least 1");
  if (a.combined_trials < 1) throw std::runtime_error("--combined-trials must be at least 1");
  if (a.recovery_trials < 1) throw std::runtime_error("--recovery-trials must be at least 1");
  if (!(a.time_limit > 0.0)) throw std::runtime_error("--time-limit must be positive");
  if (!(a.recovery_time_limit > 0.0)) {
    throw std::runtime_error("--recovery-time-limit must be positive");
  }
  if (!a.recovery.empty() && a.combined.empty()) {
    throw std::runtime_error("--recovery needs --combined (the model the edit was made on)");
  }
  const Window disturb_window = parse_window("--disturb-window", a.disturb_window);
  const Window drop_window = parse_window("--drop-window", a.drop_window);

  // Load every model before any trial, so that bad input fails at once.
  std::map<Scenario, LoadedModel> singles;
  for (const std::string& spec : a.single) {
    const std::size_t eq = spec.find('=');
    const auto bad = [&] {
      return std::runtime_error("bad --single '" + spec +
                                "': expected OP=MODEL.json with OP one of O1, O2, O3");
    };
    if (eq == std::string::npos || eq + 1 == spec.size()) throw bad();
    const auto s = plant::parse_scenario(spec.substr(0, eq));
    if (!s || *s == Scenario::Sweep) throw bad();
    if (singles.count(*s)) throw std::runtime_error("--single " + op_name(*s) + " given twice");
    singles.emplace(*s, load(op_name(*s), spec.substr(eq + 1)));
  }
  std::optional<LoadedModel> combined, edited;
  if (!a.combined.empty()) combined.emplace(load("combined", a.combined));
  if (!a.recovery.empty()) edited.emplace(load("edited", a.recovery));
  std::error_code ec;
  fs::create_directories(a.out_dir, ec);
  if (ec || !fs::is_directory(a.out_dir)) {
    throw std::runtime_error("cannot create --out-dir '" + a.out_dir + "'");
  }
  const fs::path out(a.out_dir);

  // Table 1: each single model in its own scenario, trials seeded S, S+1, ...
  std::vector<Row> table1;
  std::map<Scenario, PathRecord> paths;
  for (const auto& [scenario, model] : singles) {
    Row row;
    row.operation = op_label(scenario);
    row.scenario = scenario;
    row.model = &model;
    for (const PaperTable1Row& p : kPaperTable1)
      row.paper_success = p.op == scenario ? p.success : row.paper_success;
    run_row(row, {.kinds = {},
                  .window = std::nullopt,
                  .stream = 0,
                  .trials = a.trials,
                  .seed0 = a.seed,
                  .time_limit = a.time_limit,
                  .path = &paths[scenario]});
    table1.push_back(std::move(row));
  }

  // Table 2: the combined model, the paper's six rows, the disturbance at a seeded time.
  std::vector<Row> table2;
  if (combined) {
    std::uint64_t stream = 0;
    for (const Table2Row& t : table2_rows()) {
      Row row;
      row.operation = op_label(t.op);
      row.scenario = t.op;
      row.disturbance = t.disturbance;
      row.new_objective = op_name(t.new_objective);
      row.model = &*combined;
      row.paper_success = t.paper_success;
      run_row(row, {.kinds = t.kinds,
                    .window = disturb_window,
                    .stream = stream++,
                    .trials = a.combined_trials,
                    .seed0 = a.seed,
                    .time_limit = a.time_limit,
                    .path = nullptr});
      table2.push_back(std::move(row));
    }
  }

  // Recovery: the edited model, the ball knocked off at a seeded time of the drop window.
  std::vector<Row> recovery;
  std::set<std::string> added;
  if (edited) {
    std::set<std::string> before;
    for (const learn::ActionChain& c : combined->learned.actions) before.insert(c.id);
    for (const learn::ActionChain& c : edited->learned.actions) {
      if (!before.count(c.id)) added.insert(c.id);
    }
    std::uint64_t stream = 100;
    for (const Scenario s : {Scenario::O1, Scenario::O2, Scenario::O3}) {
      Row row;
      row.operation = op_label(s);
      row.scenario = s;
      row.disturbance = "ball-drop";
      row.model = &*edited;
      row.paper_success = kPaperRecovery;
      run_row(row, {.kinds = {Disturbance::BallDrop},
                    .window = drop_window,
                    .stream = stream++,
                    .trials = a.recovery_trials,
                    .seed0 = a.seed,
                    .time_limit = a.recovery_time_limit,
                    .path = nullptr});
      recovery.push_back(std::move(row));
    }
  }

  // Model sizes.
  std::vector<ModelSize> sizes;
  for (const auto& [scenario, model] : singles) {
    ModelSize s = model_size(model);
    const std::vector<std::string>& acts = table1[sizes.size()].trials.front().result.actions;
    s.played = std::set<std::string>(acts.begin(), acts.end()).size();
    sizes.push_back(std::move(s));
  }
  if (combined) sizes.push_back(model_size(*combined));
  if (edited) sizes.push_back(model_size(*edited));

  // Plots.
  std::vector<std::string> svgs;
  for (const Row& r : table1) {
    const std::string name = "path_" + op_name(r.scenario) + ".svg";
    write_text(out / name, path_svg(r.operation + ": trial 0 (seed " + std::to_string(a.seed) +
                                        "), side view (y-z) of the tracked point",
                                    paths[r.scenario], r.scenario == Scenario::O3,
                                    r.scenario == Scenario::O2, r.summary));
    svgs.push_back(name);
  }
  std::vector<Bar> bars;
  bars.reserve(table1.size() + table2.size() + recovery.size() + 3);  // rows and their totals
  for (const Row& r : table1)
    bars.push_back({op_name(r.scenario), r.summary.success_rate, r.paper_success});
  if (!table1.empty()) bars.push_back({"Table 1 overall", rate(table1), kPaperTable1Overall});
  for (const Row& r : table2) {
    bars.push_back(
        {op_name(r.scenario) + " + " + r.disturbance, r.summary.success_rate, r.paper_success});
  }
  if (!table2.empty()) bars.push_back({"Table 2 overall", rate(table2), kPaperTable2Overall});
  for (const Row& r : recovery) {
    bars.push_back({op_name(r.scenario) + " + ball-drop", r.summary.success_rate, std::nullopt});
  }
  if (!recovery.empty()) bars.push_back({"recovery overall", rate(recovery), kPaperRecovery});
  write_text(out / "success_rates.svg", rates_svg(bars));
  svgs.push_back("success_rates.svg");

  const double cpu_total = cpu_seconds() - cpu0;
  const auto ode_messages = plant::Plant::ode_message_count();

  // Markdown.
  std::ostringstream md;
  md << "# Experiments (paper Sec. 4) in simulation\n\n";
  md << "Seeds " << a.seed << ".. (trial i uses seed " << a.seed << " + i); Table 1: " << a.trials
     << " trials per operation; Table 2: " << a.combined_trials
     << " trials per row, disturbance at a time drawn uniformly from "
     << window_text(disturb_window) << "; time limit " << fmt("%g", a.time_limit) << " s simulated";
  if (edited) {
    md << "; recovery: " << a.recovery_trials << " trials per operation, ball-drop at "
       << window_text(drop_window) << ", time limit " << fmt("%g", a.recovery_time_limit) << " s";
  }
  md << ". CPU " << fmt("%.1f", cpu_total) << " s; ODE messages " << ode_messages << ".\n\n";
  if (!table1.empty())
    md << "## Table 1: single demonstrations\n\n" << table1_markdown(table1) << "\n";
  if (!table2.empty()) {
    md << "## Table 2: combined model with disturbances\n\n"
       << table2_markdown(table2, disturb_window) << "\n";
  }
  if (!recovery.empty()) {
    md << "## Recovery: edited model, ball dropped\n\n"
       << recovery_markdown(recovery, drop_window, added) << "\n";
  }
  md << "## Models\n\n" << models_markdown(sizes) << "\n";
  std::vector<Row> all;
  for (const auto* rows : {&table1, &table2, &recovery}) {
    for (const Row& r : *rows) all.push_back(r);
  }
  const std::string failures = failures_markdown(all);
  md << "## Failed trials\n\n" << (failures.empty() ? "None.\n" : failures) << "\n";
  md << "## Plots\n\n";
  for (const std::string& s : svgs) md << "![" << s << "](" << s << ")\n";
  write_text(out / "experiments.md", md.str());

  // JSON.
  nlohmann::json j;
  j["settings"] = {{"seed", a.seed},
                   {"trials", a.trials},
                   {"combined_trials", a.combined_trials},
                   {"recovery_trials", a.recovery_trials},
                   {"disturb_window", {disturb_window.lo, disturb_window.hi}},
                   {"drop_window", {drop_window.lo, drop_window.hi}},
                   {"time_limit", a.time_limit},
                   {"recovery_time_limit", a.recovery_time_limit}};
  j["cpu_seconds"] = cpu_total;
  j["ode_messages"] = ode_messages;
  nlohmann::json models = nlohmann::json::array();
  for (const ModelSize& s : sizes) {
    nlohmann::json m = {{"model", s.label},         {"path", s.path},        {"dmps", s.dmps},
                        {"actions", s.actions},     {"bt_nodes", s.nodes},   {"bt_depth", s.depth},
                        {"tree_dmps", s.tree_dmps}, {"features", s.features}};
    if (s.played) m["actions_played_trial0"] = *s.played;
    models.push_back(std::move(m));
  }
  j["models"] = models;
  j["paper"] = {{"table1_success_rate", kPaperTable1Overall},
                {"table2_success_rate", kPaperTable2Overall},
                {"recovery_success_rate", kPaperRecovery},
                {"model_size", kPaperModelSize}};
  const auto rows_json = [](const std::vector<Row>& rows) {
    nlohmann::json r = nlohmann::json::array();
    for (const Row& row : rows) r.push_back(row_json(row));
    return r;
  };
  if (!table1.empty()) {
    j["table1"] = {{"rows", rows_json(table1)}, {"success_rate", rate(table1)}};
  }
  if (!table2.empty()) {
    j["table2"] = {{"rows", rows_json(table2)}, {"success_rate", rate(table2)}};
  }
  if (!recovery.empty()) {
    j["recovery"] = {
        {"rows", rows_json(recovery)}, {"success_rate", rate(recovery)}, {"added_actions", added}};
  }
  j["plots"] = svgs;
  write_text(out / "experiments.json", j.dump(2) + "\n");

  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  if (!table1.empty())
    std::cout << "## Table 1: single demonstrations\n\n" << table1_markdown(table1) << "\n";
  if (!table2.empty()) {
    std::cout << "## Table 2: combined model with disturbances\n\n"
              << table2_markdown(table2, disturb_window) << "\n";
  }
  if (!recovery.empty()) {
    std::cout << "## Recovery\n\n" << recovery_markdown(recovery, drop_window, added) << "\n";
  }
  std::cout << "## Models\n\n" << models_markdown(sizes) << "\n";
  if (!failures.empty()) std::cout << "## Failed trials\n\n" << failures << "\n";
  std::cout << "experiments: wrote " << (out / "experiments.md").string() << ", experiments.json";
  for (const std::string& s : svgs) std::cout << ", " << s;
  std::cout << "; CPU " << fmt("%.1f", cpu_total) << " s; ODE messages " << ode_messages << "\n";
  // Full precision: a script compares them with the paper's rates (59/60 must not print as less).
  std::cout << std::setprecision(17);
  if (!table1.empty()) std::cout << "table1_success_rate " << rate(table1) << "\n";
  if (!table2.empty()) std::cout << "table2_success_rate " << rate(table2) << "\n";
  if (!recovery.empty()) std::cout << "recovery_success_rate " << rate(recovery) << "\n";
  return 0;
}

}  // namespace

void add_experiments_commands(CLI::App& app, Result& result) {
  auto a = std::make_shared<ExperimentArgs>();
  CLI::App* c = app.add_subcommand(
      "experiments",
      "The paper's experiments in simulation: Table 1, Table 2 and (--recovery) the recovery");
  c->add_option("--single", a->single,
                "OP=MODEL.json (repeatable): a single-demo model, OP = O1, O2, O3");
  c->add_option("--combined", a->combined, "the merged model (Table 2)");
  c->add_option("--recovery", a->recovery, "the edited model with the recovery branch");
  c->add_option("--out-dir", a->out_dir, "where experiments.{md,json} and the SVGs go")->required();
  c->add_option("--trials", a->trials, "Table 1 trials per operation")->capture_default_str();
  c->add_option("--combined-trials", a->combined_trials, "Table 2 trials per row")
      ->capture_default_str();
  c->add_option("--recovery-trials", a->recovery_trials, "recovery trials per operation")
      ->capture_default_str();
  c->add_option("--seed", a->seed, "seed of trial 0 (trial i: SEED + i)")->capture_default_str();
  c->add_option("--disturb-window", a->disturb_window,
                "A:B seconds: Table 2's disturbance time, uniform per trial")
      ->capture_default_str();
  c->add_option("--drop-window", a->drop_window,
                "A:B seconds: the recovery's ball-drop time, uniform per trial")
      ->capture_default_str();
  c->add_option("--time-limit", a->time_limit, "simulated seconds per trial")
      ->capture_default_str();
  c->add_option("--recovery-time-limit", a->recovery_time_limit,
                "simulated seconds per recovery trial")
      ->capture_default_str();
  c->add_flag("--json", a->json, "print experiments.json instead of the tables");
  c->callback([a, &result] { result.exit_code = run_experiments(*a); });
}

}  // namespace btdmp::cli
