#include "btdmp/rt/model.hpp"

#include <bit>
#include <cmath>

#include "btdmp/rt/dmp.hpp"
#include "dmp_internal.hpp"

namespace btdmp::rt {
namespace {

constexpr ModelCheck at(ModelError e, Table table, std::uint32_t index, std::uint32_t found = 0) {
  return ModelCheck{e, table, index, Limit::None, 0, found};
}
constexpr ModelCheck over(Limit limit, std::uint32_t allowed, std::uint32_t found,
                          Table table = Table::Capacity, std::uint32_t index = 0) {
  return ModelCheck{ModelError::CapacityExceeded, table, index, limit, allowed, found};
}

bool finite_range(const real* values, std::uint32_t count) {
  for (std::uint32_t i = 0; i < count; ++i) {
    if (!std::isfinite(values[i])) return false;
  }
  return true;
}

bool fits(std::uint32_t offset, std::uint32_t count, std::uint32_t size) {
  return offset <= size && count <= size - offset;
}

// Kind, arity, argument and references of node i (rules from vocabulary.hpp); `found` is the
// child count or the argument that broke the rule. Action indices are checked only with `actions`
// (validate_tree() leaves them to the motion layer).
ModelError check_node(const Model& m, const Node& n, bool actions, std::uint32_t& found) {
  found = n.child_count;
  if (!is_valid(n.kind)) return ModelError::BadKind;
  if (!arity_ok(n.kind, n.child_count)) return ModelError::BadArity;
  found = n.arg;
  if (!arg_ok(n.kind, n.arg, n.child_count)) {
    return n.kind == NodeKind::Parallel ? ModelError::BadParallelThreshold
                                        : ModelError::BadArgument;
  }
  if (n.kind == NodeKind::Condition) {
    if (n.arg >= m.condition_count) return ModelError::UnknownCondition;
    if (m.conditions[n.arg].feature >= m.feature_count) return ModelError::UnknownFeature;
  }
  if (actions && n.kind == NodeKind::Action && n.arg >= m.action_count) {
    return ModelError::UnknownAction;
  }
  return ModelError::Ok;
}

// Breadth-first storage: the children of successive nodes follow one another, so every node but
// the root is the child of exactly one earlier node (no cycles, no sharing). Levels are contiguous,
// which gives the depth without any per-node memory.
ModelCheck check_tree(const Model& m, const Capacity& cap, bool actions) {
  std::uint32_t expected_next = 1;
  std::uint32_t level_end = 1;  // one past the last node of the level being scanned
  std::uint32_t depth = 1;
  for (std::uint32_t i = 0; i < m.node_count; ++i) {
    if (i == level_end) {
      level_end = expected_next;
      ++depth;
    }
    const Node& n = m.nodes[i];
    std::uint32_t found = 0;
    if (const ModelError e = check_node(m, n, actions, found); e != ModelError::Ok) {
      return at(e, Table::Nodes, i, found);
    }
    if (n.child_count == 0) continue;
    if (n.first_child >= m.node_count || n.child_count > m.node_count - n.first_child) {
      return at(ModelError::ChildOutOfRange, Table::Nodes, i);
    }
    if (n.first_child != expected_next) return at(ModelError::NotATree, Table::Nodes, i);
    expected_next = n.first_child + n.child_count;
  }
  if (expected_next != m.node_count) {
    return at(ModelError::NotATree, Table::Nodes, expected_next < m.node_count ? expected_next : 0);
  }
  if (depth > cap.depth) return over(Limit::Depth, cap.depth, depth);
  return {};
}

ModelCheck check_conditions(const Model& m) {
  for (std::uint16_t c = 0; c < m.condition_count; ++c) {
    const ConditionSpec& spec = m.conditions[c];
    if (!is_valid(spec.op)) {
      return at(ModelError::BadCompareOp, Table::Conditions, c, static_cast<std::uint8_t>(spec.op));
    }
    if (spec.feature >= m.feature_count)
      return at(ModelError::UnknownFeature, Table::Conditions, c);
    if (!std::isfinite(spec.threshold)) return at(ModelError::NonFiniteParam, Table::Conditions, c);
  }
  return {};
}

ModelCheck check_actions(const Model& m) {
  for (std::uint16_t a = 0; a < m.action_count; ++a) {
    const ActionSpec& act = m.actions[a];
    if (act.count == 0 || !fits(act.first, act.count, m.action_dmp_count)) {
      return at(ModelError::UnknownDmp, Table::Actions, a);
    }
    for (std::uint16_t k = 0; k < act.count; ++k) {
      if (m.action_dmps[act.first + k] >= m.dmp_count) {
        return at(ModelError::UnknownDmp, Table::Actions, a);
      }
    }
  }
  return {};
}

ModelError check_basis(const real* c, const real* h, std::uint32_t n) {
  for (std::uint32_t i = 0; i < n; ++i) {
    if (!(c[i] > 0) || c[i] > 1 || !(h[i] > 0)) return ModelError::BadBasis;
    if (i > 0 && c[i] > c[i - 1]) return ModelError::BadBasis;
  }
  return ModelError::Ok;
}

ModelError check_dmp(const Model& m, const DmpSpec& d) {
  const std::uint32_t n = d.n_basis;
  const std::uint32_t weight_dims = d.pos_dims + (d.has_orientation ? 3u : 0u);
  const std::uint32_t goal_count = d.pos_dims + (d.has_orientation ? 4u : 0u);
  if (n == 0 || weight_dims == 0) return ModelError::BadDmpConstant;
  if (!std::isfinite(d.alpha) || !std::isfinite(d.k) || !std::isfinite(d.tau)) {
    return ModelError::NonFiniteParam;
  }
  if (!(d.alpha > 0) || !(d.k > 0) || !(d.tau > 0)) return ModelError::BadDmpConstant;
  if (!fits(d.goal_offset, goal_count, m.param_count) ||
      !fits(d.basis_offset, 2 * n, m.param_count) ||
      !fits(d.weight_offset, weight_dims * n, m.param_count)) {
    return ModelError::ParamOutOfRange;
  }
  const real* p = m.params;
  if (!finite_range(p + d.goal_offset, goal_count) || !finite_range(p + d.basis_offset, 2 * n) ||
      !finite_range(p + d.weight_offset, weight_dims * n)) {
    return ModelError::NonFiniteParam;
  }
  if (const ModelError e = check_basis(p + d.basis_offset, p + d.basis_offset + n, n);
      e != ModelError::Ok) {
    return e;
  }
  if (d.has_orientation) {
    const real* q = p + d.goal_offset + d.pos_dims;
    const real norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (std::fabs(norm - real(1)) > real(1e-3)) return ModelError::NonUnitQuaternionGoal;
  }
  return ModelError::Ok;
}

ModelCheck check_dmps(const Model& m, const Capacity& cap) {
  for (std::uint16_t d = 0; d < m.dmp_count; ++d) {
    const DmpSpec& spec = m.dmps[d];
    if (spec.n_basis > cap.basis)
      return over(Limit::Basis, cap.basis, spec.n_basis, Table::Dmps, d);
    if (spec.pos_dims > cap.pos_dims) {
      return over(Limit::PosDims, cap.pos_dims, spec.pos_dims, Table::Dmps, d);
    }
    if (const ModelError e = check_dmp(m, spec); e != ModelError::Ok) return at(e, Table::Dmps, d);
    // One controller commands one pose: every DMP must drive the same dimensions.
    if (spec.pos_dims != m.dmps[0].pos_dims || spec.has_orientation != m.dmps[0].has_orientation) {
      return at(ModelError::MixedPoses, Table::Dmps, d);
    }
  }
  return {};
}

// Generated start constants (Model::dmp_constants): the step reads the bases in their windows and
// copies the rest, so each entry must name its DMP, hold finite numbers and keep both windows
// within n_basis. Whether they equal dmp_prepare()'s is the generator's test (tests/codegen).
bool window_ok(std::uint16_t lo, std::uint16_t hi, std::uint16_t n) {
  return lo < hi && hi <= n;
}

// A unit goal, when the table has one, is the model's goal as a start would normalise it (bit for
// bit): a prepared start takes it instead of the goal.
bool unit_goal_ok(const DmpConstants& k, const DmpSpec& spec, const real* params) {
  if (!k.goal_ready) return true;
  real q[4];
  if (!spec.has_orientation ||
      !detail::unit_quaternion(params + spec.goal_offset + spec.pos_dims, q)) {
    return false;
  }
  for (int i = 0; i < 4; ++i) {
    if (std::bit_cast<detail::Bits>(q[i]) != std::bit_cast<detail::Bits>(k.q_goal[i])) return false;
  }
  return true;
}

bool constants_ok(const DmpConstants& k, const DmpSpec& spec, const real* params) {
  const std::uint8_t dims = dmp_dim_count(spec);
  const real scalars[] = {k.tau_scale, k.dt,        k.tau,       k.inv_tau, k.d,
                          k.phi[0],    k.phi[1],    k.phi[2],    k.phi[3],  k.gamma0[0],
                          k.gamma0[1], k.gamma1[0], k.gamma1[1], k.s_decay, k.phase_rate,
                          k.inv_sum,   k.inv_sum1};
  return k.spec == &spec && window_ok(k.basis_lo, k.basis_hi, spec.n_basis) &&
         window_ok(k.basis_lo1, k.basis_hi1, spec.n_basis) &&
         finite_range(scalars, sizeof scalars / sizeof scalars[0]) && finite_range(k.acc, dims) &&
         finite_range(k.acc1, dims) && unit_goal_ok(k, spec, params);
}

ModelCheck check_start_constants(const Model& m) {
  if (m.dmp_constants == nullptr) return {};
  for (std::uint16_t d = 0; d < m.dmp_count; ++d) {
    if (!constants_ok(m.dmp_constants[d], m.dmps[d], m.params)) {
      return at(ModelError::BadStartConstants, Table::Dmps, d);
    }
  }
  return {};
}

// Debounce times: found = the offending value, allowed = kMaxDebounceUs.
ModelCheck check_debounce(const Model& m) {
  if (m.debounce_us == nullptr) return {};
  for (std::uint16_t f = 0; f < m.feature_count; ++f) {
    if (m.debounce_us[f] > kMaxDebounceUs) {
      return ModelCheck{ModelError::BadDebounce, Table::Features, f, Limit::None,
                        kMaxDebounceUs,          m.debounce_us[f]};
    }
  }
  return {};
}

// Null tables, the node count, the feature count and the capacity itself.
ModelCheck check_shape(const Model& m, const Capacity& cap, bool motion) {
  if (m.node_count == 0) return at(ModelError::EmptyTree, Table::Nodes, 0);
  if (m.nodes == nullptr || (m.condition_count && !m.conditions)) {
    return at(ModelError::NullTable, m.nodes == nullptr ? Table::Nodes : Table::Conditions, 0);
  }
  if (motion && ((m.action_count && !m.actions) || (m.action_dmp_count && !m.action_dmps) ||
                 (m.dmp_count && !m.dmps) || (m.param_count && !m.params))) {
    return at(ModelError::NullTable, m.action_count && !m.actions ? Table::Actions : Table::Dmps,
              0);
  }
  if (cap.pos_dims > kMaxPosDims) return over(Limit::PosDims, kMaxPosDims, cap.pos_dims);
  if (cap.features > kMaxFeatures) return over(Limit::Features, kMaxFeatures, cap.features);
  if (m.node_count > cap.nodes) return over(Limit::Nodes, cap.nodes, m.node_count);
  if (m.feature_count > cap.features) return over(Limit::Features, cap.features, m.feature_count);
  return {};
}

}  // namespace

ModelCheck validate_tree(const Model& m, const Capacity& cap) {
  if (const ModelCheck c = check_shape(m, cap, false); !c.ok()) return c;
  if (const ModelCheck c = check_tree(m, cap, false); !c.ok()) return c;
  return check_conditions(m);
}

ModelCheck validate(const Model& m, const Capacity& cap) {
  if (const ModelCheck c = check_shape(m, cap, true); !c.ok()) return c;
  if (const ModelCheck c = check_tree(m, cap, true); !c.ok()) return c;
  if (const ModelCheck c = check_actions(m); !c.ok()) return c;
  if (const ModelCheck c = check_conditions(m); !c.ok()) return c;
  if (const ModelCheck c = check_debounce(m); !c.ok()) return c;
  if (const ModelCheck c = check_dmps(m, cap); !c.ok()) return c;
  return check_start_constants(m);
}

Capacity required_capacity(const Model& m) {
  Capacity cap{m.node_count, 0, 0, m.feature_count, 0, 0};
  // Breadth-first levels, as check_tree walks them.
  std::uint32_t expected_next = 1;
  std::uint32_t level_end = 0;
  for (std::uint32_t i = 0; i < m.node_count && m.nodes != nullptr; ++i) {
    if (i == level_end) {
      level_end = expected_next;
      if (cap.depth < 255) ++cap.depth;
    }
    const Node& n = m.nodes[i];
    if (n.child_count > 0) expected_next = n.first_child + n.child_count;
  }
  for (std::uint16_t d = 0; d < m.dmp_count && m.dmps != nullptr; ++d) {
    if (m.dmps[d].n_basis > cap.basis) cap.basis = m.dmps[d].n_basis;
    if (m.dmps[d].pos_dims > cap.pos_dims) cap.pos_dims = m.dmps[d].pos_dims;
  }
  return cap;
}

const char* to_string(ModelError e) {
  switch (e) {
    case ModelError::Ok:
      return "ok";
    case ModelError::NullTable:
      return "a table pointer is null while its count is non-zero";
    case ModelError::EmptyTree:
      return "the tree has no nodes";
    case ModelError::CapacityExceeded:
      return "the model needs more than the runtime capacity";
    case ModelError::ChildOutOfRange:
      return "child index out of range";
    case ModelError::NotATree:
      return "node table is not a breadth-first tree";
    case ModelError::BadArity:
      return "node has the wrong number of children for its kind";
    case ModelError::BadParallelThreshold:
      return "parallel threshold is 0 or above child count";
    case ModelError::UnknownCondition:
      return "condition index out of range";
    case ModelError::UnknownAction:
      return "action index out of range";
    case ModelError::UnknownDmp:
      return "action chain is empty or names an unknown DMP";
    case ModelError::UnknownFeature:
      return "condition reads an unknown feature";
    case ModelError::ParamOutOfRange:
      return "DMP parameter offsets run past the parameter table";
    case ModelError::NonFiniteParam:
      return "NaN or Inf in a model parameter";
    case ModelError::BadDmpConstant:
      return "DMP alpha, K or tau not positive, or no basis/dims";
    case ModelError::BadBasis:
      return "DMP centres not non-increasing in (0,1] or width <= 0";
    case ModelError::NonUnitQuaternionGoal:
      return "DMP orientation goal is not a unit quaternion";
    case ModelError::MixedPoses:
      return "DMPs command different pose dimensions";
    case ModelError::BadDebounce:
      return "feature debounce time above the limit";
    case ModelError::BadStartConstants:
      return "DMP start constants not for this DMP, not finite, or with a window past its bases";
    case ModelError::BadKind:
      return "node kind is none of the vocabulary's";
    case ModelError::BadArgument:
      return "node argument breaks its kind's rule";
    case ModelError::BadCompareOp:
      return "condition compare op is none of the vocabulary's";
  }
  return "unknown model error";
}

const char* to_string(Table t) {
  switch (t) {
    case Table::None:
      return "model";
    case Table::Nodes:
      return "node";
    case Table::Conditions:
      return "condition";
    case Table::Actions:
      return "action";
    case Table::Dmps:
      return "dmp";
    case Table::Capacity:
      return "capacity";
    case Table::Features:
      return "feature";
  }
  return "?";
}

const char* to_string(Limit l) {
  switch (l) {
    case Limit::None:
      return "none";
    case Limit::Nodes:
      return "nodes";
    case Limit::Depth:
      return "depth";
    case Limit::Basis:
      return "basis";
    case Limit::PosDims:
      return "pos_dims";
    case Limit::Features:
      return "features";
  }
  return "?";
}

}  // namespace btdmp::rt
