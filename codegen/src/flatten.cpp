// learn::LearnedModel -> runtime tables (breadth-first node table, condition and action tables, one
// parameter array), the model hash, and a runtime-scalar copy for host use.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <string>

#include "btdmp/gen/tables.hpp"

namespace btdmp::gen {
namespace {

constexpr std::size_t kMaxIndex = std::numeric_limits<std::uint16_t>::max();

[[noreturn]] void fail(const std::string& message) {
  throw GenError(message);
}

// "bt node /children/1/children/0 (Action 'pick')": where a problem is, in the terms of
// model.json's "bt" object.
std::string where(const std::string& path, const learn::BtNode& n) {
  std::string s =
      "bt node " + (path.empty() ? std::string("/") : path) + " (" + learn::to_string(n.kind);
  if (!n.name.empty()) s += " '" + n.name + "'";
  return s + ")";
}

template <class T>
std::uint16_t index_of(const std::vector<T>& v, const T& x) {
  return static_cast<std::uint16_t>(std::find(v.begin(), v.end(), x) - v.begin());
}

// Breadth-first flattening: node i's children are appended to the order when node i is reached,
// so they are contiguous and follow all children of earlier nodes.
void flatten_tree(const learn::LearnedModel& model, const learn::BtNode& root, Tables& t) {
  std::vector<const learn::BtNode*> order{&root};
  std::vector<std::string> paths{""};
  std::map<std::string, std::uint16_t> action_index;
  for (std::size_t a = 0; a < model.actions.size(); ++a) {
    action_index.emplace(model.actions[a].id, static_cast<std::uint16_t>(a));
  }
  for (std::size_t i = 0; i < order.size(); ++i) {
    const learn::BtNode& n = *order[i];
    const std::string path = paths[i];
    rt::Node node{n.kind, 0, 0, n.arg};
    if (!n.children.empty()) {
      if (order.size() + n.children.size() > kMaxIndex) {
        fail("the tree has more than " + std::to_string(kMaxIndex) + " nodes");
      }
      node.first_child = static_cast<std::uint16_t>(order.size());
      node.child_count = static_cast<std::uint16_t>(n.children.size());
      for (std::size_t c = 0; c < n.children.size(); ++c) {
        order.push_back(&n.children[c]);
        paths.push_back(path + "/children/" + std::to_string(c));
      }
    }
    if (n.kind == learn::BtKind::Condition) {
      const auto f = std::find(model.features.begin(), model.features.end(), n.feature);
      if (f == model.features.end()) {
        fail(where(path, n) + ": unknown feature '" + n.feature + "'");
      }
      ConditionRow row{static_cast<std::uint16_t>(f - model.features.begin()), n.op,
                       n.op == learn::CompareOp::IsTrue ? 0.5 : n.threshold};
      if (!std::isfinite(row.threshold)) fail(where(path, n) + ": threshold is not finite");
      const std::uint16_t k = index_of(t.conditions, row);
      if (k == t.conditions.size()) t.conditions.push_back(row);
      node.arg = k;
    } else if (n.kind == learn::BtKind::Action) {
      const auto a = action_index.find(n.action);
      if (a == action_index.end()) fail(where(path, n) + ": unknown action '" + n.action + "'");
      node.arg = a->second;
    } else if (rt::arg_rule(n.kind) == rt::ArgRule::Unused) {
      node.arg = 0;  // kinds without an argument: keep the table canonical
    }
    t.nodes.push_back(node);
    t.node_names.push_back(n.name);
    t.node_paths.push_back(path);
  }
}

void flatten_actions(const learn::LearnedModel& model, Tables& t) {
  std::map<std::string, std::uint16_t> dmp_index;
  for (std::size_t d = 0; d < model.dmps.size(); ++d) {
    dmp_index.emplace(model.dmps[d].id, static_cast<std::uint16_t>(d));
  }
  for (const learn::ActionChain& a : model.actions) {
    if (a.dmps.empty()) fail("action '" + a.id + "' has no DMP");
    if (t.action_dmps.size() + a.dmps.size() > kMaxIndex) {
      fail("the action chains hold more than " + std::to_string(kMaxIndex) + " DMP references");
    }
    t.actions.push_back(rt::ActionSpec{static_cast<std::uint16_t>(t.action_dmps.size()),
                                       static_cast<std::uint16_t>(a.dmps.size())});
    for (const std::string& id : a.dmps) {
      const auto d = dmp_index.find(id);
      if (d == dmp_index.end()) fail("action '" + a.id + "': unknown DMP '" + id + "'");
      t.action_dmps.push_back(d->second);
    }
    t.action_ids.push_back(a.id);
  }
}

// One DMP's parameter block in learn::to_runtime's layout: goal, centres, widths, weights.
void flatten_dmp(const learn::DmpEntry& e, Tables& t) {
  const learn::DmpParams& p = e.params;
  const std::string what = "DMP '" + e.id + "'";
  if (p.pos_dims < 0 || p.pos_dims > rt::kMaxPosDims) {
    fail(what + ": " + std::to_string(p.pos_dims) +
         " position dimensions (the runtime carries 0.." + std::to_string(rt::kMaxPosDims) + ")");
  }
  if (p.n_basis < 1 || static_cast<std::size_t>(p.n_basis) > kMaxIndex) {
    fail(what + ": n_basis " + std::to_string(p.n_basis) + " not in 1.." +
         std::to_string(kMaxIndex));
  }
  const auto nb = static_cast<std::size_t>(p.n_basis);
  const std::size_t goal_size = static_cast<std::size_t>(p.pos_dims) + (p.has_orientation ? 4 : 0);
  if (p.goal.size() != goal_size || p.centres.size() != nb || p.widths.size() != nb ||
      p.weights.size() != static_cast<std::size_t>(p.dims()) * nb) {
    fail(what + ": parameter sizes do not match its dimensions and basis count");
  }
  if (t.params.size() + goal_size + (2 + static_cast<std::size_t>(p.dims())) * nb >
      std::numeric_limits<std::uint32_t>::max()) {
    fail("the parameter table is larger than 2^32 values");
  }
  DmpRow row;
  row.pos_dims = static_cast<std::uint8_t>(p.pos_dims);
  row.has_orientation = p.has_orientation;
  row.n_basis = static_cast<std::uint16_t>(nb);
  row.alpha = p.alpha;
  row.k = p.k;
  row.tau = p.tau;
  row.goal_offset = static_cast<std::uint32_t>(t.params.size());
  t.params.insert(t.params.end(), p.goal.begin(), p.goal.end());
  row.basis_offset = static_cast<std::uint32_t>(t.params.size());
  t.params.insert(t.params.end(), p.centres.begin(), p.centres.end());
  t.params.insert(t.params.end(), p.widths.begin(), p.widths.end());
  row.weight_offset = static_cast<std::uint32_t>(t.params.size());
  t.params.insert(t.params.end(), p.weights.begin(), p.weights.end());
  t.dmps.push_back(row);
  t.dmp_ids.push_back(e.id);
}

// model.json's feature-name map -> one debounce per feature index (0 where absent); empty when
// the map is, so the runtime skips the filter unless the repeat limit needs it.
void flatten_guards(const learn::LearnedModel& model, Tables& t) {
  const learn::RuntimeGuards& g = model.runtime;
  t.max_repeats = g.max_repeats;
  if (g.debounce_us.empty()) return;
  t.debounce_us.assign(t.features.size(), 0);
  for (const auto& [name, us] : g.debounce_us) {
    const auto it = std::find(t.features.begin(), t.features.end(), name);
    if (it == t.features.end()) fail("runtime.debounce_us names unknown feature '" + name + "'");
    t.debounce_us[static_cast<std::size_t>(it - t.features.begin())] = us;
  }
}

rt::Capacity exact_capacity(const Tables& t, std::size_t depth, std::uint16_t trace) {
  rt::Capacity c{};
  c.nodes = static_cast<std::uint16_t>(t.nodes.size());
  for (const DmpRow& d : t.dmps) {
    c.basis = std::max(c.basis, d.n_basis);
    c.pos_dims = std::max(c.pos_dims, d.pos_dims);
  }
  c.features = static_cast<std::uint16_t>(t.features.size());
  c.trace = trace;
  c.depth = static_cast<std::uint8_t>(depth);
  c.dmps = static_cast<std::uint16_t>(t.dmps.size());  // init() precomputes their start constants
  return c;
}

// Little-endian byte writer for the canonical serialisation that the hash runs over.
class Canonical {
 public:
  void u8(std::uint64_t v) { put(v, 1); }
  void u16(std::uint64_t v) { put(v, 2); }
  void u32(std::uint64_t v) { put(v, 4); }
  void f64(double v) {
    std::uint64_t bits = 0;
    static_assert(sizeof bits == sizeof v);
    std::memcpy(&bits, &v, sizeof bits);
    put(bits, 8);
  }
  void text(const std::string& s) {
    u32(s.size());
    bytes_.insert(bytes_.end(), s.begin(), s.end());
  }
  const std::string& bytes() const { return bytes_; }

