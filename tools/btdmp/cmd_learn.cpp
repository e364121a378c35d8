// btdmp learn | plot | bench lasa: the DMP stage of the learner on the command line.
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "btdmp/extras/lasa.hpp"
#include "btdmp/extras/plot.hpp"
#include "btdmp/learn/learn.hpp"
#include "commands.hpp"

namespace btdmp::cli {

namespace {

using nlohmann::json;

// "a:b:s" (inclusive, step s), "a:b" (step 1), "a,b,c" or a single value.
template <class T>
std::vector<T> parse_grid(const std::string& spec, const std::string& what) {
  const auto fail = [&] {
    throw CLI::ValidationError(what,
                               "expected FIRST:LAST:STEP, FIRST:LAST or a,b,c; got '" + spec + "'");
  };
  const auto value = [&](const std::string& s) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(s, &used);
    } catch (const std::exception&) {
      fail();
    }
    if (used != s.size() || !(v > 0)) fail();
    return v;
  };
  std::vector<T> out;
  if (spec.find(':') != std::string::npos) {
    std::vector<double> parts;
    std::stringstream ss(spec);
    for (std::string p; std::getline(ss, p, ':');) parts.push_back(value(p));
    if (parts.size() < 2 || parts.size() > 3) fail();
    const double step = parts.size() == 3 ? parts[2] : 1.0;
    if (parts[1] < parts[0] || (parts[1] - parts[0]) / step > 10000) fail();
    for (double v = parts[0]; v <= parts[1] + 1e-9 * step; v += step) {
      out.push_back(static_cast<T>(v));
    }
  } else {
    std::stringstream ss(spec);
    for (std::string p; std::getline(ss, p, ',');) out.push_back(static_cast<T>(value(p)));
  }
  if (out.empty()) fail();
  return out;
}

struct GridArgs {
  std::string basis = "10:100:10";
  std::string alpha = "1:20:1";
  std::string dtw = "exact";
  std::size_t band = 0;
  std::size_t radius = 1;
  unsigned threads = 0;
  double k = 1000;
  int half_window = learn::FitOptions{}.derivative_half_window;
  std::size_t score_points = learn::GridOptions{}.score_points;
  bool json = false;
};

void add_grid_options(CLI::App* cmd, GridArgs& g) {
  cmd->add_option("--basis", g.basis, "basis counts N, FIRST:LAST:STEP or a,b,c")
      ->capture_default_str();
  cmd->add_option("--alpha", g.alpha, "canonical-system constants, FIRST:LAST:STEP or a,b,c")
      ->capture_default_str();
  cmd->add_option("--dtw", g.dtw, "DTW kind: exact or fast (FastDTW)")
      ->check(CLI::IsMember({"exact", "fast"}))
      ->capture_default_str();
  cmd->add_option("--band", g.band, "exact DTW: Sakoe-Chiba half-width in samples (0 = none)")
      ->capture_default_str();
  cmd->add_option("--radius", g.radius, "FastDTW radius")->capture_default_str();
  cmd->add_option("--threads", g.threads, "worker threads (0 = all cores)")->capture_default_str();
  cmd->add_option("-K,--stiffness", g.k, "DMP spring constant K")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--derivative-window", g.half_window,
                  "half-width (samples) of the local polynomial for velocities and accelerations")
      ->check(CLI::Range(1, 50))
      ->capture_default_str();
  cmd->add_option("--score-points", g.score_points,
                  "score longer segments by DTW over this many evenly spaced samples (0 = all)")
      ->check(CLI::Range(std::size_t{0}, std::size_t{1} << 30))
      ->capture_default_str();
  cmd->add_flag("--json", g.json, "machine-readable output");
}

learn::GridOptions grid_options(const GridArgs& g) {
  learn::GridOptions o;
  o.basis = parse_grid<int>(g.basis, "--basis");
  o.alpha = parse_grid<double>(g.alpha, "--alpha");
  o.dtw.kind = g.dtw == "fast" ? learn::DtwKind::Fast : learn::DtwKind::Exact;
  o.dtw.band = g.band;
  o.dtw.radius = g.radius;
  o.threads = g.threads;
  o.fit.k = g.k;
  o.fit.derivative_half_window = g.half_window;
  if (g.score_points == 1) throw CLI::ValidationError("--score-points", "must be 0 or at least 2");
  o.score_points = g.score_points;
  return o;
}

