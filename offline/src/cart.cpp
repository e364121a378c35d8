// CART growth and minimal cost-complexity pruning.
#include "btdmp/learn/cart.hpp"

#include <algorithm>
#include <limits>
#include <numeric>

namespace btdmp::learn {
namespace {

// Relative slack when comparing impurities and alphas, so that ties computed along different
// arithmetic paths stay ties and the deterministic order decides.
constexpr double kTieEps = 1e-12;

struct Split {
  int feature = -1;
  double threshold = 0.0;
  double score = std::numeric_limits<double>::infinity();  // n_l * gini_l + n_r * gini_r
};

class Grower {
 public:
  Grower(const Dataset& d, const CartOptions& options) : d_(d), options_(options) {
    tree_.features = d.features;
    tree_.classes = class_labels(d);
    y_.reserve(d.size());
    for (const auto& label : d.labels) {
      const auto it = std::lower_bound(tree_.classes.begin(), tree_.classes.end(), label);
      y_.push_back(static_cast<std::size_t>(it - tree_.classes.begin()));
    }
  }

  DecisionTree run() {
    std::vector<std::size_t> rows(d_.size());
    std::iota(rows.begin(), rows.end(), std::size_t{0});
    grow(rows, 0);
    return std::move(tree_);
  }

 private:
  std::vector<std::size_t> count(const std::vector<std::size_t>& rows) const {
    std::vector<std::size_t> c(tree_.classes.size(), 0);
    for (std::size_t r : rows) {
      ++c[y_[r]];
    }
    return c;
  }

  bool may_split(const CartNode& n) const {
    if (n.impurity <= 0.0) {
      return false;
    }
    if (options_.max_depth != 0 && n.depth >= options_.max_depth) {
      return false;
    }
    const std::size_t min_leaf = std::max<std::size_t>(options_.min_samples_leaf, 1);
    return n.samples >= std::max<std::size_t>(options_.min_samples_split, 2) &&
           n.samples >= 2 * min_leaf;
  }

  // Best split of `rows`: scans every feature's sorted values; thresholds at midpoints.
  Split best_split(const std::vector<std::size_t>& rows, const std::vector<std::size_t>& counts) {
    const std::size_t n = rows.size();
    const std::size_t min_leaf = std::max<std::size_t>(options_.min_samples_leaf, 1);
    Split best;
    std::vector<std::size_t> order = rows;
    std::vector<std::size_t> left(counts.size());
    for (std::size_t f = 0; f < d_.features.size(); ++f) {
      std::stable_sort(order.begin(), order.end(),
                       [&](std::size_t a, std::size_t b) { return d_.rows[a][f] < d_.rows[b][f]; });
      std::fill(left.begin(), left.end(), 0);
      for (std::size_t i = 0; i + 1 < n; ++i) {
        ++left[y_[order[i]]];
        const double lo = d_.rows[order[i]][f];
        const double hi = d_.rows[order[i + 1]][f];
        if (!(lo < hi)) {
          continue;
        }
        const std::size_t nl = i + 1;
        const std::size_t nr = n - nl;
        if (nl < min_leaf || nr < min_leaf) {
          continue;
        }
        double sl = 0.0;
        double sr = 0.0;
        for (std::size_t k = 0; k < counts.size(); ++k) {
          const double l = static_cast<double>(left[k]);
          const double r = static_cast<double>(counts[k] - left[k]);
          sl += l * l;
          sr += r * r;
        }
        // n_l * gini_l = n_l - sum_k l_k^2 / n_l
        const double score = static_cast<double>(nl) - sl / static_cast<double>(nl) +
                             static_cast<double>(nr) - sr / static_cast<double>(nr);
        if (score < best.score - kTieEps * static_cast<double>(n)) {
          best.feature = static_cast<int>(f);
          double t = lo + (hi - lo) / 2.0;
          if (!(t < hi)) {
            t = lo;  // adjacent doubles: keep `x <= t` sending lo left, hi right
          }
          best.threshold = t;
          best.score = score;
        }
      }
    }
    return best;
  }

  int grow(const std::vector<std::size_t>& rows, std::size_t depth) {
    CartNode node;
    node.counts = count(rows);
    node.samples = rows.size();
    node.impurity = gini(node.counts);
    node.depth = depth;
    const int id = static_cast<int>(tree_.nodes.size());
    tree_.nodes.push_back(node);
    if (!may_split(node)) {
      return id;
    }
    const Split s = best_split(rows, node.counts);
    if (s.feature < 0) {
      return id;  // every row at this node has the same features
    }

    std::vector<std::size_t> l;
    std::vector<std::size_t> r;
    for (std::size_t row : rows) {
      (d_.rows[row][static_cast<std::size_t>(s.feature)] <= s.threshold ? l : r).push_back(row);
    }
    const int left = grow(l, depth + 1);
    const int right = grow(r, depth + 1);
    CartNode& n = tree_.nodes[static_cast<std::size_t>(id)];
    n.feature = s.feature;
    n.threshold = s.threshold;
    n.left = left;
    n.right = right;
    return id;
  }

