// Tables -> NAME_model.hpp / NAME_model.cpp. The layout of the generated files is documented in
// docs/codegen.md; everything written here is a constant table, a constexpr value or a
// static_assert, plus one accessor that returns a reference to a constant Model.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

#include "btdmp/gen/tables.hpp"
#include "btdmp/rt/dmp.hpp"

namespace btdmp::gen {
namespace {

constexpr int kValuesPerLine = 6;

// Enumerator names in generated code are the vocabulary's names (NodeKind::ReactiveSequence).
const char* kind_name(rt::NodeKind k) {
  if (!rt::is_valid(k)) throw GenError("node of an unknown kind");
  return rt::to_string(k);
}

const char* op_name(rt::CompareOp op) {
  if (!rt::is_valid(op)) throw GenError("condition with an unknown comparison");
  return rt::to_string(op);
}

// A C++ literal that reads back as exactly `v`: 17 significant digits for double, 9 for float
// (the shortest counts that round-trip every value), with a decimal point so that "4" does not
// become the integer 4 or the ill-formed 4f.
std::string literal(double v, bool as_float) {
  char buf[40];
  if (as_float) {
    std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(static_cast<float>(v)));
  } else {
    std::snprintf(buf, sizeof buf, "%.17g", v);
  }
  std::string s(buf);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return as_float ? s + "f" : s;
}

// Text safe inside a // comment: printable ASCII without backslash (a trailing backslash would
// splice the next line into the comment).
std::string comment_text(const std::string& s) {
  std::string out;
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    out += (c >= 0x20 && c < 0x7F && c != '\\') ? ch : '?';
  }
  return out;
}

// A C++ string literal: printable ASCII as is, everything else as a 3-digit octal escape (which,
// unlike \x, cannot swallow a following character).
std::string string_literal(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c >= 0x20 && c < 0x7F && c != '?') {  // '?' escaped: no trigraph surprises
      out += ch;
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\%03o", c);
      out += buf;
    }
  }
  return out + "\"";
}

std::string hex64(std::uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%016llxull", static_cast<unsigned long long>(v));
  return buf;
}

// "name" -> "NAME_"-prefixed identifier helpers.
struct Names {
  std::string prefix;
  std::string capacity() const { return prefix + "_capacity"; }
  std::string hash() const { return prefix + "_model_hash"; }
  std::string accessor() const { return prefix + "_model"; }
};

void write_name_table(std::ostringstream& o, const std::string& ident, const std::string& count,
                      const std::vector<std::string>& names) {
  o << "inline constexpr std::uint16_t " << count << " = " << names.size() << ";\n";
  if (names.empty()) {
    o << "inline constexpr const char* " << ident << "[1] = {nullptr};  // none\n";
    return;
  }
  o << "inline constexpr const char* " << ident << "[" << names.size() << "] = {\n";
  for (const std::string& n : names) o << "    " << string_literal(n) << ",\n";
  o << "};\n";
}

// The C++20 keywords and alternative tokens (and/or/not/...), plus the identifiers with a special
// meaning (final, override, import, module), none of which may name a constant.
bool is_keyword(const std::string& id) {
  // clang-format off
  static const std::vector<std::string> kKeywords = {
      "alignas", "alignof", "and", "and_eq", "asm", "auto", "bitand", "bitor", "bool", "break",
      "case", "catch", "char", "char8_t", "char16_t", "char32_t", "class", "compl", "concept",
      "const", "consteval", "constexpr", "constinit", "const_cast", "continue", "co_await",
      "co_return", "co_yield", "decltype", "default", "delete", "do", "double", "dynamic_cast",
      "else", "enum", "explicit", "export", "extern", "false", "final", "float", "for", "friend",
      "goto", "if", "import", "inline", "int", "long", "module", "mutable", "namespace", "new",
      "noexcept", "not", "not_eq", "nullptr", "operator", "or", "or_eq", "override", "private",
      "protected", "public", "register", "reinterpret_cast", "requires", "return", "short",
      "signed", "sizeof", "static", "static_assert", "static_cast", "struct", "switch", "template",
      "this", "thread_local", "throw", "true", "try", "typedef", "typeid", "typename", "union",
      "unsigned", "using", "virtual", "void", "volatile", "wchar_t", "while", "xor", "xor_eq",
  };
  // clang-format on
  return std::find(kKeywords.begin(), kKeywords.end(), id) != kKeywords.end();
}

