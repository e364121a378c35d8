// D of a model, the model's tree, and merging models (combined demonstrations).
#include "btdmp/learn/model_bt.hpp"

#include <algorithm>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

namespace btdmp::learn {
namespace {

// `id` if free, else "<id>_m<k>", then "<id>_m<k>_2", ...; the result is taken.
std::string take_unique(const std::string& id, std::size_t k, std::set<std::string>& taken) {
  std::string candidate = id;
  if (taken.count(candidate) != 0) {
    const std::string base = id + "_m" + std::to_string(k);
    candidate = base;
    for (std::size_t n = 2; taken.count(candidate) != 0; ++n) {
      candidate = base + "_" + std::to_string(n);
    }
  }
  taken.insert(candidate);
  return candidate;
}

std::string model_name(const std::vector<std::string>& names, std::size_t k) {
  return k < names.size() ? names[k] : "model " + std::to_string(k);
}

nlohmann::json dataset_json(const Dataset& d) {
  return {{"features", d.features}, {"rows", d.rows}, {"labels", d.labels}};
}

}  // namespace

Dataset dataset_from_model(const LearnedModel& model, const ModelDatasetOptions& options) {
  Dataset d;
  d.features = model.features;
  d.goal_label = options.goal_label;
  // Last trajectory and number of trajectories of every demo.
  std::map<std::string, std::pair<std::size_t, std::size_t>> demos;
  for (const ActionChain& a : model.actions) {
    auto [it, fresh] = demos.try_emplace(a.demo, a.trajectory, 0);
    it->second.first = std::max(it->second.first, a.trajectory);
    ++it->second.second;
  }
  for (const ActionChain& a : model.actions) {
    if (a.id == options.goal_label) {
      throw DatasetError("action '" + a.id + "' has the name of the goal label; choose another " +
                         "goal label");
    }
    std::vector<double> row;
    row.reserve(d.features.size());
    for (const std::string& f : d.features) {
      const auto it = a.conditions.find(f);
      if (it != a.conditions.end()) {
        row.push_back(it->second);
      } else if (options.fill_missing) {
        row.push_back(*options.fill_missing);
      } else {
        throw DatasetError("action '" + a.id + "' has no value for feature '" + f +
                           "' (set a fill value for missing features)");
      }
    }
    const auto& [last, count] = demos.at(a.demo);
    const bool goal = options.final_trajectory_is_goal && count >= 2 && a.trajectory == last;
    d.add_row(std::move(row), goal ? options.goal_label : a.id);
  }
  return d;
}

BtLearnResult learn_model_bt(LearnedModel& model, const ModelBtOptions& options) {
  const Dataset d = dataset_from_model(model, options.dataset);
  BtLearnResult result = learn_bt(d, options.learn);
  model.bt = result.tree;
  nlohmann::json report;
  to_json(report, result.report);
  report["dataset"] = dataset_json(d);
  report["goal_rule"] = options.dataset.final_trajectory_is_goal
                            ? "the last trajectory of each demo (of two or more) is its goal"
                            : "none: every trajectory is an action";
  model.report.bt = std::move(report);
  return result;
}

// The loosest guard of the inputs: per feature the longest debounce (a model's flicker is still
// filtered; a feature only one model debounces keeps that debounce), and the largest repeat
// limit, where 0 (no limit) wins, so that no action a model may repeat faults after the merge.
namespace {
RuntimeGuards merge_guards(const std::vector<LearnedModel>& models) {
  RuntimeGuards g;
  bool unlimited = false;
  for (const LearnedModel& in : models) {
    for (const auto& [feature, us] : in.runtime.debounce_us) {
      std::uint32_t& out = g.debounce_us[feature];
      out = std::max(out, us);
    }
    unlimited = unlimited || in.runtime.max_repeats == 0;
    g.max_repeats = std::max(g.max_repeats, in.runtime.max_repeats);
  }
  if (unlimited) g.max_repeats = 0;
  return g;
}
}  // namespace

namespace {

// Ids already taken by earlier inputs: a later input's clashing id is the one renamed.
struct TakenIds {
  std::set<std::string> dmps;
  std::set<std::string> actions;
  std::set<std::string> demos;
};

// An input's old id -> its id in the merged model.
using Renames = std::map<std::string, std::string>;

// The union of the inputs' features, in first-seen order.
std::vector<std::string> union_features(const std::vector<LearnedModel>& models) {
  std::vector<std::string> features;
  for (const LearnedModel& in : models) {
    for (const std::string& f : in.features) {
      if (std::find(features.begin(), features.end(), f) == features.end()) {
        features.push_back(f);
      }
    }
  }
  return features;
}

void check_features(const LearnedModel& in, const std::vector<std::string>& features,
                    const std::vector<std::string>& names, std::size_t k,
                    const std::optional<double>& fill) {
  for (const std::string& f : features) {
    if (std::find(in.features.begin(), in.features.end(), f) == in.features.end() && !fill) {
      throw ModelFileError("merge: " + model_name(names, k) + " has no feature '" + f +
                           "' that another model has; give a value for missing features " +
                           "(--fill-missing) or learn it with that feature");
    }
  }
}

// Appends input k's DMPs under unique ids; returns the renaming for its actions' chains.
Renames append_dmps(const LearnedModel& in, std::size_t k, TakenIds& taken, MergeResult& out) {
  Renames dmp_map;
  for (const DmpEntry& e : in.dmps) {
    DmpEntry copy = e;
    copy.id = take_unique(e.id, k, taken.dmps);
    if (copy.id != e.id) {
      out.dmps.push_back({k, e.id, copy.id});
    }
    dmp_map[e.id] = copy.id;
    out.model.dmps.push_back(std::move(copy));
  }
  return dmp_map;
}

// Unique names for every demo input k mentions (in actions, reports or DMP segments), so that
// each demo's goal row stays its own.
Renames rename_demos(const LearnedModel& in, std::size_t k, TakenIds& taken, MergeResult& out) {
  std::set<std::string> own_demos;
  for (const ActionChain& a : in.actions) {
    own_demos.insert(a.demo);
  }
  for (const TrajectoryReport& t : in.report.trajectories) {
    own_demos.insert(t.demo);
  }
  for (const DmpEntry& e : in.dmps) {
    own_demos.insert(e.segment.demo);
  }
  Renames demo_map;
  for (const std::string& demo : own_demos) {
    demo_map[demo] = take_unique(demo, k, taken.demos);
    if (demo_map[demo] != demo) {
      out.demos.push_back({k, demo, demo_map[demo]});
    }
  }
  return demo_map;
}

std::string renamed_dmp(const Renames& dmp_map, const std::string& id) {
  const auto it = dmp_map.find(id);
  return it == dmp_map.end() ? id : it->second;
}

// Appends input k's actions under unique ids, their chains and demos renamed, a missing
// feature filled with `fill` (check_features has made sure there is one).
void append_actions(const LearnedModel& in, std::size_t k, const Renames& dmp_map,
                    Renames& demo_map, const std::optional<double>& fill, TakenIds& taken,
                    MergeResult& out) {
  LearnedModel& m = out.model;
  for (const ActionChain& a : in.actions) {
    ActionChain copy = a;
    copy.id = take_unique(a.id, k, taken.actions);
    if (copy.id != a.id) {
      out.actions.push_back({k, a.id, copy.id});
    }
    for (std::string& d : copy.dmps) {
      d = renamed_dmp(dmp_map, d);
    }
    copy.demo = demo_map[a.demo];
    for (const std::string& f : m.features) {
      if (copy.conditions.count(f) == 0 && fill) {
        copy.conditions[f] = *fill;
      }
    }
    m.actions.push_back(std::move(copy));
  }
}

void append_trajectories(const LearnedModel& in, const Renames& dmp_map, Renames& demo_map,
                         LearnedModel& m) {
  for (const TrajectoryReport& t : in.report.trajectories) {
    TrajectoryReport copy = t;
    copy.demo = demo_map[t.demo];
    for (std::string& d : copy.dmps) {
      d = renamed_dmp(dmp_map, d);
    }
    m.report.trajectories.push_back(std::move(copy));
  }
}

// Input k into the merged model: its DMPs, demos, actions and reports, renamed where taken.
void merge_one(const LearnedModel& in, std::size_t k, const std::vector<std::string>& names,
               const std::optional<double>& fill, TakenIds& taken, MergeResult& out) {
  LearnedModel& m = out.model;
  check_features(in, m.features, names, k, fill);
  const Renames dmp_map = append_dmps(in, k, taken, out);
  Renames demo_map = rename_demos(in, k, taken, out);
  // The DMPs just appended still name their segment's demo by its old name.
  for (std::size_t i = m.dmps.size() - in.dmps.size(); i < m.dmps.size(); ++i) {
    m.dmps[i].segment.demo = demo_map[m.dmps[i].segment.demo];
  }
  append_actions(in, k, dmp_map, demo_map, fill, taken, out);
  append_trajectories(in, dmp_map, demo_map, m);
  m.report.total_seconds += in.report.total_seconds;
}

}  // namespace

MergeResult merge_models(const std::vector<LearnedModel>& models,
                         const std::vector<std::string>& names, const MergeOptions& options) {
  if (models.empty()) {
    throw ModelFileError("merge: no models given");
  }
  MergeResult out;
  LearnedModel& m = out.model;
  m.features = union_features(models);
  const std::optional<double> fill = options.bt.dataset.fill_missing;
  TakenIds taken;
  m.report.settings = models.front().report.settings;
  m.runtime = merge_guards(models);
  for (std::size_t k = 0; k < models.size(); ++k) {
    merge_one(models[k], k, names, fill, taken, out);
  }
  out.bt = learn_model_bt(m, options.bt);
  return out;
}

ActionTable action_table(const LearnedModel& model) {
  ActionTable table;
  for (const ActionChain& a : model.actions) {
    auto& chain = table[a.id];
    for (const std::string& id : a.dmps) {
      const DmpEntry* e = model.find_dmp(id);
      chain.push_back({id, e ? e->params.n_basis : 0, e ? e->params.alpha : 0.0});
    }
  }
  return table;
}

}  // namespace btdmp::learn