  const Dataset& d_;
  CartOptions options_;
  std::vector<std::size_t> y_;
  DecisionTree tree_;
};

// Copies the part of `src` reachable from `node`, turning collapsed nodes into leaves, in
// pre-order so the copy is numbered like a freshly grown tree.
int copy_pruned(const DecisionTree& src, const std::vector<bool>& collapsed, std::size_t node,
                DecisionTree& dst) {
  const int id = static_cast<int>(dst.nodes.size());
  dst.nodes.push_back(src.nodes[node]);
  const CartNode& s = src.nodes[node];
  if (s.is_leaf() || collapsed[node]) {
    CartNode& d = dst.nodes.back();
    d.feature = -1;
    d.left = d.right = -1;
    return id;
  }
  const int l = copy_pruned(src, collapsed, static_cast<std::size_t>(s.left), dst);
  const int r = copy_pruned(src, collapsed, static_cast<std::size_t>(s.right), dst);
  dst.nodes[static_cast<std::size_t>(id)].left = l;
  dst.nodes[static_cast<std::size_t>(id)].right = r;
  return id;
}

DecisionTree materialise(const DecisionTree& src, const std::vector<bool>& collapsed) {
  DecisionTree t;
  t.features = src.features;
  t.classes = src.classes;
  if (!src.nodes.empty()) {
    copy_pruned(src, collapsed, 0, t);
  }
  return t;
}

struct BranchCost {
  double r_branch = 0.0;  // weighted impurity of the leaves of the current subtree below t
  std::size_t leaves = 0;
};

// Fills r_branch / leaves for every node of the current subtree; returns the root's.
BranchCost branch_costs(const DecisionTree& t, const std::vector<double>& r_node,
                        const std::vector<bool>& collapsed, std::size_t node,
                        std::vector<BranchCost>& out) {
  const CartNode& n = t.nodes[node];
  BranchCost c;
  if (n.is_leaf() || collapsed[node]) {
    c = {r_node[node], 1};
  } else {
    const BranchCost l = branch_costs(t, r_node, collapsed, static_cast<std::size_t>(n.left), out);
    const BranchCost r = branch_costs(t, r_node, collapsed, static_cast<std::size_t>(n.right), out);
    c = {l.r_branch + r.r_branch, l.leaves + r.leaves};
  }
  out[node] = c;
  return c;
}

}  // namespace

double gini(const std::vector<std::size_t>& counts) {
  std::size_t n = 0;
  for (std::size_t c : counts) {
    n += c;
  }
  if (n == 0) {
    return 0.0;
  }
  double s = 0.0;
  for (std::size_t c : counts) {
    const double p = static_cast<double>(c) / static_cast<double>(n);
    s += p * p;
  }
  return std::max(0.0, 1.0 - s);
}

std::size_t DecisionTree::majority(std::size_t node) const {
  const auto& c = nodes[node].counts;
  return static_cast<std::size_t>(std::max_element(c.begin(), c.end()) - c.begin());
}

std::size_t DecisionTree::leaf_of(const double* x) const {
  std::size_t i = 0;
  while (!nodes[i].is_leaf()) {
    const CartNode& n = nodes[i];
    i = static_cast<std::size_t>(x[n.feature] <= n.threshold ? n.left : n.right);
  }
  return i;
}

std::size_t DecisionTree::leaf_count() const {
  return static_cast<std::size_t>(
      std::count_if(nodes.begin(), nodes.end(), [](const CartNode& n) { return n.is_leaf(); }));
}

std::size_t DecisionTree::depth() const {
  std::size_t d = 0;
  for (const auto& n : nodes) {
    d = std::max(d, n.depth);
  }
  return nodes.empty() ? 0 : d - nodes[0].depth;
}

DecisionTree fit_cart(const Dataset& d, const CartOptions& options) {
  validate(d);
  return Grower(d, options).run();
}

std::vector<PruningLevel> cost_complexity_path(const DecisionTree& tree) {
  std::vector<PruningLevel> path;
  if (tree.nodes.empty()) {
    return path;
  }
  const double total = static_cast<double>(tree.total_samples());
  std::vector<double> r_node(tree.nodes.size());
  for (std::size_t i = 0; i < tree.nodes.size(); ++i) {
    r_node[i] = tree.nodes[i].impurity * static_cast<double>(tree.nodes[i].samples) / total;
  }
  std::vector<bool> collapsed(tree.nodes.size(), false);
  std::vector<BranchCost> cost(tree.nodes.size());
  // in_tree[i]: node i is still part of the current subtree (not below a collapsed node).
  std::vector<bool> in_tree(tree.nodes.size(), true);

  BranchCost root = branch_costs(tree, r_node, collapsed, 0, cost);
  path.push_back({0.0, root.r_branch, tree});
  while (!tree.nodes[0].is_leaf() && !collapsed[0]) {
    std::size_t weakest = 0;
    double alpha = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < tree.nodes.size(); ++i) {
      if (!in_tree[i] || tree.nodes[i].is_leaf() || collapsed[i]) {
        continue;
      }
      const double a = (r_node[i] - cost[i].r_branch) / static_cast<double>(cost[i].leaves - 1);
      if (a < alpha - kTieEps) {
        alpha = a;
        weakest = i;
      }
    }
    collapsed[weakest] = true;
    // Everything below the collapsed node leaves the subtree.
    std::vector<std::size_t> stack{weakest};
    while (!stack.empty()) {
      const std::size_t i = stack.back();
      stack.pop_back();
      if (tree.nodes[i].is_leaf()) {
        continue;
      }
      for (int c : {tree.nodes[i].left, tree.nodes[i].right}) {
        in_tree[static_cast<std::size_t>(c)] = false;
        stack.push_back(static_cast<std::size_t>(c));
      }
    }
    root = branch_costs(tree, r_node, collapsed, 0, cost);
    path.push_back({std::max(alpha, 0.0), root.r_branch, materialise(tree, collapsed)});
  }
  return path;
}

DecisionTree prune_tree(const DecisionTree& tree, double alpha) {
  auto path = cost_complexity_path(tree);
  std::size_t k = 0;
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (path[i].alpha <= alpha) {
      k = i;
    }
  }
  return std::move(path[k].tree);
}

}  // namespace btdmp::learn
