// Algorithm 1 and the demos -> model pipeline.
#include "btdmp/learn/learn.hpp"

#include "btdmp/learn/model_bt.hpp"
#include "btdmp/rt/model.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <stdexcept>

namespace btdmp::learn {

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// A file name turned into an identifier part: [A-Za-z0-9_], not starting with a digit.
std::string stem_id(const std::string& path) {
  std::string stem = std::filesystem::path(path).stem().string();
  for (char& c : stem) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
    if (!ok) c = '_';
  }
  if (stem.empty() || (stem[0] >= '0' && stem[0] <= '9')) stem = "d" + stem;
  return stem;
}

// One identifier stem per demo, made unique with a numeric suffix.
std::vector<std::string> demo_stems(const std::vector<Demo>& demos) {
  std::vector<std::string> stems;
  std::set<std::string> used;
  for (const Demo& d : demos) {
    const std::string base = stem_id(d.source);
    std::string s = base;
    for (int k = 2; used.count(s) != 0; ++k) s = base + "_" + std::to_string(k);
    used.insert(s);
    stems.push_back(s);
  }
  return stems;
}

void check_features(const std::vector<Demo>& demos) {
  const std::set<std::string> want(demos.front().features.begin(), demos.front().features.end());
  for (const Demo& d : demos) {
    const std::set<std::string> have(d.features.begin(), d.features.end());
    if (have != want) {
      std::string names;
      for (const std::string& f : demos.front().features) names += (names.empty() ? "" : ",") + f;
      throw DemoError(d.source, 1, 0,
                      "condition columns differ from those of " + demos.front().source + " (" +
                          (names.empty() ? "none" : names) + ")");
    }
  }
}

LearnSettings settings_of(const LearnOptions& o) {
  LearnSettings s;
  s.epsilon = o.segment.epsilon;
  s.min_split = o.segment.min_split;
  s.basis = o.grid.basis;
  s.alpha = o.grid.alpha;
  s.dtw = o.grid.dtw;
  s.fit = o.grid.fit;
  s.orientation_weight = o.grid.orientation_weight;
  s.threads = resolve_threads(o.grid.threads);
  s.noise_factor = o.segment.noise_factor;
  s.score_points = o.grid.score_points;
  s.min_condition_samples = o.demo.min_condition_samples;
  s.min_condition_seconds = o.demo.min_condition_seconds;
  s.smooth = o.smooth.enabled;
  return s;
}

// Per feature over all demos: flicker removed, and the debounce proposed for the runtime: one
// sample period longer than the longest flicker seen (so that it is filtered out), at most half
// the shortest genuine run (so that no genuine change is). A feature with no flicker seen takes
// the longest proposal of the features that flickered: they come from the same perception, and a
// few hundred frames without a flip of one feature are no evidence that it never flips (at 1 %
// per frame, 350 frames pass without one 3 % of the time). 0 when no feature flickered.
std::vector<ConditionReport> condition_reports(const std::vector<std::string>& features,
                                               const std::vector<ConditionCleaning>& cleanings) {
  std::vector<ConditionReport> out;
  for (std::size_t f = 0; f < features.size(); ++f) {
    ConditionReport r;
    r.feature = features[f];
    for (const ConditionCleaning& c : cleanings) {
      const auto it =
          std::find_if(c.features.begin(), c.features.end(),
                       [&](const FeatureCleaning& x) { return x.feature == r.feature; });
      if (it == c.features.end()) continue;
      const double dt = c.sample_period;
      r.flickers += it->flickers;
      r.flicker_samples += it->flicker_samples;
      const double longest = static_cast<double>(it->longest_flicker) * dt;
      r.longest_flicker_seconds = std::max(r.longest_flicker_seconds, longest);
      if (it->flickers > 0) {
        r.proposed_debounce_seconds = std::max(r.proposed_debounce_seconds, longest + dt);
      }
      const double shortest = static_cast<double>(it->shortest_run) * dt;
      if (shortest > 0 && (r.shortest_run_seconds == 0 || shortest < r.shortest_run_seconds)) {
        r.shortest_run_seconds = shortest;
      }
    }
    out.push_back(std::move(r));
  }
  double shared = 0;
  for (const ConditionReport& r : out) shared = std::max(shared, r.proposed_debounce_seconds);
  for (ConditionReport& r : out) {
    if (r.flickers == 0 && shared > 0) {
      r.proposed_debounce_seconds = shared;
      r.debounce_shared = true;
    }
    if (r.shortest_run_seconds > 0) {
      r.proposed_debounce_seconds =
          std::min(r.proposed_debounce_seconds, 0.5 * r.shortest_run_seconds);
    }
  }
  return out;
}

}  // namespace