// A C++ identifier for a model name. Other characters become '_' and runs of '_' one '_', so no
// identifier holds the reserved "__"; a name that would start with a digit or '_' (reserved
// before an uppercase letter) gets an 'n' in front; a keyword gets a '_' behind. A name already
// taken gets "_<index>" (or "<index>" after a trailing '_'), again until it is unique: the
// suffixed name can itself be taken ("b-" at index 3 after "b_" and "b_3" becomes "b_3_3").
std::string identifier(const std::string& name, std::size_t index,
                       std::vector<std::string>& taken) {
  std::string id;
  for (const char ch : name) {
    const char c = std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
    if (c != '_' || id.empty() || id.back() != '_') id += c;
  }
  if (id.empty() || id[0] == '_' || std::isdigit(static_cast<unsigned char>(id[0]))) id = "n" + id;
  if (is_keyword(id)) id += "_";
  const auto is_taken = [&taken](const std::string& s) {
    return std::find(taken.begin(), taken.end(), s) != taken.end();
  };
  while (is_taken(id)) id += (id.back() == '_' ? "" : "_") + std::to_string(index);
  taken.push_back(id);
  return id;
}

// namespace <ns> { inline constexpr std::uint16_t <name> = <index>; ... }: the indices a user
// addresses by name (Inputs::features[reach_feature::at_goal], Outputs::active_dmp).
void write_index_names(std::ostringstream& o, const std::string& ns,
                       const std::vector<std::string>& names) {
  if (names.empty()) return;
  std::vector<std::string> taken;
  o << "namespace " << ns << " {\n";
  for (std::size_t i = 0; i < names.size(); ++i) {
    o << "inline constexpr std::uint16_t " << identifier(names[i], i, taken) << " = " << i
      << ";  // " << comment_text(names[i]) << "\n";
  }
  o << "}  // namespace " << ns << "\n";
}

std::string banner(const std::string& file, const Tables& t, const WriteOptions& opt) {
  std::ostringstream o;
  o << "// " << file << ": generated by `btdmp codegen`";
  if (!opt.source.empty()) o << " from " << comment_text(opt.source);
  o << ". Do not edit; regenerate.\n"
    << "// Model hash " << hex64(t.hash).substr(0, 18)
    << " (FNV-1a 64 over the canonical tables, docs/codegen.md).\n"
    << "// " << t.nodes.size() << " nodes, " << t.conditions.size() << " conditions, "
    << t.actions.size() << " actions, " << t.dmps.size() << " DMPs, " << t.params.size()
    << " parameters.\n";
  return o.str();
}

