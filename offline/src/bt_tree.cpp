// BtNode helpers: BehaviorTree.CPP v4 names, size measures and the model.json form of a tree.
#include "btdmp/learn/bt_tree.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string_view>
#include <utility>

#include <nlohmann/json.hpp>

namespace btdmp::learn {
namespace {

// The JSON key that carries BtNode::arg for a kind (BehaviorTree.CPP's port names), or null.
const char* arg_key(BtKind k) {
  return rt::info(k).port;
}

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::invalid_argument("bt node " + (path.empty() ? std::string("/") : path) + ": " + what);
}

const nlohmann::json& require(const nlohmann::json& j, const char* key, const std::string& path) {
  const auto it = j.find(key);
  if (it == j.end()) {
    fail(path, std::string("missing field '") + key + "'");
  }
  return *it;
}

std::string require_string(const nlohmann::json& j, const char* key, const std::string& path) {
  const auto& v = require(j, key, path);
  if (!v.is_string()) {
    fail(path, std::string("field '") + key + "' must be a string");
  }
  std::string s = v.get<std::string>();
  if (s.empty()) {
    fail(path, std::string("field '") + key + "' must not be empty");
  }
  return s;
}

CompareOp op_from_string(const std::string& name, const std::string& path) {
  CompareOp op = CompareOp::IsTrue;
  if (!rt::op_from_name(name.c_str(), op)) {
    fail(path,
         "field 'op': unknown comparison '" + name + "' (expected " + compare_op_choices() + ")");
  }
  return op;
}

void read_node(const nlohmann::json& j, BtNode& node, const std::string& path);

}  // namespace

std::string compare_op_choices() {
  std::string s;
  for (std::uint8_t k = 0; k < rt::kCompareOpCount; ++k) {
    if (k > 0) s += k + 1 == rt::kCompareOpCount ? " or " : ", ";
    s += rt::kCompareOpNames[k];
  }
  return s;
}

std::string arg_rule_text(BtKind kind, std::size_t child_count) {
  switch (rt::arg_rule(kind)) {
    case rt::ArgRule::ParallelM:
      return "must be in 1.." + std::to_string(child_count);
    case rt::ArgRule::Attempts:
      return "must be at least 1";
    case rt::ArgRule::Milliseconds:
      return "must be at most " + std::to_string(rt::kMaxTimeoutMs);
    case rt::ArgRule::Unused:
    case rt::ArgRule::ConditionIndex:
    case rt::ArgRule::ActionIndex:
      break;
  }
  return "takes no argument";
}

namespace {

// The children, with the arity and argument rules of the runtime's vocabulary.
void read_children(const nlohmann::json& j, BtNode& node, const std::string& path) {
  const auto it = j.find("children");
  const bool leaf = rt::is_leaf(node.kind);
  if (it == j.end()) {
    if (!leaf) fail(path, std::string("field 'children': missing for ") + to_string(node.kind));
    return;
  }
  if (!it->is_array()) fail(path, "field 'children' must be an array");
  if (!rt::arity_ok(node.kind, static_cast<std::uint32_t>(it->size()))) {
    const char* rule = leaf                          ? " has no children"
                       : rt::is_decorator(node.kind) ? " has exactly one child, not "
                                                     : " needs children";
    fail(path, std::string("field 'children': a ") + to_string(node.kind) + rule +
                   (rt::is_decorator(node.kind) ? std::to_string(it->size()) : ""));
  }
  node.children.resize(it->size());
  for (std::size_t i = 0; i < it->size(); ++i) {
    read_node((*it)[i], node.children[i], path + "/children/" + std::to_string(i));
  }
  const auto count = static_cast<std::uint32_t>(node.children.size());
  if (!rt::arg_ok(node.kind, node.arg, count)) {
    fail(path,
         std::string("field '") + arg_key(node.kind) + "': " + arg_rule_text(node.kind, count));
  }
}

void read_node(const nlohmann::json& j, BtNode& node, const std::string& path) {
  if (!j.is_object()) {
    fail(path, "must be an object");
  }
  const auto& kind = require(j, "kind", path);
  if (!kind.is_string()) {
    fail(path, "field 'kind' must be a string");
  }
  node = BtNode{};
  try {
    node.kind = bt_kind_from_string(kind.get<std::string>());
  } catch (const std::invalid_argument& e) {
    fail(path, std::string("field 'kind': ") + e.what());
  }
  if (const auto it = j.find("name"); it != j.end()) {
    if (!it->is_string()) {
      fail(path, "field 'name' must be a string");
    }
    node.name = it->get<std::string>();
  }
  if (const char* key = arg_key(node.kind)) {
    const auto& arg = require(j, key, path);
    if (!arg.is_number_integer() || arg.get<std::int64_t>() < 0 ||
        arg.get<std::int64_t>() > std::int64_t{0xFFFFFFFF}) {
      fail(path, std::string("field '") + key + "' must be a non-negative integer");
    }
    node.arg = arg.get<std::uint32_t>();
  }
  if (node.kind == BtKind::Condition) {
    node.feature = require_string(j, "feature", path);
    node.op = op_from_string(require_string(j, "op", path), path);
    if (node.op != CompareOp::IsTrue) {
      const auto& t = require(j, "threshold", path);
      if (!t.is_number()) {
        fail(path, "field 'threshold' must be a number");
      }
      node.threshold = t.get<double>();
    }
  } else if (node.kind == BtKind::Action) {
    node.action = require_string(j, "action", path);
  }

  read_children(j, node, path);
}

}  // namespace

BtKind bt_kind_from_string(const std::string& name) {
  BtKind kind = BtKind::Sequence;
  if (!rt::kind_from_name(name.c_str(), kind)) {
    throw std::invalid_argument("unknown behaviour-tree node kind '" + name + "'");
  }
  return kind;
}

std::size_t count_nodes(const BtNode& root) {
  std::size_t n = 1;
  for (const auto& c : root.children) {
    n += count_nodes(c);
  }
  return n;
}

std::size_t tree_depth(const BtNode& root) {
  std::size_t deepest = 0;
  for (const auto& c : root.children) {
    deepest = std::max(deepest, tree_depth(c));
  }
  return deepest + 1;
}

void to_json(nlohmann::json& j, const BtNode& node) {
  j = nlohmann::json::object();
  j["kind"] = to_string(node.kind);
  if (!node.name.empty()) {
    j["name"] = node.name;
  }
  if (const char* key = arg_key(node.kind)) {
    j[key] = node.arg;
  }
  if (node.kind == BtKind::Condition) {
    j["feature"] = node.feature;
    j["op"] = to_string(node.op);
    if (node.op != CompareOp::IsTrue) {
      j["threshold"] = node.threshold;
    }
  } else if (node.kind == BtKind::Action) {
    j["action"] = node.action;
  } else {
    j["children"] = nlohmann::json::array();
    for (const auto& c : node.children) {
      nlohmann::json cj;
      to_json(cj, c);
      j["children"].push_back(std::move(cj));
    }
  }
}

void from_json(const nlohmann::json& j, BtNode& node) {
  read_node(j, node, "");
}

}  // namespace btdmp::learn
