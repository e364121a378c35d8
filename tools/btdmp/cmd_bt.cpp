// btdmp learn-bt | bt-eval | show | export | merge: the BT stage of the learner on the command
// line.
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "btdmp/gen/bt_export.hpp"
#include "btdmp/learn/bt_eval.hpp"
#include "btdmp/learn/bt_learn.hpp"
#include "btdmp/learn/model_bt.hpp"
#include "commands.hpp"

namespace btdmp::cli {
namespace {

using nlohmann::json;

constexpr const char* kBtFormat = "btdmp-bt";
constexpr int kBtVersion = 1;

struct TreeArgs {  // options shared by learn-bt and merge
  std::size_t max_depth = 0;
  std::size_t min_samples_leaf = 1;
  bool no_prune = false;
  std::string goal_label = learn::kDefaultGoalLabel;
};

void add_tree_options(CLI::App* cmd, TreeArgs& t) {
  cmd->add_option("--max-depth", t.max_depth, "CART depth limit (0 = until every leaf is pure)")
      ->capture_default_str();
  cmd->add_option("--min-samples-leaf", t.min_samples_leaf, "CART: rows a leaf keeps at least")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--no-prune", t.no_prune, "use the unpruned tree (skip the pruning path)");
  cmd->add_option("--goal-label", t.goal_label, "label of terminal (goal) rows")
      ->capture_default_str();
}

learn::BtLearnOptions learn_options(const TreeArgs& t) {
  learn::BtLearnOptions o;
  o.cart.max_depth = t.max_depth;
  o.cart.min_samples_leaf = t.min_samples_leaf;
  o.prune = !t.no_prune;
  return o;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw std::runtime_error("cannot open '" + path + "'");
  }
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const std::string& path, const std::string& text) {
  if (path.empty() || path == "-") {
    std::cout << text;
    return;
  }
  learn::write_file_atomically(path, text);
}

// A tree from a file: model.json (its "bt"), a bt.json written by learn-bt, or a bare tree.
struct LoadedTree {
  learn::BtNode tree;
  std::string goal_label = learn::kDefaultGoalLabel;
  learn::ActionTable actions;   // known DMP chains (model.json only)
  learn::RuntimeGuards guards;  // debounce and max_repeats (model.json only)
};

LoadedTree load_tree(const std::string& path) {
  json j;
  try {
    j = json::parse(read_text(path));
  } catch (const json::parse_error& e) {
    throw std::runtime_error(path + ": not JSON: " + e.what());
  }
  LoadedTree out;
  const std::string format = j.is_object() && j.contains("format") && j["format"].is_string()
                                 ? j["format"].get<std::string>()
                                 : std::string();
  if (format == learn::kModelFormat) {
    const learn::LearnedModel m = learn::load_model(path);
    if (!m.bt) {
      throw std::runtime_error(path + ": the model has no behaviour tree (run `btdmp learn` on " +
                               "its demos, or `btdmp merge` it)");
    }
    out.tree = *m.bt;
    out.actions = learn::action_table(m);
    out.guards = m.runtime;
    return out;
  }
  try {
    if (format == kBtFormat) {
      if (!j.contains("bt")) {
        throw std::invalid_argument("missing field 'bt'");
      }
      out.tree = j["bt"].get<learn::BtNode>();
      if (j.contains("goal_label")) {
        out.goal_label = j["goal_label"].get<std::string>();
      }
    } else if (j.is_object() && j.contains("kind")) {
      out.tree = j.get<learn::BtNode>();
    } else {
      throw std::invalid_argument(std::string("neither a model (format \"") + learn::kModelFormat +
                                  "\"), a tree file (format \"" + kBtFormat +
                                  "\") nor a bare tree (field 'kind')");
    }
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  return out;
}

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string part; std::getline(ss, part, ',');) {
    if (!part.empty()) {
      out.push_back(part);
    }
  }
  return out;
}

void print_conflicts(const learn::BtLearnReport& r) {
  for (const learn::Conflict& c : r.conflicts) {
    std::cerr << "btdmp: warning: rows";
    for (std::size_t i : c.rows) {
      std::cerr << ' ' << i;
    }
    std::cerr << " have the same features but labels";
    for (const auto& [label, n] : c.counts) {
      std::cerr << ' ' << label << " x" << n;
    }
    std::cerr << "; resolved by majority: " << c.resolved << "\n";
  }
}

