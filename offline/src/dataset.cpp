// Dataset checks, conflict detection and the CSV reader/writer.
#include "btdmp/learn/dataset.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <istream>
#include <limits>
#include <optional>
#include <ostream>
#include <set>
#include <sstream>

namespace btdmp::learn {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) {
    return {};
  }
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

// Splits one CSV record. Quoted fields may hold commas and doubled quotes ("").
std::vector<std::string> split_csv(const std::string& line, const std::string& where) {
  std::vector<std::string> out;
  std::string field;
  bool quoted = false;
  bool was_quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"') {
      quoted = true;
      was_quoted = true;
    } else if (c == ',') {
      out.push_back(was_quoted ? field : trim(field));
      field.clear();
      was_quoted = false;
    } else {
      field += c;
    }
  }
  if (quoted) {
    throw DatasetError(where + ": unterminated quoted field");
  }
  out.push_back(was_quoted ? field : trim(field));
  return out;
}

std::optional<double> parse_number(const std::string& s) {
  double v = 0.0;
  const char* first = s.data();
  const char* last = s.data() + s.size();
  if (first != last && *first == '+') {
    ++first;
  }
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec != std::errc() || ptr != last) {
    return std::nullopt;
  }
  return v;
}

std::string describe_columns(const std::vector<std::string>& header) {
  std::string s;
  for (const auto& h : header) {
    s += (s.empty() ? "" : ", ") + h;
  }
  return s;
}

}  // namespace

void Dataset::add_row(std::vector<double> values, std::string label) {
  rows.push_back(std::move(values));
  labels.push_back(std::move(label));
}

std::size_t Dataset::feature_index(const std::string& name) const {
  const auto it = std::find(features.begin(), features.end(), name);
  if (it == features.end()) {
    throw DatasetError("unknown feature '" + name + "'");
  }
  return static_cast<std::size_t>(it - features.begin());
}

bool is_binary_feature(const Dataset& d, std::size_t feature) {
  return std::all_of(d.rows.begin(), d.rows.end(), [feature](const std::vector<double>& r) {
    return r[feature] == 0.0 || r[feature] == 1.0;
  });
}

std::vector<std::string> class_labels(const Dataset& d) {
  std::set<std::string> s(d.labels.begin(), d.labels.end());
  return {s.begin(), s.end()};
}

void validate(const Dataset& d) {
  if (d.rows.empty()) {
    throw DatasetError("dataset is empty: no rows to learn from");
  }
  if (d.labels.size() != d.rows.size()) {
    throw DatasetError("dataset has " + std::to_string(d.rows.size()) + " rows but " +
                       std::to_string(d.labels.size()) + " labels");
  }
  if (d.features.size() > kMaxFeatures) {
    throw DatasetError("dataset has " + std::to_string(d.features.size()) + " features; at most " +
                       std::to_string(kMaxFeatures) +
                       " are supported (choose some with --features)");
  }
  std::set<std::string> names;
  for (const auto& f : d.features) {
    if (f.empty()) {
      throw DatasetError("a feature has an empty name");
    }
    if (!names.insert(f).second) {
      throw DatasetError("feature '" + f + "' appears twice");
    }
  }
  bool any_action = false;
  for (std::size_t i = 0; i < d.rows.size(); ++i) {
    if (d.rows[i].size() != d.features.size()) {
      throw DatasetError("row " + std::to_string(i) + " has " + std::to_string(d.rows[i].size()) +
                         " values for " + std::to_string(d.features.size()) + " features");
    }
    for (std::size_t f = 0; f < d.features.size(); ++f) {
      if (!std::isfinite(d.rows[i][f])) {
        throw DatasetError("row " + std::to_string(i) + ", feature '" + d.features[f] +
                           "': value is not finite");
      }
    }
    if (d.labels[i].empty()) {
      throw DatasetError("row " + std::to_string(i) + " has an empty label");
    }
    any_action = any_action || d.labels[i] != d.goal_label;
  }
  if (!any_action) {
    throw DatasetError("every row is labelled with the goal label '" + d.goal_label +
                       "': there is no action to learn");
  }
}

std::vector<Conflict> find_conflicts(const Dataset& d) {
  std::map<std::vector<double>, std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < d.rows.size(); ++i) {
    groups[d.rows[i]].push_back(i);
  }
  std::vector<Conflict> out;
  for (auto& [state, rows] : groups) {
    Conflict c;
    for (std::size_t r : rows) {
      ++c.counts[d.labels[r]];
    }
    if (c.counts.size() < 2) {
      continue;
    }
    c.rows = rows;
    std::size_t best = 0;
    for (const auto& [label, n] : c.counts) {  // map order = class order: first max wins ties
      if (n > best) {
        best = n;
        c.resolved = label;
      }
    }
    out.push_back(std::move(c));
  }
  std::sort(out.begin(), out.end(),
            [](const Conflict& a, const Conflict& b) { return a.rows.front() < b.rows.front(); });
  return out;
}