// A one-line progress bar on stderr, drawn only when stderr is a terminal.
class ProgressBar {
 public:
  ProgressBar() : enabled_(::isatty(STDERR_FILENO) == 1) {}
  ~ProgressBar() { finish(); }
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void update(const learn::LearnProgress& p) {
    if (!enabled_) return;
    constexpr int kCells = 24;
    const int done =
        p.trajectories == 0 ? 0 : static_cast<int>(kCells * p.trajectory / p.trajectories);
    std::string bar(static_cast<std::size_t>(done), '#');
    bar.resize(kCells, '.');
    char line[256];
    if (p.attempt != nullptr) {
      std::snprintf(line, sizeof line,
                    "[%s] trajectory %zu/%zu: samples %zu-%zu N=%d alpha=%g "
                    "DTW/sample %.2f mm %s",
                    bar.c_str(), p.trajectory + 1, p.trajectories, p.attempt->first,
                    p.attempt->last, p.attempt->n_basis, p.attempt->alpha,
                    1e3 * p.attempt->dtw_per_sample, p.attempt->accepted ? "ok" : "split");
    } else {
      std::snprintf(line, sizeof line, "[%s] trajectory %zu/%zu: %s", bar.c_str(), p.trajectory + 1,
                    p.trajectories, p.demo.c_str());
    }
    std::fprintf(stderr, "\r\033[K%s", line);
    std::fflush(stderr);
    drawn_ = true;
  }
  void finish() {
    if (drawn_) std::fprintf(stderr, "\r\033[K");
    drawn_ = false;
  }

 private:
  bool enabled_;
  bool drawn_ = false;
};

struct LearnArgs {
  std::vector<std::string> demos;
  std::string out;
  double epsilon = learn::SegmentOptions{}.epsilon;
  std::size_t min_split = learn::SegmentOptions{}.min_split;
  double orientation_weight = learn::GridOptions{}.orientation_weight;
  double noise_factor = learn::SegmentOptions{}.noise_factor;
  std::size_t min_condition_samples = learn::DemoOptions{}.min_condition_samples;
  double min_condition_time = 0;
  bool no_debounce = false;
  bool no_smooth = false;
  unsigned max_repeats = learn::GuardOptions{}.max_repeats;
  GridArgs grid;
};

// The text report of the flicker cleaning, one line per feature.
void print_conditions(const learn::LearnedModel& m) {
  for (const learn::ConditionReport& c : m.report.conditions) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "condition %s: %zu flicker%s removed (%zu samples, longest %.3f s); "
                  "proposed debounce %.3f s%s\n",
                  c.feature.c_str(), c.flickers, c.flickers == 1 ? "" : "s", c.flicker_samples,
                  c.longest_flicker_seconds, c.proposed_debounce_seconds,
                  c.debounce_shared ? " (the other features', none of its own seen)" : "");
    std::cout << buf;
  }
}

json learn_summary(const learn::LearnedModel& m) {
  json trajectories = json::array();
  for (const learn::TrajectoryReport& t : m.report.trajectories) {
    json dmps = json::array();
    for (const std::string& id : t.dmps) {
      const learn::DmpEntry* e = m.find_dmp(id);
      dmps.push_back({{"id", id},
                      {"n_basis", e->params.n_basis},
                      {"alpha", e->params.alpha},
                      {"dtw", e->dtw},
                      {"dtw_per_sample", e->dtw_per_sample}});
    }
    trajectories.push_back({{"demo", t.demo},
                            {"trajectory", t.trajectory},
                            {"segments", t.dmps.size()},
                            {"attempts", t.attempts.size()},
                            {"dmps", dmps},
                            {"noise_floor", t.noise_floor},
                            {"threshold", t.threshold},
                            {"seconds", t.seconds}});
  }
  const learn::LearnSettings& s = m.report.settings;
  return {
      {"trajectories", trajectories},
      {"conditions", learn::conditions_to_json(m.report.conditions)},
      {"runtime", {{"debounce_us", m.runtime.debounce_us}, {"max_repeats", m.runtime.max_repeats}}},
      {"min_condition_samples", s.min_condition_samples},
      {"min_condition_seconds", s.min_condition_seconds},
      {"noise_factor", s.noise_factor},
      {"epsilon", s.epsilon},
      {"score_points", s.score_points},
      {"dmps", m.dmps.size()},
      {"actions", m.actions.size()},
      {"total_seconds", m.report.total_seconds}};
}

