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

constexpr std::array<std::pair<BtKind, const char*>, 11> kKindNames{{
    {BtKind::Sequence, "Sequence"},
    {BtKind::Fallback, "Fallback"},
    {BtKind::Parallel, "Parallel"},
    {BtKind::ReactiveSequence, "ReactiveSequence"},
    {BtKind::ReactiveFallback, "ReactiveFallback"},
    {BtKind::SequenceWithMemory, "SequenceWithMemory"},
    {BtKind::Inverter, "Inverter"},
    {BtKind::RetryUntilSuccessful, "RetryUntilSuccessful"},
    {BtKind::Timeout, "Timeout"},
    {BtKind::Condition, "Condition"},
    {BtKind::Action, "Action"},
}};

constexpr std::array<std::pair<CompareOp, const char*>, 3> kOpNames{{
    {CompareOp::IsTrue, "IsTrue"},
    {CompareOp::LessEq, "LessEq"},
    {CompareOp::Greater, "Greater"},
}};

bool is_composite(BtKind k) {
  return k == BtKind::Sequence || k == BtKind::Fallback || k == BtKind::Parallel ||
         k == BtKind::ReactiveSequence || k == BtKind::ReactiveFallback ||
         k == BtKind::SequenceWithMemory;
}

bool is_decorator(BtKind k) {
  return k == BtKind::Inverter || k == BtKind::RetryUntilSuccessful || k == BtKind::Timeout;
}

// The JSON key that carries BtNode::arg for a kind (BehaviorTree.CPP's port names), or null.
const char* arg_key(BtKind k) {
  switch (k) {
    case BtKind::Parallel:
      return "success_count";
    case BtKind::RetryUntilSuccessful:
      return "num_attempts";
    case BtKind::Timeout:
      return "msec";
    default:
      return nullptr;
  }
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
  for (const auto& [op, text] : kOpNames) {
    if (name == text) {
      return op;
    }
  }
  fail(path, "field 'op': unknown comparison '" + name + "' (expected IsTrue, LessEq or Greater)");
}

const char* op_name(CompareOp op) {
  for (const auto& [o, text] : kOpNames) {
    if (o == op) {
      return text;
    }
  }
  return "?";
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

  const auto it = j.find("children");
  const bool leaf = node.kind == BtKind::Condition || node.kind == BtKind::Action;
  if (it == j.end()) {
    if (!leaf) {
      fail(path, std::string("field 'children': missing for ") + to_string(node.kind));
    }
    return;
  }
  if (!it->is_array()) {
    fail(path, "field 'children' must be an array");
  }
  if (leaf && !it->empty()) {
    fail(path, std::string("field 'children': a ") + to_string(node.kind) + " has no children");
  }
  if (is_composite(node.kind) && it->empty()) {
    fail(path, std::string("field 'children': a ") + to_string(node.kind) + " needs children");
  }
  if (is_decorator(node.kind) && it->size() != 1) {
    fail(path, std::string("field 'children': a ") + to_string(node.kind) +
                   " has exactly one child, not " + std::to_string(it->size()));
  }
  node.children.resize(it->size());
  for (std::size_t i = 0; i < it->size(); ++i) {
    read_node((*it)[i], node.children[i], path + "/children/" + std::to_string(i));
  }
  if (node.kind == BtKind::Parallel && (node.arg == 0 || node.arg > node.children.size())) {
    fail(path, "field 'success_count': must be in 1.." + std::to_string(node.children.size()));
  }
}

}  // namespace

const char* to_string(BtKind kind) {
  for (const auto& [k, name] : kKindNames) {
    if (k == kind) {
      return name;
    }
  }
  return "?";
}

BtKind bt_kind_from_string(const std::string& name) {
  for (const auto& [k, text] : kKindNames) {
    if (name == text) {
      return k;
    }
  }
  throw std::invalid_argument("unknown behaviour-tree node kind '" + name + "'");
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
    j["op"] = op_name(node.op);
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