void print_report(const learn::BtLearnReport& r) {
  std::cout << "decision tree: " << r.tree_leaves << " leaves, depth " << r.tree_depth << "\n";
  std::cout << "pruning path (level, alpha, leaves, BT nodes, agreement with the unpruned tree):\n";
  for (const learn::PruneLevelReport& l : r.levels) {
    std::cout << "  " << std::setw(3) << l.level << "  " << std::setw(10) << std::setprecision(4)
              << l.alpha << "  " << std::setw(4) << l.leaves << "  " << std::setw(5)
              << (l.bt_nodes ? std::to_string(*l.bt_nodes) : std::string("-")) << "  " << std::fixed
              << std::setprecision(3) << l.agreement << std::defaultfloat
              << (l.selected ? "  <- selected" : "") << "\n";
  }
  std::cout << "equations of the selected level (tree paths -> minimised):\n";
  for (const learn::EquationReport& e : r.equations) {
    std::cout << "  " << e.label << " = " << e.tree << "\n"
              << "  " << std::string(e.label.size(), ' ') << " = " << e.minimized << "\n";
  }
  std::cout << "branches, in priority order:\n";
  for (const std::string& b : r.branches) {
    std::cout << "  " << b << "\n";
  }
  std::cout << "verified on " << r.verification.rows << " rows and " << r.verification.points
            << (r.verification.exhaustive ? " grid cells (all)\n" : " sampled grid cells\n");
}

// --- learn-bt --------------------------------------------------------------------------------
struct LearnBtArgs {
  std::string dataset, label, features, out;
  TreeArgs tree;
};

void run_learn_bt(const LearnBtArgs& a) {
  learn::CsvOptions csv;
  csv.label = a.label;
  csv.features = split_list(a.features);
  csv.goal_label = a.tree.goal_label;
  const learn::Dataset d = learn::load_dataset_csv(a.dataset, csv);
  std::cout << a.dataset << ": " << d.size() << " rows, " << d.features.size() << " features, "
            << learn::class_labels(d).size() << " classes\n";
  const learn::BtLearnResult r = learn::learn_bt(d, learn_options(a.tree));
  print_conflicts(r.report);
  print_report(r.report);
  std::cout << learn::render_text(r.tree);
  json out = {{"format", kBtFormat},        {"version", kBtVersion}, {"features", d.features},
              {"goal_label", d.goal_label}, {"bt", r.tree},          {"report", r.report}};
  learn::write_file_atomically(a.out, out.dump(2) + "\n");
  std::cout << "wrote " << a.out << " (" << r.report.seconds << " s)\n";
  std::cout << "accuracy " << r.report.accuracy << "\n";
  std::cout << "nodes " << r.report.bt_nodes << std::endl;
}

// --- bt-eval ---------------------------------------------------------------------------------
struct BtEvalArgs {
  std::string bt, dataset, label, features, goal_label;
  bool json = false;
};

void run_bt_eval(const BtEvalArgs& a) {
  const LoadedTree t = load_tree(a.bt);
  learn::CsvOptions csv;
  csv.label = a.label;
  csv.features = split_list(a.features);
  csv.goal_label = a.goal_label.empty() ? t.goal_label : a.goal_label;
  const learn::Dataset d = learn::load_dataset_csv(a.dataset, csv);
  const learn::DatasetScore s = learn::score_on_dataset(t.tree, d);
  const learn::BtEvaluator eval(t.tree, d.features);
  if (a.json) {
    json wrong = json::array();
    for (std::size_t i : s.wrong_rows) {
      wrong.push_back({{"row", i},
                       {"label", d.labels[i]},
                       {"selected", eval.label(d.rows[i].data(), d.goal_label)}});
    }
    std::cout << json{{"rows", s.rows},
                      {"correct", s.correct},
                      {"accuracy", s.accuracy},
                      {"nodes", s.nodes},
                      {"depth", learn::tree_depth(t.tree)},
                      {"wrong", wrong}}
                     .dump()
              << "\n";
  } else {
    std::cout << s.correct << " of " << s.rows << " rows select their label\n";
    for (std::size_t i : s.wrong_rows) {
      const std::string got = eval.label(d.rows[i].data(), d.goal_label);
      std::cout << "  row " << i << ": label " << d.labels[i] << ", tree selects "
                << (got.empty() ? "nothing (Failure)" : got) << "\n";
    }
  }
  std::cout << "accuracy " << s.accuracy << "\n";
  std::cout << "nodes " << s.nodes << std::endl;
}

// --- show / export ---------------------------------------------------------------------------
void run_show(const std::string& path) {
  const LoadedTree t = load_tree(path);
  std::cout << learn::render_text(t.tree, t.actions);
  std::cout << learn::count_nodes(t.tree) << " nodes, depth " << learn::tree_depth(t.tree)
            << std::endl;
}

void run_export(const std::string& path, const std::string& format, const std::string& out) {
  const LoadedTree t = load_tree(path);
  write_text(out, format == "dot" ? learn::to_dot(t.tree, t.actions)
                                  : learn::to_btcpp_xml(t.tree, "MainTree", t.guards));
}

// --- merge -----------------------------------------------------------------------------------
struct MergeArgs {
  std::vector<std::string> models;
  std::string out;
  std::optional<double> fill_missing;
  bool no_goal = false;
  TreeArgs tree;
};

