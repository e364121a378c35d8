// Decision tree -> behaviour tree: per-class minimisation, priority ordering, factoring, checks.
#include "btdmp/learn/bt_build.hpp"

#include <algorithm>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>

#include "btdmp/learn/bt_eval.hpp"

namespace btdmp::learn {
namespace {

bool literal_less(const Literal& a, const Literal& b) {
  if (a.feature != b.feature) {
    return a.feature < b.feature;
  }
  if (a.op != b.op) {
    return a.op < b.op;
  }
  return a.threshold < b.threshold;
}

using Lits = std::vector<Literal>;  // a product, sorted by literal_less

bool has(const Lits& t, const Literal& l) {
  return std::binary_search(t.begin(), t.end(), l, literal_less);
}

Lits without(const Lits& t, const Lits& drop) {
  Lits out;
  for (const Literal& l : t) {
    if (!has(drop, l)) {
      out.push_back(l);
    }
  }
  return out;
}

BtNode composite(BtKind kind, std::vector<BtNode> children) {
  BtNode n;
  n.kind = kind;
  n.children = std::move(children);
  return n;
}

// One node for a conjunction list: the node itself, or a Sequence of them.
BtNode as_node(std::vector<BtNode> nodes) {
  if (nodes.size() == 1) {
    return std::move(nodes.front());
  }
  return composite(BtKind::Sequence, std::move(nodes));
}

std::vector<BtNode> conj(const CubeSpace& space, const std::vector<Lits>& terms);

// A Fallback equal to the OR of >= 2 non-empty products without a literal common to all: tries
// pulling out each of the most frequent literals and keeps the smallest tree.
BtNode disj(const CubeSpace& space, const std::vector<Lits>& terms) {
  std::vector<BtNode> flat;
  flat.reserve(terms.size());
  for (const Lits& t : terms) {
    flat.push_back(as_node(conj(space, {t})));
  }
  BtNode best = composite(BtKind::Fallback, std::move(flat));
  std::size_t best_nodes = count_nodes(best);

  std::map<Literal, std::size_t, decltype(&literal_less)> freq(&literal_less);
  for (const Lits& t : terms) {
    for (const Literal& l : t) {
      ++freq[l];
    }
  }
  std::vector<std::pair<Literal, std::size_t>> shared;
  for (const auto& [l, n] : freq) {
    if (n >= 2) {
      shared.emplace_back(l, n);
    }
  }
  std::stable_sort(shared.begin(), shared.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  const std::size_t tries = terms.size() <= 12 ? 3 : 1;
  if (shared.size() > tries) {
    shared.resize(tries);
  }

  for (const auto& [lit, n] : shared) {
    std::vector<Lits> with;
    std::vector<Lits> rest;
    for (const Lits& t : terms) {
      (has(t, lit) ? with : rest).push_back(t);
    }
    std::vector<BtNode> kids{as_node(conj(space, with))};
    if (rest.size() == 1) {
      kids.push_back(as_node(conj(space, rest)));
    } else {
      BtNode r = disj(space, rest);
      for (BtNode& c : r.children) {
        kids.push_back(std::move(c));
      }
    }
    BtNode cand = composite(BtKind::Fallback, std::move(kids));
    const std::size_t nodes = count_nodes(cand);
    if (nodes < best_nodes) {
      best_nodes = nodes;
      best = std::move(cand);
    }
  }
  return best;
}

// Nodes whose conjunction is the OR of `terms` (sorted products); empty result = true.
std::vector<BtNode> conj(const CubeSpace& space, const std::vector<Lits>& terms) {
  if (std::any_of(terms.begin(), terms.end(), [](const Lits& t) { return t.empty(); })) {
    return {};
  }
  Lits common = terms.front();
  for (const Lits& t : terms) {
    Lits keep;
    for (const Literal& l : common) {
      if (has(t, l)) {
        keep.push_back(l);
      }
    }
    common = std::move(keep);
  }
  std::vector<BtNode> out;
  for (const Literal& l : common) {
    out.push_back(condition_node(space, l));
  }
  if (terms.size() == 1) {
    return out;
  }
  std::vector<Lits> rest;
  rest.reserve(terms.size());
  for (const Lits& t : terms) {
    rest.push_back(without(t, common));
  }
  if (std::any_of(rest.begin(), rest.end(), [](const Lits& t) { return t.empty(); })) {
    return out;
  }
  if (!common.empty()) {
    for (BtNode& n : conj(space, rest)) {
      out.push_back(std::move(n));
    }
  } else {
    out.push_back(disj(space, rest));
  }
  return out;
}

std::vector<Lits> sorted_terms(const std::vector<Term>& terms) {
  std::vector<Lits> out;
  for (Lits t : terms) {
    std::sort(t.begin(), t.end(), literal_less);
    out.push_back(std::move(t));
  }
  return out;
}

BtNode action_node(const std::string& action) {
  BtNode n;
  n.kind = BtKind::Action;
  n.action = action;
  return n;
}

BtNode branch_node(const CubeSpace& space, const Sop& condition) {
  std::vector<BtNode> kids = condition_nodes(space, condition.terms);
  if (kids.empty()) {
    return action_node(condition.label);
  }
  kids.push_back(action_node(condition.label));
  return composite(BtKind::ReactiveSequence, std::move(kids));
}

bool same_condition(const BtNode& a, const BtNode& b) {
  return a.kind == BtKind::Condition && b.kind == BtKind::Condition && a.feature == b.feature &&
         a.op == b.op && a.threshold == b.threshold;
}

// The branch without condition `c` among its direct children (an Action alone when nothing
// else is left).
BtNode strip(const BtNode& branch, const BtNode& c) {
  BtNode out = branch;
  out.children.clear();
  for (const BtNode& k : branch.children) {
    if (!same_condition(k, c)) {
      out.children.push_back(k);
    }
  }
  if (out.children.size() == 1) {
    return std::move(out.children.front());
  }
  return out;
}

bool has_direct(const BtNode& branch, const BtNode& c) {
  if (branch.kind != BtKind::ReactiveSequence) {
    return false;
  }
  return std::any_of(branch.children.begin(), branch.children.end(),
                     [&](const BtNode& k) { return same_condition(k, c); });
}

// Nests runs of consecutive branches sharing a condition, ReactiveSequence(c,
// ReactiveFallback(stripped branches)), while that saves nodes. Order is kept, so priorities are.
void factor_branches(std::vector<BtNode>& kids, std::size_t start) {
  for (;;) {
    std::size_t best_save = 0;
    std::size_t best_i = 0;
    std::size_t best_j = 0;
    BtNode best_c;
    for (std::size_t i = start; i < kids.size(); ++i) {
      if (kids[i].kind != BtKind::ReactiveSequence) {
        continue;
      }
      for (const BtNode& c : kids[i].children) {
        if (c.kind != BtKind::Condition) {
          continue;
        }
        std::size_t before = count_nodes(kids[i]);
        std::size_t after = 2 + count_nodes(strip(kids[i], c));
        for (std::size_t j = i + 1; j < kids.size() && has_direct(kids[j], c); ++j) {
          before += count_nodes(kids[j]);
          after += count_nodes(strip(kids[j], c));
          if (before > after && before - after > best_save) {
            best_save = before - after;
            best_i = i;
            best_j = j;
            best_c = c;
          }
        }
      }
    }
    if (best_save == 0) {
      return;
    }
    std::vector<BtNode> inner;
    for (std::size_t k = best_i; k <= best_j; ++k) {
      inner.push_back(strip(kids[k], best_c));
    }
    factor_branches(inner, 0);
    BtNode fb = composite(BtKind::ReactiveFallback, std::move(inner));
    BtNode seq = composite(BtKind::ReactiveSequence, {best_c, std::move(fb)});
    kids.erase(kids.begin() + static_cast<std::ptrdiff_t>(best_i) + 1,
               kids.begin() + static_cast<std::ptrdiff_t>(best_j) + 1);
    kids[best_i] = std::move(seq);
  }
}

// The branch of pending class i when the classes in `placed` (flags over pending classes)
// come before it: its condition minimised with their regions, and the goal's, as
// don't-cares. Memoised: the orderings below ask for the same pairs many times.
struct Candidate {
  std::size_t nodes = 0;
  Sop condition;
};

class BranchCosts {
 public:
  BranchCosts(const CubeSpace& space, const std::vector<std::vector<Cube>>& on,
              const std::vector<Cube>& goal, const std::vector<std::size_t>& pending,
              const std::vector<std::string>& classes, const MinimizeOptions& options)
      : space_(space),
        on_(on),
        goal_(goal),
        pending_(pending),
        classes_(classes),
        options_(options) {}

  const Candidate& get(std::size_t i, const std::vector<bool>& placed) {
    auto key = std::make_pair(i, placed);
    if (const auto it = memo_.find(key); it != memo_.end()) {
      return it->second;
    }
    std::vector<Cube> dc = goal_;
    std::vector<Cube> off;  // the classes still to come after this branch
    for (std::size_t j = 0; j < pending_.size(); ++j) {
      auto& to = placed[j] ? dc : off;
      if (j != i) {
        to.insert(to.end(), on_[pending_[j]].begin(), on_[pending_[j]].end());
      }
    }
    Candidate c;
    c.condition.label = classes_[pending_[i]];
    for (const Cube& cube : minimize(space_, on_[pending_[i]], dc, options_, nullptr, &off)) {
      c.condition.terms.push_back(space_.term(cube));
    }
    c.nodes = count_nodes(branch_node(space_, c.condition));
    return memo_.emplace(std::move(key), std::move(c)).first->second;
  }

 private:
  const CubeSpace& space_;
  const std::vector<std::vector<Cube>>& on_;
  const std::vector<Cube>& goal_;
  const std::vector<std::size_t>& pending_;
  const std::vector<std::string>& classes_;
  MinimizeOptions options_;
  std::map<std::pair<std::size_t, std::vector<bool>>, Candidate> memo_;
};

std::vector<bool> flags(std::size_t mask, std::size_t n) {
  std::vector<bool> f(n);
  for (std::size_t i = 0; i < n; ++i) {
    f[i] = (mask >> i & 1U) != 0;
  }
  return f;
}

// The order of n branches with the fewest nodes in all: dynamic programming over the set of
// branches already placed (a branch's cost depends only on that set). Ties: lower indices first.
std::vector<std::size_t> order_exact(BranchCosts& costs, std::size_t n) {
  const std::size_t full = (std::size_t{1} << n) - 1;
  constexpr std::size_t kInf = static_cast<std::size_t>(-1);
  std::vector<std::size_t> best(full + 1, kInf);
  std::vector<std::size_t> last(full + 1, 0);
  best[0] = 0;
  for (std::size_t mask = 0; mask < full; ++mask) {
    if (best[mask] == kInf) {
      continue;
    }
    const std::vector<bool> placed = flags(mask, n);
    for (std::size_t i = 0; i < n; ++i) {
      if (placed[i]) {
        continue;
      }
      const std::size_t next = mask | std::size_t{1} << i;
      const std::size_t v = best[mask] + costs.get(i, placed).nodes;
      if (v < best[next]) {
        best[next] = v;
        last[next] = i;
      }
    }
  }
  std::vector<std::size_t> order;
  for (std::size_t mask = full; mask != 0; mask &= ~(std::size_t{1} << last[mask])) {
    order.push_back(last[mask]);
  }
  std::reverse(order.begin(), order.end());
  return order;
}

// Greedy: next the branch that is smallest given those already placed. Ties: lower index.
std::vector<std::size_t> order_greedy(BranchCosts& costs, std::size_t n) {
  std::vector<std::size_t> order;
  std::vector<bool> placed(n, false);
  while (order.size() < n) {
    std::size_t best = n;
    for (std::size_t i = 0; i < n; ++i) {
      if (placed[i]) {
        continue;
      }
      if (best == n || costs.get(i, placed).nodes < costs.get(best, placed).nodes) {
        best = i;
      }
    }
    order.push_back(best);
    placed[best] = true;
  }
  return order;
}

std::string describe_state(const CubeSpace& space, const double* x) {
  std::ostringstream s;
  s << '{';
  for (std::size_t v = 0; v < space.vars(); ++v) {
    const std::size_t f = space.var_feature(v);
    s << (v ? ", " : "") << space.features()[f] << '=' << x[f];
  }
  s << '}';
  return s.str();
}

// Calls check(x, where) on every row of d, then on every cell of the grid (or on random cells).
template <class Check>
Verification for_each_point(const CubeSpace& space, const Dataset& d, const BtBuildOptions& options,
                            Check check) {
  Verification v;
  for (std::size_t i = 0; i < d.size(); ++i) {
    check(d.rows[i].data(), "row " + std::to_string(i));
    ++v.rows;
  }
  std::vector<double> x(space.features().size(), 0.0);
  std::vector<std::size_t> cell(space.vars(), 0);
  auto place = [&] {
    for (std::size_t k = 0; k < space.vars(); ++k) {
      x[space.var_feature(k)] = space.representative(k, cell[k]);
    }
  };
  v.exhaustive = space.literal_count() <= options.exhaustive_literals;
  if (v.exhaustive) {
    for (;;) {
      place();
      check(x.data(), "grid cell");
      ++v.points;
      std::size_t k = 0;
      while (k < cell.size() && ++cell[k] == space.cells(k)) {
        cell[k++] = 0;
      }
      if (k == cell.size()) {
        break;
      }
    }
  } else {
    std::mt19937_64 rng(options.verify_seed);
    for (std::size_t s = 0; s < options.verify_samples; ++s) {
      for (std::size_t k = 0; k < space.vars(); ++k) {
        cell[k] = rng() % space.cells(k);
      }
      place();
      check(x.data(), "sampled cell");
      ++v.points;
    }
  }
  return v;
}

}  // namespace

BtNode condition_node(const CubeSpace& space, const Literal& l) {
  BtNode n;
  n.kind = BtKind::Condition;
  n.feature = space.features()[l.feature];
  n.threshold = l.threshold;
  n.op = l.op;
  if (space.binary(l.feature) && l.threshold == 0.5 && l.op == CompareOp::Greater) {
    n.op = CompareOp::IsTrue;
  }
  return n;
}

std::vector<BtNode> condition_nodes(const CubeSpace& space, const std::vector<Term>& terms) {
  if (terms.empty()) {
    throw std::logic_error("condition_nodes: an empty OR is never true");
  }
  return conj(space, sorted_terms(terms));
}

Verification verify_equations(const std::vector<Sop>& minimized, const DecisionTree& dt,
                              const Dataset& d, const CubeSpace& space,
                              const BtBuildOptions& options) {
  return for_each_point(space, d, options, [&](const double* x, const std::string& where) {
    const std::size_t cls = dt.predict_index(x);
    for (std::size_t c = 0; c < minimized.size(); ++c) {
      if (minimized[c].holds(x) != (c == cls)) {
        throw std::logic_error("minimised equation of '" + minimized[c].label + "' (" +
                               space.to_string(minimized[c]) + ") disagrees with the decision " +
                               "tree at " + where + " " + describe_state(space, x) +
                               ", where the tree predicts '" + dt.classes[cls] + "'");
      }
    }
  });
}

Verification verify_bt(const BtNode& tree, const DecisionTree& dt, const Dataset& d,
                       const CubeSpace& space, const BtBuildOptions& options) {
  const BtEvaluator eval(tree, space.features());
  return for_each_point(space, d, options, [&](const double* x, const std::string& where) {
    const std::string got = eval.label(x, d.goal_label);
    const std::string& want = dt.predict(x);
    if (got != want) {
      throw std::logic_error("behaviour tree selects '" + got + "' at " + where + " " +
                             describe_state(space, x) + ", where the decision tree predicts '" +
                             want + "'");
    }
  });
}

namespace {

// Each class's equation minimised on its own, with the other classes' regions as its off-set,
// into out.minimized and out.stats. Returns each class's region (the cubes of its tree paths).
std::vector<std::vector<Cube>> minimize_classes(const DecisionTree& dt,
                                                const BtBuildOptions& options, BuiltBt& out) {
  const CubeSpace& space = out.space;
  const std::size_t k = dt.classes.size();
  std::vector<std::vector<Cube>> on(k);
  for (std::size_t c = 0; c < k; ++c) {
    on[c] = cubes_of(space, out.equations[c].terms);
  }
  out.stats.resize(k);
  for (std::size_t c = 0; c < k; ++c) {
    out.minimized.push_back(out.equations[c]);
    out.minimized[c].terms.clear();
    std::vector<Cube> off;
    for (std::size_t o = 0; o < k; ++o) {
      if (o != c) {
        off.insert(off.end(), on[o].begin(), on[o].end());
      }
    }
    for (const Cube& cube : minimize(space, on[c], {}, options.minimize, &out.stats[c], &off)) {
      out.minimized[c].terms.push_back(space.term(cube));
    }
  }
  return on;
}

// Latest row of each class: later in a demonstration = nearer its goal = higher priority.
std::vector<std::size_t> last_rows(const DecisionTree& dt, const Dataset& d) {
  std::vector<std::size_t> last_row(dt.classes.size(), 0);
  for (std::size_t i = 0; i < d.size(); ++i) {
    const auto it = std::lower_bound(dt.classes.begin(), dt.classes.end(), d.labels[i]);
    if (it != dt.classes.end() && *it == d.labels[i]) {
      last_row[static_cast<std::size_t>(it - dt.classes.begin())] = i;
    }
  }
  return last_row;
}

// The goal's branch comes first: appended to `kids` and out.branches, its region to `dc` (a
// don't-care for every action branch after it). Returns the action classes the tree predicts
// anywhere, in class order.
std::vector<std::size_t> add_goal_branch(const DecisionTree& dt, const Dataset& d,
                                         const std::vector<std::vector<Cube>>& on, BuiltBt& out,
                                         std::vector<BtNode>& kids, std::vector<Cube>& dc) {
  std::vector<std::size_t> pending;
  for (std::size_t c = 0; c < on.size(); ++c) {
    if (on[c].empty()) {
      continue;
    }
    if (dt.classes[c] == d.goal_label) {
      std::vector<BtNode> goal = condition_nodes(out.space, out.minimized[c].terms);
      if (goal.empty()) {
        throw std::runtime_error("the decision tree predicts the goal label '" + d.goal_label +
                                 "' in every state: there is no action to take");
      }
      kids.push_back(as_node(std::move(goal)));
      out.branches.push_back(out.minimized[c]);
      dc.insert(dc.end(), on[c].begin(), on[c].end());
    } else {
      pending.push_back(c);
    }
  }
  return pending;
}

// The order of the n action branches: the smallest tree over all orders for a few classes,
// greedy for more, and beyond greedy_order_max_classes the preferred order as it is.
std::vector<std::size_t> branch_order(BranchCosts& costs, std::size_t n,
                                      const BtBuildOptions& options) {
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < order.size(); ++i) {
    order[i] = i;  // the preferred order, kept beyond greedy_order_max_classes
  }
  if (n <= options.exact_order_max_classes) {
    order = order_exact(costs, n);
  } else if (n <= options.greedy_order_max_classes) {
    order = order_greedy(costs, n);
  }
  return order;
}

}  // namespace

BuiltBt build_bt(const DecisionTree& dt, const Dataset& d, const BtBuildOptions& options) {
  BuiltBt out;
  out.space = CubeSpace::of_tree(dt, d);
  const CubeSpace& space = out.space;
  out.equations = tree_to_sop(dt);
  const std::vector<std::vector<Cube>> on = minimize_classes(dt, options, out);
  verify_equations(out.minimized, dt, d, space, options);
  const std::vector<std::size_t> last_row = last_rows(dt, d);

  std::vector<BtNode> kids;
  std::vector<Cube> dc;
  std::vector<std::size_t> pending = add_goal_branch(dt, d, on, out, kids, dc);
  const std::size_t first_action = kids.size();

  // Preferred order for ties: later in the demonstrations first, then class order.
  std::stable_sort(pending.begin(), pending.end(),
                   [&](std::size_t a, std::size_t b) { return last_row[a] > last_row[b]; });
  BranchCosts costs(space, on, dc, pending, dt.classes, options.minimize);
  const std::vector<std::size_t> order = branch_order(costs, pending.size(), options);
  std::vector<bool> placed(pending.size(), false);
  for (std::size_t i : order) {
    const Candidate& b = costs.get(i, placed);
    kids.push_back(branch_node(space, b.condition));
    out.branches.push_back(b.condition);
    placed[i] = true;
  }
  if (options.factor_branches) {
    factor_branches(kids, first_action);
  }
  out.tree = composite(BtKind::ReactiveFallback, std::move(kids));
  out.verification = verify_bt(out.tree, dt, d, space, options);
  return out;
}

}  // namespace btdmp::learn