void run_learn(const LearnArgs& a) {
  learn::LearnOptions o;
  o.grid = grid_options(a.grid);
  o.grid.orientation_weight = a.orientation_weight;
  o.segment.epsilon = a.epsilon;
  o.segment.min_split = a.min_split;
  o.segment.noise_factor = a.noise_factor;
  o.demo.min_condition_samples = a.min_condition_samples;
  o.demo.min_condition_seconds = a.min_condition_time;
  o.guards.debounce = !a.no_debounce;
  o.smooth.enabled = !a.no_smooth;
  o.guards.max_repeats = static_cast<std::uint16_t>(a.max_repeats);
  ProgressBar bar;
  const learn::LearnedModel m =
      learn::learn_files(a.demos, a.out, o, [&](const learn::LearnProgress& p) { bar.update(p); });
  bar.finish();
  if (a.grid.json) {
    std::cout << learn_summary(m).dump(2) << "\n";
    return;
  }
  for (const learn::TrajectoryReport& t : m.report.trajectories) {
    std::cout << t.demo << " trajectory " << t.trajectory << ": " << t.dmps.size() << " DMP"
              << (t.dmps.size() == 1 ? "" : "s") << " (";
    for (std::size_t i = 0; i < t.dmps.size(); ++i) {
      const learn::DmpEntry* e = m.find_dmp(t.dmps[i]);
      char buf[128];
      std::snprintf(buf, sizeof buf, "%sN=%d alpha=%g DTW/sample %.3f mm", i ? "; " : "",
                    e->params.n_basis, e->params.alpha, 1e3 * e->dtw_per_sample);
      std::cout << buf;
    }
    char buf[128];
    std::snprintf(buf, sizeof buf,
                  "), smoothed h=%d, noise floor %.3f mm, threshold %.3f mm, %.2f s",
                  t.smoothing_half_window, 1e3 * t.noise_floor, 1e3 * t.threshold, t.seconds);
    std::cout << buf << "\n";
  }
  print_conditions(m);
  if (!m.features.empty()) {
    std::cout << "runtime guards: max_repeats " << m.runtime.max_repeats << ", debounce";
    if (m.runtime.debounce_us.empty()) std::cout << " none";
    for (const auto& [feature, us] : m.runtime.debounce_us)
      std::cout << " " << feature << "=" << us << "us";
    std::cout << "\n";
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, " in %.2f s", m.report.total_seconds);
  std::cout << "wrote " << a.out << ": " << m.dmps.size() << " DMPs, " << m.actions.size()
            << " actions" << buf << "\n";
}

struct PlotArgs {
  std::string model;
  std::string demo;
  std::string out;
};

void run_plot(const PlotArgs& a) {
  const learn::LearnedModel m = learn::load_model(a.model);
  const learn::Demo d = learn::load_demo(a.demo);
  const std::vector<learn::PlotPanel> panels = learn::demo_vs_model_panels(m, d);
  std::size_t handovers = 0;
  for (const learn::PlotMarker& mk : panels.front().markers) handovers += mk.dashed ? 1 : 0;
  learn::write_file_atomically(
      a.out, learn::render_svg(a.demo + " vs " + a.model + " (" + std::to_string(handovers + 1) +
                                   " segments incl. trajectories)",
                               panels));
  std::cout << "wrote " << a.out << "\n";
}

struct BenchArgs {
  std::string dir;
  GridArgs grid;
};