RuntimeGuards runtime_guards(const std::vector<ConditionReport>& conditions,
                             const GuardOptions& options) {
  RuntimeGuards g;
  g.max_repeats = options.max_repeats;
  if (!options.debounce) return g;
  for (const ConditionReport& c : conditions) {
    if (!(c.proposed_debounce_seconds > 0)) continue;
    // Rounded up, with a nanosecond of slack so that a value exact in microseconds (0.02 s
    // stored as 0.0200000000004) is not pushed up by one.
    const double us = std::ceil(c.proposed_debounce_seconds * 1e6 - 1e-3);
    g.debounce_us[c.feature] = us >= static_cast<double>(rt::kMaxDebounceUs)
                                   ? rt::kMaxDebounceUs
                                   : static_cast<std::uint32_t>(us);
  }
  return g;
}

double trajectory_noise_floor(const PoseSeries& series, const GridOptions& grid, std::size_t begin,
                              std::size_t end) {
  // A short trajectory holds too few third differences for a median: it takes the floor of
  // the whole recording (the tracker's noise does not change within one).
  const bool short_one = end - begin + 1 < kMinNoiseSamples;
  return short_one ? estimate_noise_floor(series, grid.orientation_weight).floor
                   : estimate_noise_floor(series, grid.orientation_weight, begin, end).floor;
}

double segment_threshold(const SegmentOptions& segment, double noise_floor) {
  const double noise = segment.noise_factor * noise_floor;
  return std::sqrt(segment.epsilon * segment.epsilon + noise * noise);
}

SegmentationResult segment_trajectory(const PoseSeries& series, const GridOptions& grid,
                                      const SegmentOptions& seg, const AttemptCallback& on_attempt,
                                      std::size_t begin, std::size_t end) {
  if (seg.min_split < 3) throw std::invalid_argument("segment_trajectory: min_split must be >= 3");
  if (!(seg.epsilon >= 0)) throw std::invalid_argument("segment_trajectory: epsilon must be >= 0");
  if (!(seg.noise_factor >= 0)) {
    throw std::invalid_argument("segment_trajectory: noise_factor must be >= 0");
  }
  if (end == kWholeSeries) end = series.size() - 1;
  if (series.size() < 2 || end >= series.size() || end <= begin) {
    throw std::invalid_argument("segment_trajectory: a trajectory of < 2 samples");
  }
  const auto started = std::chrono::steady_clock::now();
  SegmentationResult out;
  if (seg.noise_factor > 0) out.noise_floor = trajectory_noise_floor(series, grid, begin, end);
  out.threshold = segment_threshold(seg, out.noise_floor);
  std::size_t first = begin, last = end;
  for (;;) {
    GridResult fit = grid_search(series, grid, first, last);
    const std::size_t samples = last - first + 1;
    Attempt a;
    a.first = first;
    a.last = last;
    a.n_basis = fit.dmp.n_basis;
    a.alpha = fit.dmp.alpha;
    a.dtw = fit.dtw;
    a.dtw_per_sample = fit.dtw / static_cast<double>(samples);
    a.accepted = a.dtw_per_sample <= out.threshold || samples <= seg.min_split;
    a.seconds = fit.seconds;
    out.attempts.push_back(a);
    if (on_attempt) on_attempt(a);
    if (!a.accepted) {
      last = first + (last - first) / 2;  // the first half; its end is the next segment's start
      continue;
    }
    out.segments.push_back({first, last, std::move(fit)});
    if (last == end) break;
    first = last;
    last = end;
  }
  out.seconds = seconds_since(started);
  return out;
}

