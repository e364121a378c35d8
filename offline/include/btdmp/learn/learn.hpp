// The DMP stage of the learner: recursive segmentation of each trajectory (the paper's
// Algorithm 1) with a grid search per segment, and the whole path from demo files to model.json.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "btdmp/learn/demo.hpp"
#include "btdmp/learn/grid.hpp"
#include "btdmp/learn/model.hpp"
#include "btdmp/learn/smooth.hpp"

namespace btdmp::learn {

struct SegmentOptions {
  // Threshold on the DTW per segment sample (DTW / samples, metres): a segment whose best DMP
  // stays within it on average is accepted. See docs/learning.md for the default.
  double epsilon = 0.003;
  // A segment of at most this many samples is accepted whatever its DTW (Algorithm 1's
  // min_split). At least 3, so that every segment keeps 2 samples.
  std::size_t min_split = 20;
  // Noise-aware threshold: a segment is accepted when its DTW per sample is at most
  // sqrt(epsilon^2 + (noise_factor * floor)^2), floor the trajectory's estimated noise floor
  // (estimate_noise_floor): epsilon is then the model error tolerated beyond the noise, whatever
  // the noise level. 0 = the bare epsilon (the paper's rule). docs/learning.md, "Noise floor".
  double noise_factor = 1.0;
};

// A trajectory of fewer samples is given the noise floor of the whole series it lies in.
inline constexpr std::size_t kMinNoiseSamples = 32;

// The noise floor of samples begin..end of `series` as segment_trajectory estimates it (the whole
// series' for a trajectory of fewer than kMinNoiseSamples samples).
double trajectory_noise_floor(const PoseSeries& series, const GridOptions& grid, std::size_t begin,
                              std::size_t end);

// The threshold Algorithm 1 applies to a trajectory with this noise floor.
double segment_threshold(const SegmentOptions& segment, double noise_floor);

struct LearnedSegment {
  std::size_t first = 0, last = 0;  // samples of the trajectory, inclusive
  GridResult fit;
};

struct SegmentationResult {
  std::vector<LearnedSegment> segments;  // in order; consecutive ones share a boundary sample
  std::vector<Attempt> attempts;         // every grid search, trajectory sample indices
  double noise_floor = 0;                // estimated, metres per sample (0 = not estimated)
  double threshold = 0;                  // what dtw_per_sample was compared with
  double seconds = 0;
};

// Called after every grid search of Algorithm 1 (on the calling thread).
using AttemptCallback = std::function<void(const Attempt&)>;

// Algorithm 1 on one trajectory: fit the remaining part; if its DTW per sample exceeds epsilon
// and it is longer than min_split, halve it and retry on the first half; once accepted, continue
// with all that remains. The trajectory is samples first..last of `series` (default: all of it;
// the samples around it serve the derivative estimates at its ends), and the sample indices in
// the result are those of `series`. The threshold is segment_threshold of the noise floor of
// first..last (of the whole series below kMinNoiseSamples). Throws std::invalid_argument for
// min_split < 3, epsilon < 0 or noise_factor < 0.
SegmentationResult segment_trajectory(const PoseSeries& series, const GridOptions& grid,
                                      const SegmentOptions& segment,
                                      const AttemptCallback& on_attempt = {}, std::size_t first = 0,
                                      std::size_t last = kWholeSeries);

// What learn_model writes into the model's runtime guards (model.json "runtime").
struct GuardOptions {
  // Each feature with a proposed debounce (report.conditions) gets it, in microseconds rounded
  // up (so the flicker that set it is still filtered) and capped at rt::kMaxDebounceUs.
  bool debounce = true;
  // Ineffective repeats of an action before the no-progress fault (0 = no limit). 5 lets a
  // retried action play 6 times, far more than a demo shows, yet stops a stuck loop in seconds.
  std::uint16_t max_repeats = 5;
};

struct LearnOptions {
  GridOptions grid;
  SegmentOptions segment;
  DemoOptions demo;
  GuardOptions guards;
  // Tracker noise removed before segmenting and fitting (docs/learning.md, "Smoothing").
  SmoothOptions smooth;
};

// The guards `options` asks for, from the condition reports of a learned model. Features
// without a proposed debounce get no entry (no debounce); debounce off gives an empty table.
RuntimeGuards runtime_guards(const std::vector<ConditionReport>& conditions,
                             const GuardOptions& options);

struct LearnProgress {
  std::size_t trajectory = 0;    // 0-based, over all demos
  std::size_t trajectories = 0;  // total
  std::string demo;
  const Attempt* attempt = nullptr;  // null when a trajectory starts
};
using ProgressCallback = std::function<void(const LearnProgress&)>;

// Splits every demo into trajectories, segments and fits each, and assembles the model (no BT:
// learn_files adds it).
// All demos must have the same set of condition columns. Throws DemoError or
// std::invalid_argument.
LearnedModel learn_model(const std::vector<Demo>& demos, const LearnOptions& options,
                         const ProgressCallback& progress = {});

// Loads every file first (so a bad file fails before any work), learns the DMPs and, when the
// demos have condition columns, the behaviour tree (learn_model_bt), and writes `out`
// atomically: on any error no file is written and an existing `out` is left as it was.
LearnedModel learn_files(const std::vector<std::string>& demo_paths, const std::string& out,
                         const LearnOptions& options, const ProgressCallback& progress = {});

// The chain of a trajectory rolled out as the runtime plays it: each DMP starts from the state
// the previous one ended in (its own recorded start for the first) and runs at its segment's
// sample period divided by `substeps`, sampled at the segment's sample times. Consecutive DMPs
// share their boundary sample, which appears once. `boundaries` receives the sample index where
// each DMP after the first takes over. Throws ModelFileError for an unknown DMP id.
PoseSeries rollout_chain(const LearnedModel& model, const ActionChain& chain, int substeps = 1,
                         std::vector<std::size_t>* boundaries = nullptr);

}  // namespace btdmp::learn
