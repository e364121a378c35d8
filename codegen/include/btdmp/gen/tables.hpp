// Code generation: a learned model (learn::LearnedModel, model.json) flattened into the runtime's
// constant tables (btdmp::rt::Model), and those tables written out as a C++ source pair
// NAME_model.hpp / NAME_model.cpp that a firmware compiles. docs/codegen.md describes the generated
// files, the model hash and the capacities.
//
// The flattening is exact: every number is kept in double here and rounded to the runtime scalar
// only where it is written (or in RuntimeTables), the same rounding learn::to_runtime applies, so
// the compiled tables are bit-identical to what the learner evaluated.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "btdmp/learn/model.hpp"
#include "btdmp/rt/model.hpp"

namespace btdmp::gen {

// A model that cannot be turned into tables (no tree, unknown feature/action, too large for the
// runtime's index types, or rejected by rt::validate). what() is one line naming the problem.
class GenError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr std::uint16_t kDefaultTrace = 256;  // trace ring-buffer events

// A condition as the runtime stores it, threshold kept in double.
struct ConditionRow {
  std::uint16_t feature = 0;
  rt::CompareOp op = rt::CompareOp::IsTrue;
  double threshold = 0.5;  // IsTrue tests > 0.5 and is written with 0.5 (the runtime ignores it)
  bool operator==(const ConditionRow&) const = default;
};

// A DMP as the runtime stores it (rt::DmpSpec), constants kept in double.
struct DmpRow {
  std::uint8_t pos_dims = 0;
  bool has_orientation = false;
  std::uint16_t n_basis = 0;
  double alpha = 0, k = 0, tau = 0;
  std::uint32_t goal_offset = 0, basis_offset = 0, weight_offset = 0;
  bool operator==(const DmpRow&) const = default;
};

// The flattened model: the runtime's tables in double, plus the names that give them meaning.
struct Tables {
  std::vector<rt::Node> nodes;           // breadth-first, node 0 = root
  std::vector<ConditionRow> conditions;  // distinct (feature, op, threshold), first-use BFS order
  std::vector<rt::ActionSpec> actions;   // one per model.actions entry, same order
  std::vector<std::uint16_t> action_dmps;
  std::vector<DmpRow> dmps;             // one per model.dmps entry, same order
  std::vector<double> params;           // per DMP: goal, centres, widths, weights (to_runtime)
  std::vector<std::string> features;    // feature vector layout: index -> name
  std::vector<std::string> action_ids;  // action index -> model.json id
  std::vector<std::string> dmp_ids;     // DMP index -> model.json id
  std::vector<std::string> node_names;  // node index -> BtNode::name (may be empty)
  std::vector<std::string>
      node_paths;           // node index -> its place in model.json's "bt" ("/children/0")
  rt::Capacity capacity{};  // exactly what the model needs (trace as requested)
  std::uint64_t hash = 0;   // model_hash(*this)
  // Runtime guards (model.json "runtime"): per feature index, empty when the model debounces
  // nothing (rt::Model::debounce_us = nullptr); the repeat limit (0 = none).
  std::vector<std::uint32_t> debounce_us;
  std::uint16_t max_repeats = 0;
};

struct FlattenOptions {
  std::uint16_t trace = kDefaultTrace;  // Capacity::trace of the generated model
};

// BtNode tree -> breadth-first node table; condition feature names -> indices in model.features;
// Action node ids -> indices in model.actions; DMP parameters -> one params array. Resolves
// names and sizes, then checks the result with rt::validate at the exact capacity (in the build's
// rt::real; a float build also runs check_float_rounding) — the runtime's rules, applied once —
// and throws GenError with describe()'s message, which names the node, action or DMP.
Tables flatten(const learn::LearnedModel& model, const FlattenOptions& options = {});

// rt::validate()'s finding in the terms of the model: "bt node /children/1 (Inverter): a decorator
// has exactly one child, not 2", "DMP 'scoop': ...", "the model needs 40 nodes, the capacity
// holds 32 (8 over)".
std::string describe(const rt::ModelCheck& check, const Tables& tables);
// The rule alone, without the place: "the model needs 40 nodes, the capacity holds 32 (8 over)".
std::string describe_error(const rt::ModelCheck& check);

// Throws GenError when rounding the tables to float breaks what rt::validate checks: a value that
// overflows to Inf, a centre, width or constant rounded to 0, a goal quaternion whose norm in
// float leaves the tolerance. write_tables calls it for the float variant; flatten in a float
// build.
void check_float_rounding(const Tables& tables);

// FNV-1a 64 over the canonical byte serialisation of the tables (docs/codegen.md, "Model hash"):
// independent of the runtime scalar type and of the names of nodes, actions and DMPs, dependent
// on every table entry, every double (its IEEE-754 bits), the capacity and the feature names.
std::uint64_t model_hash(const Tables& tables);

// FNV-1a 64 of a byte string (offset basis 0xcbf29ce484222325, prime 0x100000001b3).
std::uint64_t fnv1a64(const void* data, std::size_t size,
                      std::uint64_t state = 0xcbf29ce484222325ull);

// The tables in the runtime scalar of this build, with an rt::Model pointing into them (for host
// tools and tests that run a model without compiling generated code). Not copyable: the Model
// points into the object's own vectors.
class RuntimeTables {
 public:
  // round_to_float: every number goes through float first (as the float variant of the generated
  // tables holds it), then to rt::real.
  explicit RuntimeTables(const Tables& tables, bool round_to_float = false);
  RuntimeTables(const RuntimeTables&) = delete;
  RuntimeTables& operator=(const RuntimeTables&) = delete;
  const rt::Model& model() const { return model_; }
  const rt::Capacity& capacity() const { return capacity_; }