namespace {

// Every demo split into its trajectories; `cleanings` gets what cleaning each demo's condition
// columns removed, `total` the number of trajectories (for the progress report).
std::vector<std::vector<Trajectory>> split_demos(const std::vector<Demo>& demos,
                                                 const DemoOptions& options,
                                                 std::vector<ConditionCleaning>& cleanings,
                                                 std::size_t& total) {
  std::vector<std::vector<Trajectory>> trajectories;
  cleanings.assign(demos.size(), ConditionCleaning{});
  total = 0;
  for (std::size_t di = 0; di < demos.size(); ++di) {
    trajectories.push_back(split_trajectories(demos[di], options, &cleanings[di]));
    total += trajectories.back().size();
  }
  return trajectories;
}

// One demo's pose as its trajectories are learned from.
struct DemoPose {
  bool resampled = false;
  PoseSeries recorded;  // uniform in time
  SmoothChoice smoothing;
  PoseSeries pose;  // recorded, smoothed
};

DemoPose demo_pose(const Demo& demo, const LearnOptions& options) {
  DemoPose out;
  // The whole demo is what the trajectories are segmented in: derivative stencils reach across
  // condition changes. Non-uniform sample times are resampled, as many samples, once.
  out.resampled = is_nonuniform(demo.pose);
  out.recorded = out.resampled ? resample_uniform(demo.pose) : demo.pose;
  // The DMPs are fitted to, and scored against, the motion without the tracker's noise: a DMP
  // that follows the noise of one recording replays it in every trial.
  out.smoothing = choose_smoothing(out.recorded, options.grid.orientation_weight, options.smooth);
  out.pose = smooth_pose(out.recorded, out.smoothing.half_window);
  return out;
}

// The segments of trajectory `tr` become DMPs "<action>_s<j>" of the model, in order, chained in
// its action and listed, with the samples where they hand over, in its report.
void add_segment_dmps(SegmentationResult& seg, const std::string& source, const Trajectory& tr,
                      const PoseSeries& pose, ActionChain& chain, TrajectoryReport& rep,
                      LearnedModel& model) {
  for (std::size_t j = 0; j < seg.segments.size(); ++j) {
    LearnedSegment& s = seg.segments[j];
    DmpEntry e;
    e.id = chain.id + "_s" + std::to_string(j);
    e.params = std::move(s.fit.dmp);
    e.start = std::move(s.fit.start);
    e.segment = {source, tr.index, s.first, s.last, pose.t[s.first], pose.t[s.last]};
    e.dtw = s.fit.dtw;
    e.dtw_per_sample = s.fit.dtw / static_cast<double>(s.last - s.first + 1);
    if (j > 0) rep.boundaries.push_back(s.first);
    chain.dmps.push_back(e.id);
    rep.dmps.push_back(e.id);
    model.dmps.push_back(std::move(e));
  }
}

// Algorithm 1 on one trajectory: its action, DMPs and report go into the model. `p` says which
// trajectory this is, for the progress callback.
void learn_trajectory(const Demo& demo, const std::string& stem, const Trajectory& tr,
                      const DemoPose& dp, const LearnOptions& options,
                      const ProgressCallback& progress, LearnProgress p, LearnedModel& model) {
  if (progress) progress(p);
  TrajectoryReport rep;
  rep.demo = demo.source;
  rep.trajectory = tr.index;
  rep.first = tr.first;
  rep.last = tr.last;
  rep.resampled = dp.resampled;
  rep.smoothing_half_window = dp.smoothing.half_window;
  SegmentationResult seg = segment_trajectory(
      dp.pose, options.grid, options.segment,
      [&](const Attempt& a) {
        if (!progress) return;
        p.attempt = &a;
        progress(p);
      },
      tr.first, tr.last);
  ActionChain chain;
  chain.id = stem + "_t" + std::to_string(tr.index);
  chain.demo = demo.source;
  chain.trajectory = tr.index;
  for (std::size_t f = 0; f < demo.features.size(); ++f) {
    chain.conditions[demo.features[f]] = tr.conditions[f];
  }
  add_segment_dmps(seg, demo.source, tr, dp.pose, chain, rep, model);
  rep.attempts = std::move(seg.attempts);
  // The recording's noise is what the report shows; the threshold was set from what is left
  // of it after smoothing, as that is the series the DTW compares with.
  rep.noise_floor = dp.smoothing.half_window > 0
                        ? trajectory_noise_floor(dp.recorded, options.grid, tr.first, tr.last)
                        : seg.noise_floor;
  rep.smoothed_noise_floor = seg.noise_floor;
  rep.threshold = seg.threshold;
  rep.seconds = seg.seconds;
  model.report.trajectories.push_back(std::move(rep));
  model.actions.push_back(std::move(chain));
}

}  // namespace

