// Tree paths -> SOP equations, and the cell/box view of products used by the minimiser.
#include "btdmp/learn/sop.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace btdmp::learn {
namespace {

void collect_paths(const DecisionTree& t, std::size_t node, Term& path, std::vector<Sop>& out) {
  const CartNode& n = t.nodes[node];
  if (n.is_leaf()) {
    out[t.majority(node)].terms.push_back(path);
    return;
  }
  const auto f = static_cast<std::size_t>(n.feature);
  path.push_back({f, CompareOp::LessEq, n.threshold});
  collect_paths(t, static_cast<std::size_t>(n.left), path, out);
  path.back().op = CompareOp::Greater;
  collect_paths(t, static_cast<std::size_t>(n.right), path, out);
  path.pop_back();
}

std::string format_number(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

}  // namespace

bool Sop::holds(const double* x) const {
  return std::any_of(terms.begin(), terms.end(), [x](const Term& t) {
    return std::all_of(t.begin(), t.end(), [x](const Literal& l) { return l.holds(x); });
  });
}

std::size_t Sop::literal_count() const {
  std::size_t n = 0;
  for (const auto& t : terms) {
    n += t.size();
  }
  return n;
}

std::vector<Sop> tree_to_sop(const DecisionTree& tree) {
  std::vector<Sop> out(tree.classes.size());
  for (std::size_t k = 0; k < out.size(); ++k) {
    out[k].label = tree.classes[k];
  }
  if (tree.nodes.empty()) {
    return out;
  }
  Term path;
  collect_paths(tree, 0, path, out);
  return out;
}

CubeSpace::CubeSpace(std::vector<std::string> features, std::vector<std::vector<double>> thresholds,
                     std::vector<bool> binary)
    : features_(std::move(features)), binary_(std::move(binary)) {
  if (thresholds.size() != features_.size() || binary_.size() != features_.size()) {
    throw std::invalid_argument("CubeSpace: one threshold list and binary flag per feature");
  }
  feature_var_.assign(features_.size(), -1);
  for (std::size_t f = 0; f < features_.size(); ++f) {
    auto& t = thresholds[f];
    std::sort(t.begin(), t.end());
    t.erase(std::unique(t.begin(), t.end()), t.end());
    if (t.empty()) {
      continue;
    }
    if (t.size() >= 0xFFFF) {
      throw std::invalid_argument("CubeSpace: too many thresholds");
    }
    feature_var_[f] = static_cast<int>(var_feature_.size());
    var_feature_.push_back(f);
    cuts_.push_back(std::move(t));
  }
}

CubeSpace CubeSpace::of_tree(const DecisionTree& tree, const Dataset& d) {
  std::vector<std::vector<double>> thresholds(tree.features.size());
  for (const auto& n : tree.nodes) {
    if (!n.is_leaf()) {
      thresholds[static_cast<std::size_t>(n.feature)].push_back(n.threshold);
    }
  }
  std::vector<bool> binary(tree.features.size(), false);
  for (std::size_t f = 0; f < binary.size() && f < d.features.size(); ++f) {
    binary[f] = is_binary_feature(d, f);
  }
  return {tree.features, std::move(thresholds), std::move(binary)};
}

std::size_t CubeSpace::literal_count() const {
  std::size_t n = 0;
  for (const auto& c : cuts_) {
    n += c.size();
  }
  return n;
}

Cube CubeSpace::universe() const {
  Cube c;
  c.r.resize(vars());
  for (std::size_t v = 0; v < vars(); ++v) {
    c.r[v] = {0, static_cast<std::uint16_t>(cuts_[v].size())};
  }
  return c;
}

std::optional<Cube> CubeSpace::cube(const Term& term) const {
  Cube c = universe();
  for (const Literal& l : term) {
    if (l.feature >= features_.size() || feature_var_[l.feature] < 0) {
      throw std::invalid_argument("CubeSpace: literal on a feature without thresholds");
    }
    const auto v = static_cast<std::size_t>(feature_var_[l.feature]);
    const auto& cuts = cuts_[v];
    const auto it = std::lower_bound(cuts.begin(), cuts.end(), l.threshold);
    if (it == cuts.end() || *it != l.threshold) {
      throw std::invalid_argument("CubeSpace: threshold " + format_number(l.threshold) + " on '" +
                                  features_[l.feature] + "' is not a cut");
    }
    const auto j = static_cast<std::uint16_t>(it - cuts.begin());
    if (l.op == CompareOp::LessEq) {
      c.r[v].hi = std::min(c.r[v].hi, j);
    } else {
      c.r[v].lo = std::max(c.r[v].lo, static_cast<std::uint16_t>(j + 1));
    }
    if (c.r[v].lo > c.r[v].hi) {
      return std::nullopt;
    }
  }
  return c;
}

Term CubeSpace::term(const Cube& c) const {
  Term t;
  for (std::size_t v = 0; v < vars(); ++v) {
    const std::size_t f = var_feature_[v];
    if (c.r[v].lo > 0) {
      t.push_back({f, CompareOp::Greater, cuts_[v][c.r[v].lo - 1]});
    }
    if (c.r[v].hi < cuts_[v].size()) {
      t.push_back({f, CompareOp::LessEq, cuts_[v][c.r[v].hi]});
    }
  }
  return t;
}

std::size_t CubeSpace::literals(const Cube& c) const {
  std::size_t n = 0;
  for (std::size_t v = 0; v < vars(); ++v) {
    n += (c.r[v].lo > 0 ? 1 : 0) + (c.r[v].hi < cuts_[v].size() ? 1 : 0);
  }
  return n;
}

double CubeSpace::volume(const Cube& c) const {
  double n = 1.0;
  for (const auto& r : c.r) {
    n *= static_cast<double>(r.hi - r.lo + 1);
  }
  return n;
}

std::uint16_t CubeSpace::cell_of(std::size_t v, double x) const {
  const auto& cuts = cuts_[v];
  return static_cast<std::uint16_t>(std::lower_bound(cuts.begin(), cuts.end(), x) - cuts.begin());
}

double CubeSpace::representative(std::size_t v, std::size_t cell) const {
  const auto& t = cuts_[v];
  if (binary_[var_feature_[v]] && t.size() == 1 && t[0] == 0.5) {
    return cell == 0 ? 0.0 : 1.0;
  }
  if (cell == 0) {
    return t.front() - 1.0;
  }
  if (cell >= t.size()) {
    return t.back() + 1.0;
  }
  const double m = t[cell - 1] + (t[cell] - t[cell - 1]) / 2.0;
  return m > t[cell - 1] ? m : t[cell];
}

bool CubeSpace::contains_point(const Cube& c, const double* x) const {
  for (std::size_t v = 0; v < vars(); ++v) {
    const auto cell = cell_of(v, x[var_feature_[v]]);
    if (cell < c.r[v].lo || cell > c.r[v].hi) {
      return false;
    }
  }
  return true;
}

std::string CubeSpace::to_string(const Literal& l) const {
  const std::string& name = features_[l.feature];
  if (binary_[l.feature] && l.threshold == 0.5) {
    return l.op == CompareOp::LessEq ? "!" + name : name;
  }
  return name + (l.op == CompareOp::LessEq ? " <= " : " > ") + format_number(l.threshold);
}

std::string CubeSpace::to_string(const Term& t) const {
  if (t.empty()) {
    return "true";
  }
  std::string s;
  for (const auto& l : t) {
    s += (s.empty() ? "" : " & ") + to_string(l);
  }
  return s;
}

std::string CubeSpace::to_string(const Sop& sop) const {
  if (sop.terms.empty()) {
    return "false";
  }
  std::string s;
  for (const auto& t : sop.terms) {
    const std::string p = to_string(t);
    s += (s.empty() ? "" : " | ") + (sop.terms.size() > 1 && t.size() > 1 ? "(" + p + ")" : p);
  }
  return s;
}

bool intersects(const Cube& a, const Cube& b) {
  for (std::size_t v = 0; v < a.r.size(); ++v) {
    if (a.r[v].hi < b.r[v].lo || b.r[v].hi < a.r[v].lo) {
      return false;
    }
  }
  return true;
}

Cube intersection(const Cube& a, const Cube& b) {
  Cube c = a;
  for (std::size_t v = 0; v < a.r.size(); ++v) {
    c.r[v].lo = std::max(a.r[v].lo, b.r[v].lo);
    c.r[v].hi = std::min(a.r[v].hi, b.r[v].hi);
  }
  return c;
}

bool contains(const Cube& outer, const Cube& inner) {
  for (std::size_t v = 0; v < outer.r.size(); ++v) {
    if (inner.r[v].lo < outer.r[v].lo || inner.r[v].hi > outer.r[v].hi) {
      return false;
    }
  }
  return true;
}

std::vector<Cube> sharp(const Cube& a, const Cube& b) {
  if (!intersects(a, b)) {
    return {a};
  }
  std::vector<Cube> out;
  Cube cur = a;
  for (std::size_t v = 0; v < a.r.size(); ++v) {
    if (cur.r[v].lo < b.r[v].lo) {
      Cube piece = cur;
      piece.r[v].hi = static_cast<std::uint16_t>(b.r[v].lo - 1);
      out.push_back(piece);
      cur.r[v].lo = b.r[v].lo;
    }
    if (cur.r[v].hi > b.r[v].hi) {
      Cube piece = cur;
      piece.r[v].lo = static_cast<std::uint16_t>(b.r[v].hi + 1);
      out.push_back(piece);
      cur.r[v].hi = b.r[v].hi;
    }
  }
  return out;
}

}  // namespace btdmp::learn