void run_merge(const MergeArgs& a) {
  std::vector<learn::LearnedModel> models;
  for (const std::string& p : a.models) {
    models.push_back(learn::load_model(p));
  }
  learn::MergeOptions o;
  o.bt.learn = learn_options(a.tree);
  o.bt.dataset.goal_label = a.tree.goal_label;
  o.bt.dataset.final_trajectory_is_goal = !a.no_goal;
  o.bt.dataset.fill_missing = a.fill_missing;
  const learn::MergeResult r = learn::merge_models(models, a.models, o);
  for (const auto* list : {&r.dmps, &r.actions, &r.demos}) {
    const char* what = list == &r.dmps ? "DMP" : list == &r.actions ? "action" : "demo";
    for (const learn::Renamed& n : *list) {
      std::cout << a.models[n.model] << ": " << what << " '" << n.from << "' renamed '" << n.to
                << "'\n";
    }
  }
  std::cout << "merged " << models.size() << " models: " << r.model.dmps.size() << " DMPs, "
            << r.model.actions.size() << " actions, " << r.model.features.size() << " features\n";
  print_conflicts(r.bt.report);
  print_report(r.bt.report);
  std::cout << learn::render_text(*r.model.bt, learn::action_table(r.model));
  learn::save_model(r.model, a.out);
  std::cout << "wrote " << a.out << " (" << r.bt.report.seconds << " s for the tree)\n";
  std::cout << "accuracy " << r.bt.report.accuracy << "\n";
  std::cout << "nodes " << r.bt.report.bt_nodes << std::endl;
}

}  // namespace

// Errors are thrown: main() prints them as one line and exits 1.
void add_bt_commands(CLI::App& app, Result& /*result*/) {
  auto lb = std::make_shared<LearnBtArgs>();
  CLI::App* learn_bt = app.add_subcommand("learn-bt", "learn a behaviour tree from a labelled CSV");
  learn_bt->add_option("--dataset", lb->dataset, "CSV with a header row")->required();
  learn_bt->add_option("--label", lb->label, "the label column")->required();
  learn_bt->add_option("--features", lb->features, "feature columns a,b,c (default: all others)");
  learn_bt->add_option("--out,-o", lb->out, "tree file to write (bt.json)")->required();
  add_tree_options(learn_bt, lb->tree);
  learn_bt->callback([lb] { run_learn_bt(*lb); });

  auto ev = std::make_shared<BtEvalArgs>();
  CLI::App* eval = app.add_subcommand(
      "bt-eval", "accuracy of a tree on a labelled CSV; last lines: accuracy X, nodes N");
  eval->add_option("--bt", ev->bt, "bt.json, model.json or a bare tree")->required();
  eval->add_option("--dataset", ev->dataset, "CSV with a header row")->required();
  eval->add_option("--label", ev->label, "the label column")->required();
  eval->add_option("--features", ev->features, "feature columns a,b,c (default: all others)");
  eval->add_option("--goal-label", ev->goal_label, "label of goal rows (default: the tree file's)");
  eval->add_flag("--json", ev->json, "print the details as one JSON line first");
  eval->callback([ev] { run_bt_eval(*ev); });

  auto show_path = std::make_shared<std::string>();
  CLI::App* show = app.add_subcommand("show", "draw a model's (or bt.json's) tree in the terminal");
  show->add_option("model", *show_path, "model.json or bt.json")->required();
  show->callback([show_path] { run_show(*show_path); });

  struct ExportArgs {
    std::string model, format = "btcpp-xml", out;
  };
  auto ex = std::make_shared<ExportArgs>();
  CLI::App* exp = app.add_subcommand("export", "write a tree as BehaviorTree.CPP v4 XML or DOT");
  exp->add_option("model", ex->model, "model.json or bt.json")->required();
  exp->add_option("--format", ex->format, "btcpp-xml or dot")
      ->check(CLI::IsMember({"btcpp-xml", "dot"}))
      ->capture_default_str();
  exp->add_option("--out,-o", ex->out, "file to write (default: standard output)");
  exp->callback([ex] { run_export(ex->model, ex->format, ex->out); });

  auto mg = std::make_shared<MergeArgs>();
  CLI::App* merge = app.add_subcommand(
      "merge", "merge learned models' datasets D and learn one tree over them (their DMPs reused)");
  merge->add_option("models", mg->models, "model.json files")->required();
  merge->add_option("--out,-o", mg->out, "merged model to write")->required();
  merge->add_option("--fill-missing", mg->fill_missing,
                    "value for a feature that a model does not have (default: an error)");
  merge->add_flag("--no-goal", mg->no_goal,
                  "treat every trajectory as an action (no goal check from the demos' ends)");
  add_tree_options(merge, mg->tree);
  merge->callback([mg] { run_merge(*mg); });
}

}  // namespace btdmp::cli