 private:
  void put(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) bytes_.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
  }
  std::string bytes_;
};

bool float_positive_finite(double v) {
  const float f = static_cast<float>(v);
  return std::isfinite(f) && f > 0.0f;
}

}  // namespace

void check_float_rounding(const Tables& t) {
  for (const ConditionRow& c : t.conditions) {
    if (!std::isfinite(static_cast<float>(c.threshold))) {
      throw GenError("a condition threshold overflows float; generate double tables only");
    }
  }
  for (std::size_t d = 0; d < t.dmps.size(); ++d) {
    const DmpRow& r = t.dmps[d];
    const std::string what = "DMP '" + t.dmp_ids[d] + "'";
    if (!float_positive_finite(r.alpha) || !float_positive_finite(r.k) ||
        !float_positive_finite(r.tau)) {
      throw GenError(what + ": alpha, K or tau is not a positive finite float");
    }
    const std::size_t dims = r.pos_dims + (r.has_orientation ? 3u : 0u);
    const std::size_t goal = r.pos_dims + (r.has_orientation ? 4u : 0u);
    const std::size_t end = r.weight_offset + dims * r.n_basis;
    for (std::size_t i = r.goal_offset; i < r.goal_offset + goal; ++i) {
      if (!std::isfinite(static_cast<float>(t.params[i]))) {
        throw GenError(what + ": a goal value overflows float");
      }
    }
    for (std::size_t i = r.basis_offset; i < r.basis_offset + 2u * r.n_basis; ++i) {
      if (!float_positive_finite(t.params[i])) {
        throw GenError(what + ": a basis centre or width is not a positive finite float");
      }
    }
    for (std::size_t i = r.weight_offset; i < end; ++i) {
      if (!std::isfinite(static_cast<float>(t.params[i]))) {
        throw GenError(what + ": a weight overflows float");
      }
    }
    if (r.has_orientation) {
      float n2 = 0;
      for (std::size_t i = 0; i < 4; ++i) {
        const float q = static_cast<float>(t.params[r.goal_offset + r.pos_dims + i]);
        n2 += q * q;
      }
      if (std::fabs(std::sqrt(n2) - 1.0f) > 1e-3f) {
        throw GenError(what + ": the goal quaternion is not unit in float");
      }
    }
  }
}