std::string write_header(const Tables& t, const Names& n, const WriteOptions& opt) {
  const rt::Capacity& c = t.capacity;
  const bool orientation = !t.dmps.empty() && t.dmps.front().has_orientation;
  std::ostringstream o;
  o << banner(n.prefix + "_model.hpp", t, opt) << "#pragma once\n\n"
    << "#include <cstdint>\n\n"
    << "#include \"btdmp/rt/model.hpp\"\n\n"
    << "// The storage the runtime needs for this model, exactly: "
       "btdmp::rt::Controller<"
    << n.capacity() << ">.\n"
    << "inline constexpr btdmp::rt::Capacity " << n.capacity() << "{.nodes = " << c.nodes
    << ", .basis = " << c.basis << ", .pos_dims = " << static_cast<int>(c.pos_dims)
    << ", .features = " << c.features << ", .trace = " << c.trace
    << ", .depth = " << static_cast<int>(c.depth) << ", .dmps = " << c.dmps << "};\n"
    << "inline constexpr std::uint64_t " << n.hash() << " = " << hex64(t.hash) << ";\n"
    << "inline constexpr bool " << n.prefix
    << "_has_orientation = " << (orientation ? "true" : "false") << ";\n\n"
    << "// Inputs::features[i] is the feature named " << n.prefix << "_feature_names[i].\n";
  write_name_table(o, n.prefix + "_feature_names", n.prefix + "_feature_count", t.features);
  o << "// Outputs::active_action / active_dmp index these (model.json ids).\n";
  write_name_table(o, n.prefix + "_action_ids", n.prefix + "_action_count", t.action_ids);
  write_name_table(o, n.prefix + "_dmp_ids", n.prefix + "_dmp_count", t.dmp_ids);
  o << "\n// Indices by name: Inputs::features[" << n.prefix
    << "_feature::NAME], Outputs::active_action == " << n.prefix
    << "_action::ID,\n// btdmp::rt::dmp_goal(" << n.accessor() << "(), " << n.prefix
    << "_dmp::ID) (names made C++ identifiers).\n";
  write_index_names(o, n.prefix + "_feature", t.features);
  write_index_names(o, n.prefix + "_action", t.action_ids);
  write_index_names(o, n.prefix + "_dmp", t.dmp_ids);
  o << "\n// The model's constant tables; btdmp::rt::validate(" << n.accessor() << "(), "
    << n.capacity() << ") is Ok.\n"
    << "const btdmp::rt::Model& " << n.accessor() << "();\n";
  return o.str();
}

void write_nodes(std::ostringstream& o, const Tables& t) {
  o << "// Breadth-first: the children of node i are nodes [first_child, first_child + "
       "child_count).\n"
    << "constexpr btdmp::rt::Node kNodes[" << t.nodes.size() << "] = {\n";
  for (std::size_t i = 0; i < t.nodes.size(); ++i) {
    const rt::Node& nd = t.nodes[i];
    o << "    {.kind = NodeKind::" << kind_name(nd.kind) << ", .first_child = " << nd.first_child
      << ", .child_count = " << nd.child_count << ", .arg = " << nd.arg << "},  // " << i;
    if (nd.kind == rt::NodeKind::Action) o << " " << comment_text(t.action_ids.at(nd.arg));
    if (nd.kind == rt::NodeKind::Condition) {
      o << " " << comment_text(t.features.at(t.conditions.at(nd.arg).feature));
    }
    if (!t.node_names[i].empty()) o << " \"" << comment_text(t.node_names[i]) << "\"";
    o << "\n";
  }
  o << "};\n";
}

void write_actions(std::ostringstream& o, const Tables& t) {
  if (!t.actions.empty()) {
    o << "constexpr btdmp::rt::ActionSpec kActions[" << t.actions.size() << "] = {\n";
    for (std::size_t a = 0; a < t.actions.size(); ++a) {
      o << "    {.first = " << t.actions[a].first << ", .count = " << t.actions[a].count
        << "},  // " << a << " " << comment_text(t.action_ids[a]) << "\n";
    }
    o << "};\n";
  }
  if (!t.action_dmps.empty()) {
    o << "constexpr std::uint16_t kActionDmps[" << t.action_dmps.size() << "] = {";
    for (std::size_t i = 0; i < t.action_dmps.size(); ++i) {
      o << (i % 16 == 0 ? "\n    " : " ") << t.action_dmps[i] << ",";
    }
    o << "\n};\n";
  }
}

// Per feature: how long a change must persist before the tree sees it (docs/controller.md).
void write_debounce(std::ostringstream& o, const Tables& t) {
  if (t.debounce_us.empty()) return;
  o << "constexpr std::uint32_t kDebounceUs[" << t.debounce_us.size() << "] = {\n";
  for (std::size_t f = 0; f < t.debounce_us.size(); ++f) {
    o << "    " << t.debounce_us[f] << ",  // " << f << " " << comment_text(t.features.at(f))
      << "\n";
  }
  o << "};\n";
}