void run_bench_lasa(const BenchArgs& a) {
  learn::GridOptions o = grid_options(a.grid);
  o.orientation_weight = 1.0;  // orientation-only data: DTW in radians
  const bool as_json = a.grid.json;
  const auto print_shape = [&](const learn::LasaShape& s) {
    if (as_json) {
      json demos = json::array();
      for (const learn::LasaDemoResult& r : s.demos) {
        demos.push_back({{"file", r.file},
                         {"n_basis", r.n_basis},
                         {"alpha", r.alpha},
                         {"rmse", r.rmse},
                         {"dtw", r.dtw},
                         {"seconds", r.seconds}});
      }
      std::cout << json{{"shape", s.name},
                        {"median_rmse", s.median_rmse},
                        {"median_dtw", s.median_dtw},
                        {"seconds", s.seconds},
                        {"demos", demos}}
                       .dump()
                << std::endl;
      return;
    }
    char line[160];
    std::snprintf(line, sizeof line,
                  "%-18s median_rmse %.6g  median_dtw %.6g  learn %.2f s (%zu demos)",
                  s.name.c_str(), s.median_rmse, s.median_dtw, s.seconds, s.demos.size());
    std::cout << line << std::endl;
  };
  const learn::LasaReport r = learn::bench_lasa(a.dir, o, print_shape);
  if (!as_json) {
    std::cout << r.shapes.size() << " shapes, RMSE in " << (r.orientation ? "radians" : "metres")
              << ", " << r.seconds << " s in all\n";
  }
  std::cout << "lasa_median_rmse " << r.median_rmse << std::endl;
}

}  // namespace

// Errors are thrown: main() prints them as one line and exits 1.
void add_learn_commands(CLI::App& app, Result& /*result*/) {
  auto learn_args = std::make_shared<LearnArgs>();
  CLI::App* learn =
      app.add_subcommand("learn", "learn a DMP library (and action chains) from demos");
  learn->add_option("demos", learn_args->demos, "demonstration CSV files")->required();
  learn->add_option("--out,-o", learn_args->out, "model file to write")->required();
  learn
      ->add_option("--epsilon", learn_args->epsilon,
                   "split threshold on the DTW per sample (metres)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  learn
      ->add_option("--min-split", learn_args->min_split,
                   "segments of at most this many samples are not split")
      ->check(CLI::Range(std::size_t{3}, std::size_t{1} << 30))
      ->capture_default_str();
  learn
      ->add_option("--orientation-weight", learn_args->orientation_weight,
                   "metres per radian of orientation error in the DTW point cost")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  learn
      ->add_option("--noise-factor", learn_args->noise_factor,
                   "threshold = sqrt(epsilon^2 + (factor * noise floor)^2); 0 = epsilon alone")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  learn
      ->add_option("--min-condition-samples", learn_args->min_condition_samples,
                   "a condition value held for fewer samples is flicker and removed (0 = keep all)")
      ->check(CLI::Range(std::size_t{0}, std::size_t{1} << 30))
      ->capture_default_str();
  learn
      ->add_option("--min-condition-time", learn_args->min_condition_time,
                   "the same in seconds (over the median sample period); overrides the count")
      ->check(CLI::NonNegativeNumber);
  learn->add_flag("--no-smooth", learn_args->no_smooth,
                  "fit the DMPs to the recorded samples as they are (no tracker-noise smoothing)");
  learn->add_flag("--no-debounce", learn_args->no_debounce,
                  "do not write the proposed debounce into the model's runtime section");
  learn
      ->add_option("--max-repeats", learn_args->max_repeats,
                   "ineffective repeats of an action before the no-progress fault (0 = no limit)")
      ->check(CLI::Range(0u, 65535u))
      ->capture_default_str();
  add_grid_options(learn, learn_args->grid);
  learn->callback([learn_args] { run_learn(*learn_args); });

  auto plot_args = std::make_shared<PlotArgs>();
  CLI::App* plot = app.add_subcommand("plot", "SVG of a demo against the model's rollout");
  plot->add_option("model", plot_args->model, "model.json")->required();
  plot->add_option("--demo", plot_args->demo, "demonstration CSV the model was learned from")
      ->required();
  plot->add_option("--out,-o", plot_args->out, "SVG file to write")->required();
  plot->callback([plot_args] { run_plot(*plot_args); });

  auto bench_args = std::make_shared<BenchArgs>();
  CLI::App* bench = app.add_subcommand("bench", "benchmarks");
  bench->require_subcommand(1);
  CLI::App* lasa = bench->add_subcommand(
      "lasa", "one DMP per LASA demo; per shape the median RMSE; last line lasa_median_rmse X");
  lasa->add_option("--dir", bench_args->dir, "folder of shape folders of demo CSVs")
      ->required()
      ->check(CLI::ExistingDirectory);
  add_grid_options(lasa, bench_args->grid);
  lasa->callback([bench_args] { run_bench_lasa(*bench_args); });
}

}  // namespace btdmp::cli