std::uint64_t fnv1a64(const void* data, std::size_t size, std::uint64_t state) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) {
    state ^= p[i];
    state *= 0x100000001b3ull;
  }
  return state;
}

std::uint64_t model_hash(const Tables& t) {
  Canonical c;
  c.text("btdmp-tables-1");
  c.u16(t.nodes.size());
  for (const rt::Node& n : t.nodes) {
    c.u8(static_cast<std::uint8_t>(n.kind));
    c.u16(n.first_child);
    c.u16(n.child_count);
    c.u32(n.arg);
  }
  c.u16(t.conditions.size());
  for (const ConditionRow& k : t.conditions) {
    c.u16(k.feature);
    c.u8(static_cast<std::uint8_t>(k.op));
    c.f64(k.threshold);
  }
  c.u16(t.actions.size());
  for (const rt::ActionSpec& a : t.actions) {
    c.u16(a.first);
    c.u16(a.count);
  }
  c.u16(t.action_dmps.size());
  for (const std::uint16_t d : t.action_dmps) c.u16(d);
  c.u16(t.dmps.size());
  for (const DmpRow& d : t.dmps) {
    c.u8(d.pos_dims);
    c.u8(d.has_orientation ? 1 : 0);
    c.u16(d.n_basis);
    c.f64(d.alpha);
    c.f64(d.k);
    c.f64(d.tau);
    c.u32(d.goal_offset);
    c.u32(d.basis_offset);
    c.u32(d.weight_offset);
  }
  c.u32(t.params.size());
  for (const double v : t.params) c.f64(v);
  c.u16(t.features.size());
  for (const std::string& f : t.features) c.text(f);
  // Only when present, so that a model without guards keeps the hash it always had; the tag
  // keeps the serialisation unambiguous.
  if (!t.debounce_us.empty() || t.max_repeats != 0) {
    c.text("runtime-guards");
    c.u16(t.debounce_us.size());
    for (const std::uint32_t d : t.debounce_us) c.u32(d);
    c.u16(t.max_repeats);
  }
  return fnv1a64(c.bytes().data(), c.bytes().size());
}

