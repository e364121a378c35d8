// Small builders for hand-written BtNode trees in tests.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "btdmp/learn/bt_tree.hpp"

namespace btdmp::learn::test {

inline BtNode act(const std::string& action) {
  BtNode n;
  n.kind = BtKind::Action;
  n.action = action;
  return n;
}

inline BtNode cond(const std::string& feature, CompareOp op = CompareOp::IsTrue,
                   double threshold = 0.5) {
  BtNode n;
  n.kind = BtKind::Condition;
  n.feature = feature;
  n.op = op;
  n.threshold = threshold;
  return n;
}

inline BtNode with(BtKind kind, std::vector<BtNode> children, std::uint32_t arg = 0) {
  BtNode n;
  n.kind = kind;
  n.children = std::move(children);
  n.arg = arg;
  return n;
}

}  // namespace btdmp::learn::test
