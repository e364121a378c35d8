// Test rig for the behaviour-tree executor: wraps a small const node table (or a nested
// description, tests/support/bt_builder.hpp) in a tree-only Model (validate_tree(): no DMPs or
// action table needed), plays the motion layer's side of the slot protocol with slot_poll(),
// and checks hand-computed tick tables.
#pragma once

#include <catch2/catch.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "bt_builder.hpp"
#include "btdmp/rt/bt.hpp"
#include "btdmp/rt/model.hpp"
#include "btdmp/rt/slot.hpp"
#include "btdmp/rt/trace.hpp"

namespace bt_test {

using btdmp::rt::ActionSlot;
using btdmp::rt::CompareOp;
using btdmp::rt::ConditionSpec;
using btdmp::rt::kNoAction;
using btdmp::rt::Model;
using btdmp::rt::ModelError;
using btdmp::rt::Node;
using btdmp::rt::NodeKind;
using btdmp::rt::NodeState;
using btdmp::rt::real;
using btdmp::rt::Status;
using btdmp::rt::TickContext;
using btdmp::rt::TraceEvent;
using btdmp::rt::TraceKind;

inline constexpr int kMaxNodes = 32;
inline constexpr int kFeatures = 8;

// Condition k is "feature k is true"; tests index conditions and features alike.
inline constexpr ConditionSpec kBoolConditions[kFeatures] = {
    {0, CompareOp::IsTrue, 0}, {1, CompareOp::IsTrue, 0}, {2, CompareOp::IsTrue, 0},
    {3, CompareOp::IsTrue, 0}, {4, CompareOp::IsTrue, 0}, {5, CompareOp::IsTrue, 0},
    {6, CompareOp::IsTrue, 0}, {7, CompareOp::IsTrue, 0}};

inline constexpr btdmp::rt::Capacity kCapacity = {kMaxNodes, 1, 1, kFeatures, 0, 8};

inline char to_char(Status s) {
  switch (s) {
    case Status::Idle:
      return 'I';
    case Status::Running:
      return 'R';
    case Status::Success:
      return 'S';
    case Status::Failure:
      return 'F';
  }
  return '?';
}

// One tick of a hand-computed table.
struct Row {
  const char* features;  // one '0'/'1' per feature, from feature 0; missing features stay 0
  char motion;         // before the tick the playing chain ends: 'S' success, 'F' failure, '.' not
  const char* expect;  // status of every node after the tick, node 0 first: I R S F
  int requested;       // slot.requested after the tick, -1 = kNoAction
  int started;         // action the motion layer starts after the tick, -1 = none
};

class Rig {
 public:
  template <std::size_t N>
  explicit Rig(const Node (&nodes)[N], const ConditionSpec* conditions = kBoolConditions,
               std::uint16_t condition_count = kFeatures)
      : Rig(nodes, static_cast<std::uint16_t>(N), conditions, condition_count) {
    static_assert(N <= kMaxNodes);
  }

  Rig(const Node* nodes, std::uint16_t node_count,
      const ConditionSpec* conditions = kBoolConditions,
      std::uint16_t condition_count = kFeatures) {
    init(nodes, node_count, conditions, condition_count);
  }

  // A nested description, e.g. "ReactiveFallback(Parallel:2(A1, C0), A2)"; Cn reads feature n.
  explicit Rig(const std::string& description)
      : owned_(btdmp::test::breadth_first(btdmp::test::parse_tree(description))) {
    init(owned_.data(), static_cast<std::uint16_t>(owned_.size()), kBoolConditions, kFeatures);
  }

  Rig(const Rig&) = delete;
  Rig& operator=(const Rig&) = delete;

  const Model& model() const { return model_; }
  const std::vector<Node>& owned_nodes() const { return owned_; }
  NodeState* states() { return states_.data(); }
  TickContext context() {
    return TickContext{features_.data(), now_ms, cycle, &slot, use_trace ? &trace_.log : nullptr};
  }

  // One controller cycle: tick the tree, then let the motion layer react to the slot.
  Status step() {
    const Status root = use_memo
                            ? btdmp::rt::tick_memo(model_, states_.data(), context(), memo.memo)
                            : btdmp::rt::tick(model_, states_.data(), context());
    last_command = btdmp::rt::slot_poll(slot);
    last_started = last_command.event == btdmp::rt::SlotEvent::Start ? last_command.action : -1;
    ++cycle;
    now_ms += 10;
    return root;
  }

  // The playing chain ends (the motion layer's job; a no-op when nothing plays).
  void finish(Status s) { btdmp::rt::slot_finish(slot, s); }

  void halt() { btdmp::rt::halt(model_, states_.data(), context()); }

  void set_features(const char* bits) {
    features_.fill(0);
    for (int i = 0; i < kFeatures && bits[i] != '\0'; ++i) {
      features_[i] = bits[i] == '1' ? 1 : 0;
    }
  }
  void set_feature(int i, real v) { features_[i] = v; }

  std::string statuses() const {
    std::string s;
    for (std::uint16_t i = 0; i < model_.node_count; ++i) {
      s += to_char(states_[i].status);
    }
    return s;
  }
  int requested() const { return slot.requested == kNoAction ? -1 : slot.requested; }

  std::vector<TraceEvent> events() const {
    std::vector<TraceEvent> out;
    for (std::uint16_t i = 0; i < trace_.log.size(); ++i) {
      out.push_back(trace_.log.at(i));
    }
    return out;
  }
  void clear_trace() { trace_.log.clear(); }
  const btdmp::rt::TraceLog& trace() const { return trace_.log; }

  // Runs a table tick by tick; the failing tick is named in the report.
  template <std::size_t N>
  void run(const Row (&rows)[N]) {
    for (std::size_t t = 0; t < N; ++t) {
      const Row& r = rows[t];
      INFO("tick " << t << " (features " << r.features << ", motion " << r.motion << ")");
      set_features(r.features);
      if (r.motion == 'S') {
        finish(Status::Success);
      }
      if (r.motion == 'F') {
        finish(Status::Failure);
      }
      const Status root = step();
      CHECK(statuses() == r.expect);
      CHECK(to_char(root) == r.expect[0]);
      CHECK(requested() == r.requested);
      CHECK(last_started == r.started);
    }
  }

  ActionSlot slot{};
  std::uint32_t now_ms = 0;
  std::uint32_t cycle = 0;
  bool use_trace = true;
  bool use_memo = false;  // tick with tick_memo()
  btdmp::rt::TickMemoStorage<kMaxNodes> memo;
  int last_started = -1;
  btdmp::rt::SlotCommand last_command{};

 private:
  // A tree-only Model: no actions, DMPs or parameters (validate_tree()).
  void init(const Node* nodes, std::uint16_t node_count, const ConditionSpec* conditions,
            std::uint16_t condition_count) {
    REQUIRE(node_count <= kMaxNodes);
    model_ = Model{nodes, node_count, conditions, condition_count, nullptr, 0,         nullptr,
                   0,     nullptr,    0,          nullptr,         0,       kFeatures, 0};
    REQUIRE(btdmp::rt::validate_tree(model_, kCapacity) == ModelError::Ok);
    btdmp::rt::reset(model_, states_.data());
  }

  std::vector<Node> owned_;  // the table built from a description
  Model model_{};
  std::array<NodeState, kMaxNodes> states_{};
  std::array<real, kFeatures> features_{};
  btdmp::rt::Trace<512> trace_;
};

}  // namespace bt_test