RuntimeTables::RuntimeTables(const Tables& t, bool round_to_float)
    : nodes_(t.nodes),
      actions_(t.actions),
      action_dmps_(t.action_dmps),
      debounce_us_(t.debounce_us),
      capacity_(t.capacity) {
  const auto scalar = [round_to_float](double v) {
    return static_cast<rt::real>(round_to_float ? static_cast<double>(static_cast<float>(v)) : v);
  };
  for (const ConditionRow& c : t.conditions) {
    conditions_.push_back(rt::ConditionSpec{c.feature, c.op, scalar(c.threshold)});
  }
  for (const DmpRow& d : t.dmps) {
    dmps_.push_back(rt::DmpSpec{d.pos_dims, d.has_orientation, d.n_basis, scalar(d.alpha),
                                scalar(d.k), scalar(d.tau), d.goal_offset, d.basis_offset,
                                d.weight_offset});
  }
  for (const double v : t.params) params_.push_back(scalar(v));
  const auto ptr = [](const auto& v) { return v.empty() ? nullptr : v.data(); };
  model_ = rt::Model{ptr(nodes_),
                     static_cast<std::uint16_t>(nodes_.size()),
                     ptr(conditions_),
                     static_cast<std::uint16_t>(conditions_.size()),
                     ptr(actions_),
                     static_cast<std::uint16_t>(actions_.size()),
                     ptr(action_dmps_),
                     static_cast<std::uint16_t>(action_dmps_.size()),
                     ptr(dmps_),
                     static_cast<std::uint16_t>(dmps_.size()),
                     ptr(params_),
                     static_cast<std::uint32_t>(params_.size()),
                     static_cast<std::uint16_t>(t.features.size()),
                     t.hash,
                     ptr(debounce_us_),
                     t.max_repeats};
}

namespace {

std::string describe_node(const rt::ModelCheck& c, const Tables& t) {
  const rt::Node& n = t.nodes.at(c.index);
  learn::BtNode named;
  named.kind = n.kind;
  named.name = t.node_names.at(c.index);
  const std::string w = where(t.node_paths.at(c.index), named);
  const std::string count = std::to_string(n.child_count);
  switch (c.error) {
    case rt::ModelError::BadArity:  // the kind's arity rule, which validate() found broken
      switch (rt::arity(n.kind)) {
        case rt::Arity::Leaf:
          return w + ": a leaf has no children";
        case rt::Arity::One:
          return w + ": a decorator has exactly one child, not " + count;
        case rt::Arity::AtLeastOne:
          return w + ": no children";
      }
      return w + ": " + rt::to_string(c.error);
    case rt::ModelError::BadArgument:
      return w + ": " + rt::info(n.kind).port + " " + std::to_string(n.arg) + " " +
             learn::arg_rule_text(n.kind, n.child_count);
    case rt::ModelError::BadParallelThreshold:
      return w + ": success_count " + std::to_string(n.arg) + " not in 1.." + count;
    default:
      return w + ": " + rt::to_string(c.error);
  }
}

}  // namespace