void write_values(std::ostringstream& o, const Tables& t, std::size_t first, std::size_t count,
                  bool as_float) {
  for (std::size_t i = 0; i < count; ++i) {
    o << (i % kValuesPerLine == 0 ? "    " : " ") << literal(t.params[first + i], as_float) << ",";
    if (i % kValuesPerLine == kValuesPerLine - 1 || i + 1 == count) o << "\n";
  }
}

// The tables whose entries hold rt::real, in one scalar.
void write_real_tables(std::ostringstream& o, const Tables& t, bool as_float) {
  if (!t.conditions.empty()) {
    o << "constexpr btdmp::rt::ConditionSpec kConditions[" << t.conditions.size() << "] = {\n";
    for (std::size_t i = 0; i < t.conditions.size(); ++i) {
      const ConditionRow& c = t.conditions[i];
      o << "    {.feature = " << c.feature << ", .op = CompareOp::" << op_name(c.op)
        << ", .threshold = " << literal(c.threshold, as_float) << "},  // " << i << " "
        << comment_text(t.features.at(c.feature)) << "\n";
    }
    o << "};\n";
  }
  if (t.dmps.empty()) return;
  o << "constexpr btdmp::rt::DmpSpec kDmps[" << t.dmps.size() << "] = {\n";
  for (std::size_t i = 0; i < t.dmps.size(); ++i) {
    const DmpRow& d = t.dmps[i];
    o << "    {.pos_dims = " << static_cast<int>(d.pos_dims)
      << ", .has_orientation = " << (d.has_orientation ? "true" : "false")
      << ", .n_basis = " << d.n_basis << ",\n     .alpha = " << literal(d.alpha, as_float)
      << ", .k = " << literal(d.k, as_float) << ", .tau = " << literal(d.tau, as_float)
      << ",\n     .goal_offset = " << d.goal_offset << ", .basis_offset = " << d.basis_offset
      << ", .weight_offset = " << d.weight_offset << "},  // " << i << " "
      << comment_text(t.dmp_ids[i]) << "\n";
  }
  o << "};\n"
    << "constexpr btdmp::rt::real kParams[" << t.params.size() << "] = {\n";
  for (std::size_t i = 0; i < t.dmps.size(); ++i) {
    const DmpRow& d = t.dmps[i];
    const std::size_t dims = d.pos_dims + (d.has_orientation ? 3u : 0u);
    o << "    // DMP " << i << " " << comment_text(t.dmp_ids[i]) << ": goal\n";
    write_values(o, t, d.goal_offset, d.basis_offset - d.goal_offset, as_float);
    o << "    // centres\n";
    write_values(o, t, d.basis_offset, d.n_basis, as_float);
    o << "    // widths\n";
    write_values(o, t, d.basis_offset + d.n_basis, d.n_basis, as_float);
    for (std::size_t r = 0; r < dims; ++r) {
      o << "    // weights, " << (r < d.pos_dims ? "position " : "orientation ")
        << (r < d.pos_dims ? r : r - d.pos_dims) << "\n";
      write_values(o, t, d.weight_offset + r * d.n_basis, d.n_basis, as_float);
    }
  }
  o << "};\n";
}

// dmp_prepare()'s constants of every DMP at tau_scale 1 and the given period, computed by this
// build's runtime from the tables as the variant holds them (RuntimeTables rounds through float
// for the float variant). A float variant's are computed in this build's rt::real and rounded:
// within a few ulp of what the target would compute.
std::vector<rt::DmpConstants> start_constants(const Tables& t, bool as_float,
                                              std::uint32_t period_us) {
  const RuntimeTables r(t, as_float);
  const rt::Model& m = r.model();
  const rt::real dt = as_float ? static_cast<rt::real>(static_cast<float>(period_us) * 1e-6f)
                               : rt::period_seconds(period_us);
  std::vector<rt::DmpConstants> out(m.dmp_count);
  rt::DmpDim scratch[rt::kMaxPosDims + 3];
  for (std::uint16_t i = 0; i < m.dmp_count; ++i) {
    if (rt::dmp_prepare(out[i], m.dmps[i], m.params, 1, dt, scratch, rt::kMaxPosDims + 3) !=
        rt::DmpError::Ok) {
      throw GenError("DMP " + t.dmp_ids[i] + ": its start constants cannot be computed");
    }
  }
  return out;
}

