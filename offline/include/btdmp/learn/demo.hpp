// Demonstrations: reading and validating demo CSV files, and splitting a demo into trajectories
// wherever a condition column changes (paper Sec. 3.2). The accepted format and every check are
// documented in docs/learning.md ("Demonstration files").
#pragma once

#include <cstddef>
#include <istream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace btdmp::learn {

// A bad demonstration. what() reads "FILE:LINE:COLUMN: message"; line and column are 1-based,
// column is the CSV field number (0 when the error concerns a whole line or the whole file).
class DemoError : public std::runtime_error {
 public:
  DemoError(const std::string& file, std::size_t line, std::size_t column,
            const std::string& message);
  const std::string& file() const { return file_; }
  std::size_t line() const { return line_; }
  std::size_t column() const { return column_; }
  const std::string& message() const { return message_; }

 private:
  std::string file_;
  std::size_t line_;
  std::size_t column_;
  std::string message_;
};

// A sampled motion: pos_dims position dimensions (metres) and, when has_orientation, a unit
// quaternion (w, x, y, z) kept sign-continuous from sample to sample.
struct PoseSeries {
  int pos_dims = 0;
  bool has_orientation = false;
  std::vector<double> t;       // seconds, strictly increasing
  Eigen::MatrixXd position;    // size() x pos_dims
  Eigen::MatrixXd quaternion;  // size() x 4 when has_orientation, else empty

  std::size_t size() const { return t.size(); }
  // Samples first..last inclusive (segments share their boundary sample).
  PoseSeries slice(std::size_t first, std::size_t last) const;
};

// One demonstration file.
struct Demo {
  std::string source;  // the file name as given
  PoseSeries pose;
  std::vector<std::string> features;  // condition column names, in file order
  Eigen::MatrixXd conditions;         // size() x features.size()
  std::vector<std::size_t> lines;     // file line of each sample (for error messages)
};

struct DemoOptions {
  std::size_t min_samples = 10;            // fewer samples than this is an error
  std::size_t min_trajectory_samples = 3;  // between two condition changes (boundary included)
  std::size_t max_line_bytes =
      std::size_t{64} * 1024;            // longer lines are an error (bounded memory)
  std::size_t max_samples = 10'000'000;  // more data rows than this is an error
  std::size_t max_columns = 256;
  double quaternion_tolerance = 1e-3;  // | |q| - 1 | beyond this is an error
};

// Reads and validates one demonstration; throws DemoError.
Demo parse_demo(std::istream& in, const std::string& source, const DemoOptions& options = {});
Demo load_demo(const std::string& path, const DemoOptions& options = {});

// A piece of a demo over which every condition column is constant (the paper's (t_i, c_i)).
struct Trajectory {
  std::string source;
  std::size_t index = 0;            // position within its demo
  std::size_t first = 0, last = 0;  // demo samples first..last inclusive
  std::vector<double> conditions;   // one value per Demo::features
  PoseSeries pose;
};

// Trajectory i runs from its first sample to the first sample whose conditions differ, which is
// also the first sample of trajectory i + 1: chained DMPs then meet exactly. Throws DemoError when
// a trajectory would be shorter than options.min_trajectory_samples.
std::vector<Trajectory> split_trajectories(const Demo& demo, const DemoOptions& options = {});

// True when the sample period varies by more than `tolerance` (relative) of its mean.
bool is_nonuniform(const PoseSeries& series, double tolerance = 1e-3);
// The same motion on a uniform grid of as many samples (linear interpolation for positions,
// slerp for the quaternion); the learner rolls DMPs out at a fixed step.
PoseSeries resample_uniform(const PoseSeries& series);

}  // namespace btdmp::learn
