// model.json: the learned DMP library, one action chain per trajectory with its conditions (the
// paper's dataset D), the behaviour tree (filled by the BT stage) and the learning report.
// Schema, version 1: docs/model-format.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "btdmp/learn/bt_tree.hpp"
#include "btdmp/learn/dmp_fit.hpp"
#include "btdmp/learn/dtw.hpp"

namespace btdmp::learn {

inline constexpr const char* kModelFormat = "btdmp-model";
inline constexpr int kModelVersion = 1;

// A malformed or unreadable model; what() names the file and the JSON path ("dmps[2].weights").
class ModelFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Where a DMP was learned from: demo samples first..last of trajectory `trajectory`.
struct SegmentSource {
  std::string demo;
  std::size_t trajectory = 0;
  std::size_t first = 0, last = 0;  // demo sample indices, inclusive
  double t_first = 0, t_last = 0;   // seconds
};

struct DmpEntry {
  std::string id;
  DmpParams params;
  StartState start;  // the demo's state at the segment's first sample
  SegmentSource segment;
  double dtw = 0;             // DTW of the rollout against the segment, metres
  double dtw_per_sample = 0;  // dtw / samples (what epsilon is compared with)
};

// One trajectory's chain of DMPs and the condition values c_i it was demonstrated under.
struct ActionChain {
  std::string id;
  std::vector<std::string> dmps;
  std::map<std::string, double> conditions;  // feature name -> value
  std::string demo;
  std::size_t trajectory = 0;
};

// One grid search of Algorithm 1: over demo samples first..last, accepted or split in half.
struct Attempt {
  std::size_t first = 0, last = 0;
  int n_basis = 0;
  double alpha = 0;
  double dtw = 0;
  double dtw_per_sample = 0;
  bool accepted = false;
  double seconds = 0;
};

struct TrajectoryReport {
  std::string demo;
  std::size_t trajectory = 0;
  std::size_t first = 0, last = 0;      // demo samples
  std::vector<std::size_t> boundaries;  // demo samples where one DMP hands over to the next
  std::vector<std::string> dmps;
  std::vector<Attempt> attempts;  // in the order Algorithm 1 made them
  bool resampled = false;         // non-uniform sample times were resampled
  // Optional in model.json (absent in files written before them: read as 0).
  double noise_floor = 0;  // estimated tracking noise, metres per sample (docs/learning.md)
  double threshold = 0;    // the threshold Algorithm 1 applied to dtw_per_sample
  // Half window (samples) of the smoothing applied to the demo before segmenting and fitting
  // (smooth.hpp; the same for every trajectory of a demo); 0 = none. Optional in model.json.
  int smoothing_half_window = 0;
  // The noise floor left after that smoothing, from which `threshold` was set (= noise_floor
  // when not smoothed). Optional in model.json.
  double smoothed_noise_floor = 0;
  double seconds = 0;
};

// Per condition feature, over all demos: the flicker removed before splitting and the debounce
// time proposed for the runtime (docs/learning.md, "Flickering conditions"). Optional in
// model.json.
struct ConditionReport {
  std::string feature;
  std::size_t flickers = 0;              // short runs removed
  std::size_t flicker_samples = 0;       // samples whose value was replaced
  double longest_flicker_seconds = 0;    // the longest run removed
  double shortest_run_seconds = 0;       // the shortest inner run kept (0: none)
  double proposed_debounce_seconds = 0;  // 0: no flicker seen, no debounce needed
  // No flicker of this feature seen: the proposal is the other features' (learn.cpp). Optional in
  // model.json.
  bool debounce_shared = false;
};

// The settings the DMP stage ran with (so a report can be reproduced).
struct LearnSettings {
  double epsilon = 0;
  std::size_t min_split = 0;
  std::vector<int> basis;
  std::vector<double> alpha;
  DtwOptions dtw;
  FitOptions fit;
  double orientation_weight = 0;
  unsigned threads = 0;
  // Optional in model.json (defaults: those of files written before them).
  double noise_factor = 0;                // 0 = the bare epsilon
  std::size_t score_points = 0;           // 0 = DTW over every sample
  std::size_t min_condition_samples = 0;  // 0 = no flicker cleaning
  double min_condition_seconds = 0;
  bool smooth = false;  // demos smoothed before fitting (smooth.hpp); false in older files
};

// NOLINTNEXTLINE(bugprone-exception-escape): nlohmann::json's destructor is not provably nothrow
struct LearnReport {
  LearnSettings settings;
  std::vector<TrajectoryReport> trajectories;
  std::vector<ConditionReport> conditions;  // one per feature; empty without conditions
  double total_seconds = 0;
  nlohmann::json bt;  // the BT stage's report (free-form object; null = none)
};

// The runtime's guards against flickering perception and endless repetition (model.json
// "runtime", optional; docs/controller.md). Empty / 0 = off, which is what old files load as.
struct RuntimeGuards {
  // Feature name -> microseconds a change must persist before the tree sees it (absent = 0).
  std::map<std::string, std::uint32_t> debounce_us;
  std::uint16_t max_repeats = 0;  // ineffective repeats of an Action before a fault (0 = no limit)
  bool operator==(const RuntimeGuards&) const = default;
};

// NOLINTNEXTLINE(bugprone-exception-escape): its LearnReport member, see above
struct LearnedModel {
  std::vector<std::string> features;
  std::vector<DmpEntry> dmps;
  std::vector<ActionChain> actions;
  std::optional<BtNode> bt;
  LearnReport report;
  RuntimeGuards runtime;

  const DmpEntry* find_dmp(const std::string& id) const;  // null when absent
};

nlohmann::json model_to_json(const LearnedModel& model);
// The learning report's per-feature flicker figures ("conditions" in model.json and --json).
nlohmann::json conditions_to_json(const std::vector<ConditionReport>& conditions);
// `source` prefixes error messages (a file name).
LearnedModel model_from_json(const nlohmann::json& j, const std::string& source = "model");

// Writes to a temporary file in the same directory and renames it over `path`, so that `path`
// is either the old file or the complete new one. Throws ModelFileError (non-finite numbers, I/O).
void save_model(const LearnedModel& model, const std::string& path);
LearnedModel load_model(const std::string& path);

// Writes `text` to `path` atomically (temporary file in the same directory, then rename).
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace btdmp::learn