std::string literals(const rt::real* v, std::size_t n, bool as_float) {
  std::string s = "{";
  for (std::size_t i = 0; i < n; ++i) s += (i ? ", " : "") + literal(v[i], as_float);
  return s + "}";
}

// kDmpConstants: the start constants (Model::dmp_constants) for `period_us`, or nothing when this
// build's runtime is float and the variant double (it would hold float-precision numbers).
bool write_start_constants(std::ostringstream& o, const Tables& t, bool as_float,
                           std::uint32_t period_us) {
  if (t.dmps.empty() || (!as_float && sizeof(rt::real) < sizeof(double))) return false;
  const std::vector<rt::DmpConstants> k = start_constants(t, as_float, period_us);
  const auto lit = [&](rt::real v) { return literal(v, as_float); };
  const auto arr = [&](const rt::real* v, std::size_t n) { return literals(v, n, as_float); };
  const bool exact = as_float == (sizeof(rt::real) == sizeof(float));
  o << "// dmp_prepare() of each DMP for a " << period_us
    << " us period at tau_scale 1 (docs/codegen.md).\n"
    << "constexpr btdmp::rt::DmpConstants kDmpConstants[" << k.size() << "] = {\n";
  for (std::size_t i = 0; i < k.size(); ++i) {
    const rt::DmpConstants& c = k[i];
    const std::size_t dims = t.dmps[i].pos_dims + (t.dmps[i].has_orientation ? 3u : 0u);
    o << "    {.spec = &kDmps[" << i << "], .tau_scale = " << lit(c.tau_scale)
      << ", .dt = btdmp::rt::period_seconds(" << period_us << "),\n"
      << "     .tau = " << lit(c.tau) << ", .inv_tau = " << lit(c.inv_tau) << ", .d = " << lit(c.d)
      << ",\n     .phi = " << arr(c.phi, 4) << ",\n     .gamma0 = " << arr(c.gamma0, 2)
      << ", .gamma1 = " << arr(c.gamma1, 2) << ",\n     .s_decay = " << lit(c.s_decay)
      << ", .phase_rate = " << lit(c.phase_rate)
      << ", .full_scan = " << (c.full_scan ? "true" : "false")
      << ",\n     .basis_lo = " << c.basis_lo << ", .basis_hi = " << c.basis_hi
      << ", .inv_sum = " << lit(c.inv_sum) << ",\n     .acc = " << arr(c.acc, dims)
      << ",\n     .basis_lo1 = " << c.basis_lo1 << ", .basis_hi1 = " << c.basis_hi1
      << ", .inv_sum1 = " << lit(c.inv_sum1) << ",\n     .acc1 = " << arr(c.acc1, dims);
    // The unit goal only where it is the target's own normalisation bit for bit (validate()
    // checks that): not for a float variant computed in double.
    if (c.goal_ready && exact)
      o << ",\n     .q_goal = " << arr(c.q_goal, 4) << ", .goal_ready = true";
    o << "},  // " << i << " " << comment_text(t.dmp_ids[i]) << "\n";
  }
  o << "};\n";
  return true;
}

void write_variant(std::ostringstream& o, const Tables& t, bool as_float, std::uint32_t period_us) {
  o << "static_assert(std::is_same_v<btdmp::rt::real, " << (as_float ? "float" : "double")
    << ">, \"these tables are for rt::real = " << (as_float ? "float" : "double") << "\");\n";
  write_real_tables(o, t, as_float);
  const bool constants = write_start_constants(o, t, as_float, period_us);
  o << "constexpr const btdmp::rt::DmpConstants* kStartConstants = "
    << (constants ? "kDmpConstants" : "nullptr") << ";\n";
}

