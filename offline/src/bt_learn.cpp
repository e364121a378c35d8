// The BT stage end to end: CART, pruning path, a BT per level, selection, report.
#include "btdmp/learn/bt_learn.hpp"

#include <chrono>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "btdmp/learn/bt_eval.hpp"

namespace btdmp::learn {
namespace {

void fill_equations(const BuiltBt& built, BtLearnReport& r) {
  r.equations.clear();
  for (std::size_t c = 0; c < built.equations.size(); ++c) {
    EquationReport e;
    e.label = built.equations[c].label;
    e.tree = built.space.to_string(built.equations[c]);
    e.minimized = built.space.to_string(built.minimized[c]);
    e.tree_literals = built.equations[c].literal_count();
    e.minimized_literals = built.minimized[c].literal_count();
    e.primes = built.stats[c].primes;
    e.exact = built.stats[c].exact;
    r.equations.push_back(std::move(e));
  }
  r.branches.clear();
  for (const Sop& s : built.branches) {
    r.branches.push_back(s.label + " <- " + built.space.to_string(s));
  }
}

void describe_dataset(const Dataset& d, BtLearnReport& r) {
  r.rows = d.size();
  r.features = d.features;
  r.classes = class_labels(d);
  r.goal_label = d.goal_label;
  r.conflicts = find_conflicts(d);
}

// The unpruned tree's class on every row: what each pruned level must agree with.
std::vector<std::string> reference_labels(const DecisionTree& full, const Dataset& d) {
  std::vector<std::string> reference;
  reference.reserve(d.size());
  for (const auto& row : d.rows) {
    reference.push_back(full.predict(row.data()));
  }
  return reference;
}

std::vector<PruningLevel> pruning_levels(const DecisionTree& full, const BtLearnOptions& options) {
  std::vector<PruningLevel> path;
  if (options.prune) {
    path = cost_complexity_path(full);
  } else {
    path.push_back({0.0, 0.0, full});
  }
  return path;
}

std::size_t agreeing_rows(const BtNode& tree, const Dataset& d,
                          const std::vector<std::string>& reference) {
  const BtEvaluator eval(tree, d.features);
  std::size_t same = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    same += eval.label(d.rows[i].data(), d.goal_label) == reference[i] ? 1 : 0;
  }
  return same;
}

// A BT for every level of the path, each reported; the most pruned level whose BT agrees with
// the unpruned tree on every row is selected (its decision tree into result, its level into the
// report) and its BT returned, or none if no level agrees.
std::optional<BuiltBt> select_level(const std::vector<PruningLevel>& path, const Dataset& d,
                                    const std::vector<std::string>& reference,
                                    const BtLearnOptions& options, BtLearnResult& result) {
  BtLearnReport& r = result.report;
  // Every level is built with the greedy branch order: a level's BT equals its decision tree
  // (checked), so its agreement does not depend on the order. The selected level is rebuilt with
  // the configured (exact) order search in learn_bt.
  BtBuildOptions quick = options.build;
  quick.exact_order_max_classes = 0;
  std::optional<BuiltBt> chosen;
  for (std::size_t k = 0; k < path.size(); ++k) {
    PruneLevelReport level;
    level.level = k;
    level.alpha = path[k].alpha;
    level.leaves = path[k].tree.leaf_count();
    level.depth = path[k].tree.depth();
    std::optional<BuiltBt> built;
    try {
      built = build_bt(path[k].tree, d, quick);
    } catch (const std::runtime_error&) {
      if (k == 0) {
        throw;  // the unpruned tree never acts: nothing to learn
      }
    }
    if (built) {
      level.bt_nodes = count_nodes(built->tree);
      const std::size_t same = agreeing_rows(built->tree, d, reference);
      level.agreement = static_cast<double>(same) / static_cast<double>(d.size());
      if (same == d.size()) {
        r.selected_level = k;
        result.decision_tree = path[k].tree;
        chosen = std::move(built);
      }
    }
    r.levels.push_back(level);
  }
  return chosen;
}

}  // namespace

BtLearnResult learn_bt(const Dataset& d, const BtLearnOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  validate(d);
  BtLearnResult result;
  BtLearnReport& r = result.report;
  describe_dataset(d, r);

  const DecisionTree full = fit_cart(d, options.cart);
  r.tree_nodes = full.nodes.size();
  r.tree_leaves = full.leaf_count();
  r.tree_depth = full.depth();
  const std::vector<std::string> reference = reference_labels(full, d);
  const std::vector<PruningLevel> path = pruning_levels(full, options);
  std::optional<BuiltBt> chosen = select_level(path, d, reference, options, result);
  if (!chosen) {
    throw std::logic_error("learn_bt: the unpruned level does not agree with itself");
  }
  if (options.build.exact_order_max_classes > 0) {
    BuiltBt best = build_bt(result.decision_tree, d, options.build);
    if (count_nodes(best.tree) <= count_nodes(chosen->tree)) {
      chosen = std::move(best);
    }
  }
  r.levels[r.selected_level].selected = true;
  r.levels[r.selected_level].bt_nodes = count_nodes(chosen->tree);
  result.tree = std::move(chosen->tree);
  fill_equations(*chosen, r);
  r.verification = chosen->verification;
  r.bt_nodes = count_nodes(result.tree);
  r.bt_depth = tree_depth(result.tree);
  r.accuracy = score_on_dataset(result.tree, d).accuracy;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

void to_json(nlohmann::json& j, const BtLearnReport& r) {
  j = nlohmann::json::object();
  j["rows"] = r.rows;
  j["features"] = r.features;
  j["classes"] = r.classes;
  j["goal_label"] = r.goal_label;
  j["conflicts"] = nlohmann::json::array();
  for (const Conflict& c : r.conflicts) {
    j["conflicts"].push_back({{"rows", c.rows}, {"counts", c.counts}, {"resolved", c.resolved}});
  }
  j["decision_tree"] = {
      {"nodes", r.tree_nodes}, {"leaves", r.tree_leaves}, {"depth", r.tree_depth}};
  j["pruning"] = nlohmann::json::array();
  for (const PruneLevelReport& l : r.levels) {
    nlohmann::json lj = {{"level", l.level}, {"alpha", l.alpha},         {"leaves", l.leaves},
                         {"depth", l.depth}, {"agreement", l.agreement}, {"selected", l.selected}};
    lj["bt_nodes"] = l.bt_nodes ? nlohmann::json(*l.bt_nodes) : nlohmann::json(nullptr);
    j["pruning"].push_back(std::move(lj));
  }
  j["selected_level"] = r.selected_level;
  j["equations"] = nlohmann::json::array();
  for (const EquationReport& e : r.equations) {
    j["equations"].push_back({{"label", e.label},
                              {"tree", e.tree},
                              {"minimized", e.minimized},
                              {"tree_literals", e.tree_literals},
                              {"minimized_literals", e.minimized_literals},
                              {"primes", e.primes},
                              {"exact_cover", e.exact}});
  }
  j["branches"] = r.branches;
  j["verification"] = {{"exhaustive", r.verification.exhaustive},
                       {"grid_points", r.verification.points},
                       {"rows", r.verification.rows}};
  j["bt_nodes"] = r.bt_nodes;
  j["bt_depth"] = r.bt_depth;
  j["accuracy"] = r.accuracy;
  j["seconds"] = r.seconds;
}

}  // namespace btdmp::learn