std::string describe(const rt::ModelCheck& c, const Tables& t) {
  const auto id = [](const std::vector<std::string>& ids, std::uint32_t i) {
    return i < ids.size() ? " '" + ids[i] + "'" : std::string();
  };
  switch (c.table) {
    case rt::Table::Nodes:
      if (c.index < t.nodes.size()) return describe_node(c, t);
      break;
    case rt::Table::Dmps:
      if (c.error == rt::ModelError::MixedPoses && !t.dmp_ids.empty()) {
        return "DMP" + id(t.dmp_ids, c.index) + " commands a different pose than DMP" +
               id(t.dmp_ids, 0) + " (one controller drives one pose)";
      }
      return "DMP" + id(t.dmp_ids, c.index) + ": " + describe_error(c);
    case rt::Table::Actions:
      return "action" + id(t.action_ids, c.index) + ": " + describe_error(c);
    case rt::Table::Conditions:
      return "condition " + std::to_string(c.index) + ": " + describe_error(c);
    case rt::Table::Features:
      if (c.error == rt::ModelError::BadDebounce) {
        return "feature" + id(t.features, c.index) + ": debounce " + std::to_string(c.found) +
               " us above the limit " + std::to_string(c.allowed) + " us";
      }
      return "feature" + id(t.features, c.index) + ": " + describe_error(c);
    case rt::Table::Capacity:
    case rt::Table::None:
      break;
  }
  return describe_error(c);
}

std::string describe_error(const rt::ModelCheck& c) {
  if (c.error == rt::ModelError::CapacityExceeded) {
    return std::string("the model needs ") + std::to_string(c.found) + " " +
           rt::to_string(c.limit) + ", the capacity holds " + std::to_string(c.allowed) + " (" +
           std::to_string(c.found - c.allowed) + " over)";
  }
  return rt::to_string(c.error);
}

Tables flatten(const learn::LearnedModel& model, const FlattenOptions& options) {
  if (!model.bt) fail("the model has no behaviour tree (\"bt\"); learn or import one first");
  if (model.features.size() > rt::kMaxFeatures) {
    fail(std::to_string(model.features.size()) + " features (the runtime reads at most " +
         std::to_string(rt::kMaxFeatures) + ")");
  }
  if (model.actions.size() > kMaxIndex || model.dmps.size() > kMaxIndex) {
    fail("more than " + std::to_string(kMaxIndex) + " actions or DMPs");
  }
  const std::size_t depth = learn::tree_depth(*model.bt);
  if (depth > std::numeric_limits<std::uint8_t>::max()) {
    fail("the tree is " + std::to_string(depth) + " levels deep (the runtime allows 255)");
  }
  Tables t;
  t.features = model.features;
  flatten_tree(model, *model.bt, t);
  flatten_actions(model, t);
  for (const learn::DmpEntry& e : model.dmps) flatten_dmp(e, t);
  flatten_guards(model, t);
  t.capacity = exact_capacity(t, depth, options.trace);
  t.hash = model_hash(t);

  if constexpr (sizeof(rt::real) == sizeof(float)) check_float_rounding(t);  // a float build
  // The runtime's own rules, applied once; the message names the node, action or DMP.
  const RuntimeTables check(t);
  if (const rt::ModelCheck c = rt::validate(check.model(), t.capacity); !c.ok()) {
    fail(describe(c, t));
  }
  return t;
}

}  // namespace btdmp::gen