// Table and runtime agree: sizes match the counts, the capacity matches the tables and the
// runtime's fixed limits.
void write_asserts(std::ostringstream& o, const Tables& t, const Names& n) {
  const auto count = [](const char* table) {
    return std::string("sizeof(") + table + ") / sizeof(" + table + "[0])";
  };
  o << "static_assert(" << count("kNodes") << " == " << n.capacity()
    << ".nodes, \"node table and capacity disagree\");\n";
  if (!t.conditions.empty()) {
    o << "static_assert(" << count("kConditions") << " == " << t.conditions.size()
      << ", \"condition table size\");\n";
  }
  if (!t.actions.empty()) {
    o << "static_assert(" << count("kActions") << " == " << t.actions.size()
      << ", \"action table size\");\n";
  }
  if (!t.debounce_us.empty()) {
    o << "static_assert(" << count("kDebounceUs") << " == " << n.prefix << "_feature_count"
      << ", \"debounce table size\");\n";
  }
  if (!t.dmps.empty()) {
    o << "static_assert(" << count("kDmps") << " == " << t.dmps.size() << ", \"DMP table size\");\n"
      << "static_assert(" << count("kParams") << " == " << t.params.size()
      << ", \"parameter table size\");\n";
  }
  o << "static_assert(" << n.capacity() << ".pos_dims <= btdmp::rt::kMaxPosDims,"
    << " \"the runtime carries fewer position dimensions than this model needs\");\n"
    << "static_assert(" << n.capacity() << ".features <= btdmp::rt::kMaxFeatures,"
    << " \"the runtime reads fewer features than this model needs\");\n"
    << "static_assert(" << n.capacity() << ".features == " << n.prefix << "_feature_count"
    << ", \"feature capacity and feature names disagree\");\n";
}

std::string write_model(const Tables& t, const Names& n) {
  const auto table = [](bool present, const char* name) {
    return present ? std::string(name) : std::string("nullptr");
  };
  std::ostringstream o;
  o << "constexpr btdmp::rt::Model kModel{.nodes = kNodes,\n"
    << "                                  .node_count = " << t.nodes.size() << ",\n"
    << "                                  .conditions = "
    << table(!t.conditions.empty(), "kConditions") << ",\n"
    << "                                  .condition_count = " << t.conditions.size() << ",\n"
    << "                                  .actions = " << table(!t.actions.empty(), "kActions")
    << ",\n"
    << "                                  .action_count = " << t.actions.size() << ",\n"
    << "                                  .action_dmps = "
    << table(!t.action_dmps.empty(), "kActionDmps") << ",\n"
    << "                                  .action_dmp_count = " << t.action_dmps.size() << ",\n"
    << "                                  .dmps = " << table(!t.dmps.empty(), "kDmps") << ",\n"
    << "                                  .dmp_count = " << t.dmps.size() << ",\n"
    << "                                  .params = " << table(!t.params.empty(), "kParams")
    << ",\n"
    << "                                  .param_count = " << t.params.size() << ",\n"
    << "                                  .feature_count = " << t.features.size() << ",\n"
    << "                                  .hash = " << n.hash() << ",\n"
    << "                                  .debounce_us = "
    << table(!t.debounce_us.empty(), "kDebounceUs") << ",\n"
    << "                                  .max_repeats = " << t.max_repeats << ",\n"
    << "                                  .dmp_constants = kStartConstants};\n";
  return o.str();
}

