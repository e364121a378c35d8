// Decision tree -> boolean equations: one sum of products (SOP) per class. A literal is a
// threshold predicate `x <= t` or `x > t` (on a binary feature, t = 0.5: `!x` or `x`).
//
// For minimisation the feature space is cut into cells by the tree's thresholds: a feature with
// thresholds t_1 < ... < t_k has the cells (-inf, t_1], (t_1, t_2], ..., (t_k, inf), indices 0..k.
// A product of literals is then a box of cells, a Cube: per feature a contiguous cell range.
// Contradictory literals (x <= 1 and x > 3) give an empty box - a product that no state
// satisfies, dropped as a don't-care; implied ones (x <= 1 and x <= 3) collapse into one bound.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "btdmp/learn/bt_tree.hpp"
#include "btdmp/learn/cart.hpp"

namespace btdmp::learn {

struct Literal {
  std::size_t feature = 0;
  CompareOp op = CompareOp::Greater;  // LessEq or Greater
  double threshold = 0.5;

  bool holds(const double* x) const {
    return op == CompareOp::LessEq ? x[feature] <= threshold : x[feature] > threshold;
  }
  bool operator==(const Literal&) const = default;
};

using Term = std::vector<Literal>;  // a product: AND of literals; empty = true

struct Sop {
  std::string label;        // the class this equation selects
  std::vector<Term> terms;  // OR of products; empty = false

  bool holds(const double* x) const;
  std::size_t literal_count() const;
};

// One SOP per class of the tree, in DecisionTree::classes order, straight from the paths: left
// branch = `x <= t`, right branch = `x > t`, a path = AND, the paths to one class's leaves = OR.
// Paths are kept as the tree has them (not simplified). A class without a leaf has no terms.
std::vector<Sop> tree_to_sop(const DecisionTree& tree);

struct CellRange {
  std::uint16_t lo = 0;
  std::uint16_t hi = 0;  // inclusive
  bool operator==(const CellRange&) const = default;
  bool operator<(const CellRange& o) const { return lo != o.lo ? lo < o.lo : hi < o.hi; }
};

// A box of cells: one range per variable of its CubeSpace.
struct Cube {
  std::vector<CellRange> r;
  bool operator==(const Cube&) const = default;
  bool operator<(const Cube& o) const { return r < o.r; }  // lexicographic, for a fixed order
};

class CubeSpace {
 public:
  CubeSpace() = default;  // the empty space (no variables)
  // thresholds[f]: the split thresholds on feature f (any order, duplicates ignored); features
  // without a threshold take no part. binary[f]: print literals on f as `f` / `!f`.
  CubeSpace(std::vector<std::string> features, std::vector<std::vector<double>> thresholds,
            std::vector<bool> binary);
  // The space of a tree's thresholds; binary flags from the dataset.
  static CubeSpace of_tree(const DecisionTree& tree, const Dataset& d);

  std::size_t vars() const { return var_feature_.size(); }
  std::size_t var_feature(std::size_t v) const { return var_feature_[v]; }
  std::size_t cells(std::size_t v) const { return cuts_[v].size() + 1; }
  const std::vector<double>& cuts(std::size_t v) const { return cuts_[v]; }
  // Sum of thresholds over variables: the number of distinct literals x > t.
  std::size_t literal_count() const;
  const std::vector<std::string>& features() const { return features_; }
  bool binary(std::size_t feature) const { return binary_[feature]; }

  Cube universe() const;
  // The box of a product; nullopt when contradictory. Throws when a literal's threshold is not
  // one of the space's cuts or its feature takes no part.
  std::optional<Cube> cube(const Term& term) const;
  // The shortest product for a box: per variable at most a lower and an upper bound.
  Term term(const Cube& c) const;
  std::size_t literals(const Cube& c) const;
  // Number of cells in the box.
  double volume(const Cube& c) const;
  // Cell of a feature value on variable v, and a value inside a cell (binary: 0 / 1).
  std::uint16_t cell_of(std::size_t v, double x) const;
  double representative(std::size_t v, std::size_t cell) const;
  bool contains_point(const Cube& c, const double* x) const;

  std::string to_string(const Literal& l) const;
  std::string to_string(const Term& t) const;  // "S0 & !S1 & x <= 1.5", "true" when empty
  std::string to_string(const Sop& s) const;   // "a & b | c", "false" when empty

 private:
  std::vector<std::string> features_;
  std::vector<bool> binary_;
  std::vector<std::size_t> var_feature_;   // variable -> feature
  std::vector<int> feature_var_;           // feature -> variable or -1
  std::vector<std::vector<double>> cuts_;  // per variable, sorted unique thresholds
};

// Cube algebra (all cubes of one space).
bool intersects(const Cube& a, const Cube& b);
Cube intersection(const Cube& a, const Cube& b);  // caller checks intersects()
bool contains(const Cube& outer, const Cube& inner);
// a minus b as disjoint cubes.
std::vector<Cube> sharp(const Cube& a, const Cube& b);

}  // namespace btdmp::learn