namespace {

// The first non-blank line, split into column names; `line_no` counts the lines read.
std::vector<std::string> read_header(std::istream& in, const std::string& source,
                                     std::size_t& line_no) {
  std::string line;
  std::vector<std::string> header;
  while (header.empty() && std::getline(in, line)) {
    ++line_no;
    if (!trim(line).empty()) {
      header = split_csv(line, source + ":" + std::to_string(line_no));
    }
  }
  if (header.empty()) {
    throw DatasetError(source + ": no header row (the file is empty)");
  }
  return header;
}

std::size_t find_column(const std::vector<std::string>& header, const std::string& name,
                        const char* role, const std::string& source) {
  const auto it = std::find(header.begin(), header.end(), name);
  if (it == header.end()) {
    throw DatasetError(source + ": " + role + " column '" + name +
                       "' not in the header (columns: " + describe_columns(header) + ")");
  }
  return static_cast<std::size_t>(it - header.begin());
}

DatasetError feature_error(const std::string& source, const std::string& f, const char* what) {
  return DatasetError(source + ": feature '" + f + "' " + what);
}

// The columns the features are read from: every column but the label, or those named in
// options.features, in that order.
std::vector<std::size_t> feature_columns(const std::vector<std::string>& header,
                                         std::size_t label_col, const CsvOptions& options,
                                         const std::string& source) {
  std::vector<std::size_t> cols;
  if (options.features.empty()) {
    for (std::size_t c = 0; c < header.size(); ++c) {
      if (c != label_col) {
        cols.push_back(c);
      }
    }
    return cols;
  }
  for (const auto& f : options.features) {
    const std::size_t c = find_column(header, f, "feature", source);
    if (c == label_col) {
      throw feature_error(source, f, "is the label column");
    }
    if (std::find(cols.begin(), cols.end(), c) != cols.end()) {
      throw feature_error(source, f, "is given twice");
    }
    cols.push_back(c);
  }
  return cols;
}

// The records after the header, as text: one value per feature column, and the label.
struct TextRecords {
  std::vector<std::vector<std::string>> values;
  std::vector<std::string> labels;
};

TextRecords read_records(std::istream& in, const std::vector<std::string>& header,
                         std::size_t label_col, const std::vector<std::size_t>& cols,
                         const std::string& source, std::size_t line_no) {
  TextRecords out;
  std::string line;
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty()) {
      continue;
    }
    const std::string where = source + ":" + std::to_string(line_no);
    auto fields = split_csv(line, where);
    if (fields.size() != header.size()) {
      throw DatasetError(where + ": " + std::to_string(fields.size()) + " fields, the header has " +
                         std::to_string(header.size()));
    }
    if (fields[label_col].empty()) {
      throw DatasetError(where + ": empty label");
    }
    std::vector<std::string> values;
    for (std::size_t c : cols) {
      if (fields[c].empty()) {
        throw DatasetError(where + ": column '" + header[c] + "' is empty");
      }
      values.push_back(fields[c]);
    }
    out.values.push_back(std::move(values));
    out.labels.push_back(fields[label_col]);
  }
  if (out.values.empty()) {
    throw DatasetError(source + ": dataset is empty: no rows after the header");
  }
  return out;
}

// Column k of the records into d: one feature `name` if every value is a number, else one
// binary feature "name=value" per distinct value (one-hot), in sorted order.
void add_column(const std::vector<std::vector<std::string>>& records, std::size_t k,
                const std::string& name, Dataset& d) {
  std::vector<double> numbers;
  bool numeric = true;
  for (const auto& r : records) {
    const auto v = parse_number(r[k]);
    if (!v) {
      numeric = false;
      break;
    }
    numbers.push_back(*v);
  }
  if (numeric) {
    d.features.push_back(name);
    for (std::size_t i = 0; i < records.size(); ++i) {
      d.rows[i].push_back(numbers[i]);
    }
    return;
  }
  std::set<std::string> values;
  for (const auto& r : records) {
    values.insert(r[k]);
  }
  for (const auto& v : values) {
    d.features.push_back(name);
    d.features.back().append("=").append(v);
    for (std::size_t i = 0; i < records.size(); ++i) {
      d.rows[i].push_back(records[i][k] == v ? 1.0 : 0.0);
    }
  }
}

}  // namespace

Dataset read_dataset_csv(std::istream& in, const CsvOptions& options, const std::string& source) {
  if (options.label.empty()) {
    throw DatasetError(source + ": no label column given");
  }
  std::size_t line_no = 0;
  const std::vector<std::string> header = read_header(in, source, line_no);
  const std::size_t label_col = find_column(header, options.label, "label", source);
  const std::vector<std::size_t> cols = feature_columns(header, label_col, options, source);
  // Read every record as text first: whether a column is numeric depends on all its values.
  TextRecords records = read_records(in, header, label_col, cols, source, line_no);

  Dataset d;
  d.goal_label = options.goal_label;
  d.labels = std::move(records.labels);
  d.rows.assign(records.values.size(), {});
  for (std::size_t k = 0; k < cols.size(); ++k) {
    add_column(records.values, k, header[cols[k]], d);
  }
  try {
    validate(d);
  } catch (const DatasetError& e) {
    throw DatasetError(source + ": " + e.what());
  }
  return d;
}

Dataset load_dataset_csv(const std::string& path, const CsvOptions& options) {
  std::ifstream in(path);
  if (!in) {
    throw DatasetError("cannot open dataset '" + path + "'");
  }
  return read_dataset_csv(in, options, path);
}

void write_dataset_csv(std::ostream& out, const Dataset& d, const std::string& label) {
  for (const auto& f : d.features) {
    out << f << ',';
  }
  out << label << '\n';
  out << std::setprecision(std::numeric_limits<double>::max_digits10);
  for (std::size_t i = 0; i < d.rows.size(); ++i) {
    for (double v : d.rows[i]) {
      out << v << ',';
    }
    out << d.labels[i] << '\n';
  }
}

}  // namespace btdmp::learn