LearnedModel learn_model(const std::vector<Demo>& demos, const LearnOptions& options,
                         const ProgressCallback& progress) {
  if (demos.empty()) throw std::invalid_argument("learn_model: no demonstrations");
  const auto started = std::chrono::steady_clock::now();
  check_features(demos);
  const std::vector<std::string> stems = demo_stems(demos);
  std::vector<ConditionCleaning> cleanings;
  std::size_t total = 0;
  const std::vector<std::vector<Trajectory>> trajectories =
      split_demos(demos, options.demo, cleanings, total);

  LearnedModel model;
  model.features = demos.front().features;
  model.report.settings = settings_of(options);
  if (!model.features.empty())
    model.report.conditions = condition_reports(model.features, cleanings);
  // Guards only for a model with conditions: without a tree there is nothing to debounce or
  // repeat.
  if (!model.features.empty())
    model.runtime = runtime_guards(model.report.conditions, options.guards);
  std::size_t index = 0;
  for (std::size_t di = 0; di < demos.size(); ++di) {
    const DemoPose dp = demo_pose(demos[di], options);
    for (const Trajectory& tr : trajectories[di]) {
      const LearnProgress p{index, total, demos[di].source, nullptr};
      learn_trajectory(demos[di], stems[di], tr, dp, options, progress, p, model);
      ++index;
    }
  }
  model.report.total_seconds = seconds_since(started);
  return model;
}

LearnedModel learn_files(const std::vector<std::string>& paths, const std::string& out,
                         const LearnOptions& options, const ProgressCallback& progress) {
  std::vector<Demo> demos;
  demos.reserve(paths.size());
  for (const std::string& p : paths) demos.push_back(load_demo(p, options.demo));
  LearnedModel model = learn_model(demos, options, progress);
  // Both stages: with condition columns the tree over them is learned too, so the model written
  // is complete and runnable. Demos without conditions (LASA shapes) have no decisions to learn.
  if (!model.features.empty()) learn_model_bt(model);
  save_model(model, out);
  return model;
}

PoseSeries rollout_chain(const LearnedModel& model, const ActionChain& chain, int substeps,
                         std::vector<std::size_t>* boundaries) {
  if (chain.dmps.empty()) throw ModelFileError("action '" + chain.id + "' has no DMP");
  PoseSeries out;
  StartState state;
  if (boundaries != nullptr) boundaries->clear();
  for (std::size_t j = 0; j < chain.dmps.size(); ++j) {
    const DmpEntry* e = model.find_dmp(chain.dmps[j]);
    if (e == nullptr)
      throw ModelFileError("action '" + chain.id + "': unknown DMP '" + chain.dmps[j] + "'");
    const std::size_t samples = e->segment.last - e->segment.first + 1;
    const double dt = e->params.tau / static_cast<double>(samples - 1);
    std::vector<StartState> states;
    const PoseSeries part = rollout(e->params, j == 0 ? e->start : state, dt, samples, substeps,
                                    e->segment.t_first, &states);
    state = states.back();
    if (j == 0) {
      out = part;
      continue;
    }
    if (part.pos_dims != out.pos_dims || part.has_orientation != out.has_orientation) {
      throw ModelFileError("action '" + chain.id + "': its DMPs differ in dimensions");
    }
    if (boundaries != nullptr) boundaries->push_back(out.size() - 1);
    const auto old_rows = static_cast<Eigen::Index>(out.size());
    const auto add = static_cast<Eigen::Index>(samples - 1);
    out.t.insert(out.t.end(), part.t.begin() + 1, part.t.end());
    out.position.conservativeResize(old_rows + add, Eigen::NoChange);
    if (out.pos_dims > 0) out.position.bottomRows(add) = part.position.bottomRows(add);
    if (out.has_orientation) {
      out.quaternion.conservativeResize(old_rows + add, Eigen::NoChange);
      out.quaternion.bottomRows(add) = part.quaternion.bottomRows(add);
      // Keep the sign continuous across the hand-over.
      for (Eigen::Index k = old_rows; k < old_rows + add; ++k) {
        if (out.quaternion.row(k).dot(out.quaternion.row(k - 1)) < 0) {
          out.quaternion.row(k) *= -1.0;
        }
      }
    }
  }
  return out;
}

}  // namespace btdmp::learn