 private:
  std::vector<rt::Node> nodes_;
  std::vector<rt::ConditionSpec> conditions_;
  std::vector<rt::ActionSpec> actions_;
  std::vector<std::uint16_t> action_dmps_;
  std::vector<rt::DmpSpec> dmps_;
  std::vector<rt::real> params_;
  std::vector<std::uint32_t> debounce_us_;
  rt::Capacity capacity_{};
  rt::Model model_{};
};

// Which scalar variants the generated .cpp carries (picked by BTDMP_REAL_FLOAT); compiling for
// the other one stops at an #error that says how to regenerate.
enum class RealVariants : std::uint8_t { Both, Double, Float };

struct WriteOptions {
  RealVariants reals = RealVariants::Both;
  // The control period the generated DMP start constants are for (Model::dmp_constants): a
  // controller configured with another period computes them at each start instead.
  std::uint32_t period_us = 1000;
  std::string source;  // shown in the banner comment (the model file name); no timestamps
};

struct GeneratedFiles {
  std::string header;  // NAME_model.hpp
  std::string source;  // NAME_model.cpp
};

// True when `name` can prefix C++ identifiers and file names: [A-Za-z][A-Za-z0-9_]*, at most 64
// characters, no "__" and no trailing "_" (NAME_model would then be a reserved identifier).
bool valid_model_name(const std::string& name);

// The text of NAME_model.hpp and NAME_model.cpp. Deterministic: the same tables give the same
// bytes. Throws GenError for an invalid name.
GeneratedFiles write_tables(const Tables& tables, const std::string& name,
                            const WriteOptions& options = {});

// load_model + flatten + write_tables, then writes DIR/NAME_model.hpp and DIR/NAME_model.cpp
// (each atomically; DIR is created). A file that already holds the same text is not rewritten
// (its mtime stays). Returns the tables. Throws learn::ModelFileError or GenError.
Tables generate_files(const std::string& model_path, const std::string& name,
                      const std::string& out_dir, const FlattenOptions& flatten_options = {},
                      const WriteOptions& write_options = {});

}  // namespace btdmp::gen