std::string write_source(const Tables& t, const Names& n, const WriteOptions& opt) {
  std::ostringstream o;
  o << banner(n.prefix + "_model.cpp", t, opt) << "#include \"" << n.prefix << "_model.hpp\"\n\n"
    << "#include <type_traits>\n\n"
    << "#include \"btdmp/rt/dmp.hpp\"\n\n"
    << "namespace {\n\n"
    << "using btdmp::rt::CompareOp;\n"
    << "using btdmp::rt::NodeKind;\n\n";
  write_nodes(o, t);
  write_actions(o, t);
  write_debounce(o, t);
  o << "\n";
  const char* regenerate = "regenerate with `btdmp codegen --real both`";
  switch (opt.reals) {
    case RealVariants::Both:
      o << "#if defined(BTDMP_REAL_FLOAT)\n";
      write_variant(o, t, true, opt.period_us);
      o << "#else\n";
      write_variant(o, t, false, opt.period_us);
      o << "#endif\n";
      break;
    case RealVariants::Double:
      o << "#if defined(BTDMP_REAL_FLOAT)\n"
        << "#error \"" << n.prefix << " tables were generated for double only; " << regenerate
        << "\"\n"
        << "#else\n";
      write_variant(o, t, false, opt.period_us);
      o << "#endif\n";
      break;
    case RealVariants::Float:
      o << "#if !defined(BTDMP_REAL_FLOAT)\n"
        << "#error \"" << n.prefix
        << " tables were generated for float only; define BTDMP_REAL_FLOAT or " << regenerate
        << "\"\n"
        << "#else\n";
      write_variant(o, t, true, opt.period_us);
      o << "#endif\n";
      break;
  }
  o << "\n";
  write_asserts(o, t, n);
  o << "\n"
    << write_model(t, n) << "\n}  // namespace\n\n"
    << "const btdmp::rt::Model& " << n.accessor() << "() { return kModel; }\n";
  return o.str();
}

// Leaves `path` untouched when it already holds `text`: its mtime stays, so a build that reruns
// codegen recompiles nothing unless the tables changed. Otherwise writes it atomically.
void write_if_changed(const std::string& path, const std::string& text) {
  std::ifstream in(path, std::ios::binary);
  if (in) {
    const std::string old((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!in.bad() && old == text) return;
  }
  learn::write_file_atomically(path, text);
}

}  // namespace

bool valid_model_name(const std::string& name) {
  if (name.empty() || name.size() > 64 || name.back() == '_') return false;
  if (name.find("__") != std::string::npos) return false;
  const auto alpha = [](char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); };
  if (!alpha(name[0])) return false;
  for (const char c : name) {
    if (!alpha(c) && !(c >= '0' && c <= '9') && c != '_') return false;
  }
  return true;
}

GeneratedFiles write_tables(const Tables& t, const std::string& name, const WriteOptions& opt) {
  if (!valid_model_name(name)) {
    throw GenError("model name '" + name +
                   "' is not usable as a C++ identifier prefix ([A-Za-z][A-Za-z0-9_]*, no '__', "
                   "no trailing '_', at most 64 characters)");
  }
  if (t.nodes.empty()) throw GenError("the tables hold no node");
  if (opt.reals != RealVariants::Double) check_float_rounding(t);
  const Names n{name};
  return GeneratedFiles{write_header(t, n, opt), write_source(t, n, opt)};
}

Tables generate_files(const std::string& model_path, const std::string& name,
                      const std::string& out_dir, const FlattenOptions& flatten_options,
                      const WriteOptions& write_options) {
  const learn::LearnedModel model = learn::load_model(model_path);
  WriteOptions opt = write_options;
  if (opt.source.empty()) opt.source = std::filesystem::path(model_path).filename().string();
  Tables t;
  GeneratedFiles files;
  try {
    t = flatten(model, flatten_options);
    files = write_tables(t, name, opt);
  } catch (const GenError& e) {
    throw GenError(model_path + ": " + e.what());  // name the file, as load_model's errors do
  }
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw GenError(out_dir + ": cannot create the output directory: " + ec.message());
  const std::filesystem::path dir(out_dir);
  write_if_changed((dir / (name + "_model.hpp")).string(), files.header);
  write_if_changed((dir / (name + "_model.cpp")).string(), files.source);
  return t;
}

}  // namespace btdmp::gen
