// The labelled dataset D the behaviour tree is learned from: one row per observed state (feature
// values) with the class to act on there (an action id of model.json, or the goal label for a
// terminal state). See docs/bt-learning.md.
#pragma once

#include <cstddef>
#include <iosfwd>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace btdmp::learn {

// Rows labelled with the goal label are terminal states: the demonstration ended there, nothing
// more to do. The learner turns them into the goal check, the root's first child, which returns
// Success.
inline constexpr const char* kDefaultGoalLabel = "GOAL";

// At most this many features: cubes and the verifier index features in 64-bit masks, and a
// policy over more engineered conditions than that is not one a person reads.
inline constexpr std::size_t kMaxFeatures = 64;

// Thrown for every malformed dataset: the message names the file, line, column or feature.
class DatasetError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Dataset {
  std::vector<std::string> features;      // feature names, one per column of `rows`
  std::vector<std::vector<double>> rows;  // rows[i][f]; binary features are 0/1
  std::vector<std::string> labels;        // labels[i]: the class of row i
  std::string goal_label = kDefaultGoalLabel;

  std::size_t size() const { return rows.size(); }
  bool empty() const { return rows.empty(); }
  void add_row(std::vector<double> values, std::string label);
  // Index of a feature by name; throws DatasetError naming it when absent.
  std::size_t feature_index(const std::string& name) const;
};

// A binary feature takes only the values 0 and 1 in D; every other feature is numeric.
bool is_binary_feature(const Dataset& d, std::size_t feature);

// The distinct labels of D, sorted (the CART class order).
std::vector<std::string> class_labels(const Dataset& d);

// Throws DatasetError when D cannot be learned from: no rows, rows of the wrong width, a
// non-finite value, an empty label, duplicate or empty feature names, more than kMaxFeatures
// features, or no row labelled with an action (only goal states). A single action class is fine.
void validate(const Dataset& d);

// Rows with identical feature values but different labels. The learner keeps them and the tree
// resolves each group by majority (ties: the first label in class order); this lists them.
struct Conflict {
  std::vector<std::size_t> rows;              // row indices of the group, ascending
  std::map<std::string, std::size_t> counts;  // label -> rows with it
  std::string resolved;                       // the majority label
};
std::vector<Conflict> find_conflicts(const Dataset& d);

// How a CSV becomes a Dataset.
struct CsvOptions {
  std::string label;                  // the label column (required)
  std::vector<std::string> features;  // feature columns; empty = every column but the label
  std::string goal_label = kDefaultGoalLabel;
};

// Reads a CSV with a header row. Feature columns holding only numbers are taken as they are;
// a column with any non-numeric value is categorical and becomes one binary feature per value,
// named "column=value" (values sorted). Blank lines are skipped; fields may be double-quoted.
Dataset read_dataset_csv(std::istream& in, const CsvOptions& options,
                         const std::string& source = "<stream>");
Dataset load_dataset_csv(const std::string& path, const CsvOptions& options);

// Writes D as CSV (features then the label column `label`); read_dataset_csv reads it back.
void write_dataset_csv(std::ostream& out, const Dataset& d, const std::string& label = "label");

}  // namespace btdmp::learn
