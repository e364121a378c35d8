// Differential test: the table interpreter against an independent, object-per-node executor
// written the way BehaviorTree.CPP v4 structures its nodes (member cursors and counters,
// onStart only from IDLE, resetChildren()/haltChild() resetting every sibling to IDLE), with the
// deliberate differences of docs/bt-semantics.md (Retry retries next tick; Parallel fails once
// M successes are impossible; time-stamped Timeout). Random trees, features, motion outcomes
// and halts; both must agree every tick on the root status, the motion slot and the set of
// Running nodes.
#include <memory>
#include <random>
#include <sstream>

#include "test_bt_rig.hpp"

namespace bt_test {
namespace {

struct RefWorld {
  const real* features = nullptr;
  std::uint32_t now_ms = 0;
  ActionSlot slot{};
};

class RefNode {
 public:
  virtual ~RefNode() = default;
  Status execute() {
    status = tick();
    return status;
  }
  void halt_node() {
    on_halt();
    status = Status::Idle;
  }
  Status status = Status::Idle;
  std::vector<RefNode*> children;

 protected:
  virtual Status tick() = 0;
  virtual void on_halt() { reset_children(); }
  void halt_child(std::size_t i) {
    if (children[i]->status == Status::Running) {
      children[i]->halt_node();
    }
    children[i]->status = Status::Idle;
  }
  void reset_children() {
    for (std::size_t i = 0; i < children.size(); ++i) {
      halt_child(i);
    }
  }
};

class RefSequence : public RefNode {  // Fallback with stop = Success
 public:
  explicit RefSequence(Status stop) : stop_(stop) {}

 private:
  Status tick() override {
    while (idx_ < children.size()) {
      const Status s = children[idx_]->execute();
      if (s == Status::Running) {
        return s;
      }
      if (s == stop_) {
        reset_children();
        idx_ = 0;
        return s;
      }
      ++idx_;
    }
    reset_children();
    idx_ = 0;
    return stop_ == Status::Failure ? Status::Success : Status::Failure;
  }
  void on_halt() override {
    idx_ = 0;
    reset_children();
  }
  Status stop_;
  std::size_t idx_ = 0;
};

class RefReactive : public RefNode {
 public:
  explicit RefReactive(Status stop) : stop_(stop) {}

 private:
  Status tick() override {
    for (std::size_t i = 0; i < children.size(); ++i) {
      const Status s = children[i]->execute();
      if (s == Status::Running) {
        for (std::size_t j = 0; j < children.size(); ++j) {
          if (j != i) {
            halt_child(j);
          }
        }
        return s;
      }
      if (s == stop_) {
        reset_children();
        return s;
      }
    }
    reset_children();
    return stop_ == Status::Failure ? Status::Success : Status::Failure;
  }
  Status stop_;
};

class RefSequenceWithMemory : public RefNode {
  Status tick() override {
    while (idx_ < children.size()) {
      const Status s = children[idx_]->execute();
      if (s == Status::Running) {
        return s;
      }
      if (s == Status::Failure) {
        for (std::size_t i = idx_; i < children.size(); ++i) {
          halt_child(i);
        }
        return s;
      }
      ++idx_;
    }
    reset_children();
    idx_ = 0;
    return Status::Success;
  }
  std::size_t idx_ = 0;  // kept by halt, as in v4
};

class RefParallel : public RefNode {
 public:
  explicit RefParallel(std::size_t m) : m_(m) {}

 private:
  Status tick() override {
    const std::size_t n = children.size();
    for (std::size_t i = 0; i < n; ++i) {
      if (!done_[i]) {
        const Status s = children[i]->execute();
        if (s == Status::Success) {
          ++successes_;
        }
        if (s == Status::Failure) {
          ++failures_;
        }
        done_[i] = s != Status::Running;
      }
      if (successes_ >= m_ || n - failures_ < m_) {
        const Status result = successes_ >= m_ ? Status::Success : Status::Failure;
        clear();
        reset_children();
        return result;
      }
    }
    return Status::Running;
  }
  void on_halt() override {
    clear();
    reset_children();
  }
  void clear() {
    done_.fill(false);
    successes_ = failures_ = 0;
  }
  std::size_t m_;
  std::array<bool, kMaxNodes> done_{};
  std::size_t successes_ = 0, failures_ = 0;
};

class RefInverter : public RefNode {
  Status tick() override {
    const Status s = children[0]->execute();
    if (s == Status::Running) {
      return s;
    }
    halt_child(0);
    return s == Status::Success ? Status::Failure : Status::Success;
  }
};

class RefRetry : public RefNode {
 public:
  explicit RefRetry(std::uint32_t n) : n_(n) {}

 private:
  Status tick() override {
    const Status s = children[0]->execute();
    if (s == Status::Running) {
      return s;
    }
    halt_child(0);
    if (s == Status::Success) {
      tries_ = 0;
      return s;
    }
    if (++tries_ < n_) {
      return Status::Running;  // next attempt on the next tick
    }
    tries_ = 0;
    return Status::Failure;
  }
  void on_halt() override {
    tries_ = 0;
    reset_children();
  }
  std::uint32_t n_;
  std::uint32_t tries_ = 0;
};

class RefTimeout : public RefNode {
 public:
  RefTimeout(std::uint32_t ms, const RefWorld& w) : ms_(ms), world_(w) {}

 private:
  Status tick() override {
    if (!started_) {
      started_ = true;
      start_ = world_.now_ms;
    } else if (ms_ > 0 && world_.now_ms - start_ >= ms_) {
      started_ = false;
      halt_child(0);
      return Status::Failure;
    }
    const Status s = children[0]->execute();
    if (s != Status::Running) {
      started_ = false;
      halt_child(0);
    }
    return s;
  }
  void on_halt() override {
    started_ = false;
    reset_children();
  }
  std::uint32_t ms_;
  const RefWorld& world_;
  bool started_ = false;
  std::uint32_t start_ = 0;
};

class RefCondition : public RefNode {
 public:
  RefCondition(std::uint32_t feature, const RefWorld& w) : feature_(feature), world_(w) {}

 private:
  Status tick() override {
    return world_.features[feature_] > real(0.5) ? Status::Success : Status::Failure;
  }
  std::uint32_t feature_;
  const RefWorld& world_;
};

// A stateful action in BT.CPP terms: onStart from IDLE, onRunning while RUNNING, onHalted.
class RefAction : public RefNode {
 public:
  RefAction(std::uint16_t action, std::uint16_t id, RefWorld& w) : a_(action), id_(id), world_(w) {}

 private:
  Status tick() override {
    if (status == Status::Idle) {
      return on_start();
    }
    if (status == Status::Running) {
      return on_running();
    }
    return status;
  }
  Status on_start() {
    ActionSlot& slot = world_.slot;
    slot.requested = a_;
    slot.node = id_;
    ++slot.request_seq;
    seq_ = slot.request_seq;
    return Status::Running;
  }
  Status on_running() {
    ActionSlot& slot = world_.slot;
    if (slot.requested != a_ || slot.request_seq != seq_) {
      return Status::Failure;
    }
    if (slot.active_seq != seq_) {
      return Status::Running;
    }
    if (slot.progress != Status::Success && slot.progress != Status::Failure) {
      return Status::Running;
    }
    slot.requested = kNoAction;
    return slot.progress;
  }
  void on_halt() override {
    if (world_.slot.request_seq == seq_) {
      world_.slot.requested = kNoAction;
    }
  }
  std::uint16_t a_;
  std::uint16_t id_;
  RefWorld& world_;
  std::uint16_t seq_ = 0;
};

class RefTree {
 public:
  RefTree(const std::vector<Node>& table, RefWorld& world) : world_(world) {
    for (std::size_t i = 0; i < table.size(); ++i) {
      nodes_.push_back(make(table[i], i));
    }
    for (std::size_t i = 0; i < table.size(); ++i) {
      for (std::uint16_t k = 0; k < table[i].child_count; ++k) {
        nodes_[i]->children.push_back(nodes_[table[i].first_child + k].get());
      }
    }
  }
  // As BT::Tree::tickRoot() in v4: a completed root is reset to IDLE for the next tick.
  Status tick() {
    const Status s = nodes_[0]->execute();
    if (s != Status::Running) {
      nodes_[0]->status = Status::Idle;
    }
    return s;
  }
  void halt() {
    if (nodes_[0]->status == Status::Running) {
      nodes_[0]->halt_node();
    }
    for (auto& n : nodes_) {
      n->status = Status::Idle;
    }
    world_.slot.requested = kNoAction;
  }
  std::string running() const {
    std::string s;
    for (const auto& n : nodes_) {
      s += n->status == Status::Running ? 'R' : '.';
    }
    return s;
  }

 private:
  std::unique_ptr<RefNode> make(const Node& n, std::size_t id) {
    switch (n.kind) {
      case NodeKind::Sequence:
        return std::make_unique<RefSequence>(Status::Failure);
      case NodeKind::Fallback:
        return std::make_unique<RefSequence>(Status::Success);
      case NodeKind::Parallel:
        return std::make_unique<RefParallel>(n.arg);
      case NodeKind::ReactiveSequence:
        return std::make_unique<RefReactive>(Status::Failure);
      case NodeKind::ReactiveFallback:
        return std::make_unique<RefReactive>(Status::Success);
      case NodeKind::SequenceWithMemory:
        return std::make_unique<RefSequenceWithMemory>();
      case NodeKind::Inverter:
        return std::make_unique<RefInverter>();
      case NodeKind::RetryUntilSuccessful:
        return std::make_unique<RefRetry>(n.arg);
      case NodeKind::Timeout:
        return std::make_unique<RefTimeout>(n.arg, world_);
      case NodeKind::Condition:
        return std::make_unique<RefCondition>(n.arg, world_);
      case NodeKind::Action:
        return std::make_unique<RefAction>(static_cast<std::uint16_t>(n.arg),
                                           static_cast<std::uint16_t>(id), world_);
    }
    return nullptr;
  }
  RefWorld& world_;
  std::vector<std::unique_ptr<RefNode>> nodes_;
};

// Random tree, laid out breadth-first as codegen does.
struct Shape {
  Node node;
  std::vector<Shape> children;
};

Shape random_shape(std::mt19937& rng, int depth, int& budget) {
  std::uniform_int_distribution<int> pick(0, 99);
  const auto leaf = [&]() -> Shape {
    --budget;
    const auto x = static_cast<std::uint32_t>(pick(rng) % 4);
    if (pick(rng) < 50) {
      return {{NodeKind::Condition, 0, 0, x}, {}};
    }
    return {{NodeKind::Action, 0, 0, x}, {}};
  };
  if (depth >= 4 || budget < 4 || pick(rng) < 25) {
    return leaf();
  }
  --budget;
  const int r = pick(rng);
  if (r < 30) {  // decorator
    const int d = pick(rng) % 3;
    Shape s;
    if (d == 0) {
      s.node = {NodeKind::Inverter, 0, 1, 0};
    }
    if (d == 1) {
      s.node = {NodeKind::RetryUntilSuccessful, 0, 1, 1u + pick(rng) % 3};
    }
    if (d == 2) {
      const std::uint32_t ms[] = {0, 20, 50};
      s.node = {NodeKind::Timeout, 0, 1, ms[pick(rng) % 3]};
    }
    s.children.push_back(random_shape(rng, depth + 1, budget));
    return s;
  }
  const NodeKind kinds[] = {NodeKind::Sequence,         NodeKind::Fallback,
                            NodeKind::Parallel,         NodeKind::ReactiveSequence,
                            NodeKind::ReactiveFallback, NodeKind::SequenceWithMemory};
  Shape s;
  s.node = {kinds[pick(rng) % 6], 0, 0, 0};
  const int n = 1 + pick(rng) % 4;
  for (int i = 0; i < n && budget > 0; ++i) {
    s.children.push_back(random_shape(rng, depth + 1, budget));
  }
  if (s.children.empty()) {
    s.children.push_back(leaf());
  }
  s.node.child_count = static_cast<std::uint16_t>(s.children.size());
  if (s.node.kind == NodeKind::Parallel) {
    s.node.arg = 1u + pick(rng) % s.node.child_count;
  }
  return s;
}

std::vector<Node> breadth_first(const Shape& root) {
  std::vector<const Shape*> order{&root};
  std::vector<Node> table;
  for (std::size_t i = 0; i < order.size(); ++i) {
    Node n = order[i]->node;
    n.first_child = static_cast<std::uint16_t>(n.child_count ? order.size() : 0);
    for (const Shape& c : order[i]->children) {
      order.push_back(&c);
    }
    table.push_back(n);
  }
  return table;
}

std::string describe(const std::vector<Node>& table) {
  static const char* const names[] = {"Seq", "Fb",    "Par",     "RSeq", "RFb", "SeqMem",
                                      "Inv", "Retry", "Timeout", "C",    "A"};
  std::ostringstream out;
  for (std::size_t i = 0; i < table.size(); ++i) {
    const Node& n = table[i];
    out << i << ':' << names[static_cast<int>(n.kind)] << '(' << n.arg << ')';
    if (n.child_count) {
      out << '[' << n.first_child << ".." << n.first_child + n.child_count - 1 << ']';
    }
    out << ' ';
  }
  return out.str();
}

std::string running(const Rig& rig) {
  std::string s = rig.statuses();
  for (char& c : s) {
    c = c == 'R' ? 'R' : '.';
  }
  return s;
}

void start_motion(ActionSlot& slot) {  // the motion layer's half of the protocol
  if (slot.requested != kNoAction && slot.request_seq != slot.active_seq) {
    slot.active_seq = slot.request_seq;
    slot.progress = Status::Running;
  }
}

TEST_CASE("Executor agrees with a BehaviorTree.CPP-style reference on random trees", "[bt]") {
  std::mt19937 rng(20240611u);
  std::uniform_int_distribution<int> pick(0, 99);
  int compared_ticks = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    int budget = kMaxNodes - 1;
    const std::vector<Node> table = breadth_first(random_shape(rng, 1, budget));
    Rig rig(table.data(), static_cast<std::uint16_t>(table.size()));
    RefWorld world;
    std::array<real, kFeatures> ref_features{};
    world.features = ref_features.data();
    RefTree ref(table, world);
    std::string bits = "0000";
    for (int t = 0; t < 80; ++t) {
      for (char& b : bits) {
        if (pick(rng) < 30) {
          b = b == '0' ? '1' : '0';
        }
      }
      rig.set_features(bits.c_str());
      for (int i = 0; i < 4; ++i) {
        ref_features[i] = bits[i] == '1' ? real(1) : real(0);
      }
      const int outcome = pick(rng);
      const Status end = outcome < 30 ? Status::Success : Status::Failure;
      if (outcome < 40) {
        rig.finish(end);
        if (world.slot.progress == Status::Running) {
          world.slot.progress = end;
        }
      }
      if (pick(rng) < 3) {
        rig.halt();
        ref.halt();
      }
      world.now_ms = rig.now_ms;
      const Status got = rig.step();
      const Status want = ref.tick();
      start_motion(world.slot);
      INFO("trial " << trial << " tick " << t << " features " << bits << " outcome " << outcome);
      INFO("tree " << describe(table));
      INFO("statuses " << rig.statuses() << " reference running " << ref.running());
      REQUIRE(to_char(got) == to_char(want));
      REQUIRE(running(rig) == ref.running());
      REQUIRE(rig.slot.requested == world.slot.requested);
      REQUIRE(rig.slot.request_seq == world.slot.request_seq);
      REQUIRE(rig.slot.active_seq == world.slot.active_seq);
      REQUIRE(rig.slot.node == world.slot.node);
      ++compared_ticks;
    }
  }
  CHECK(compared_ticks == 3000 * 80);
}

}  // namespace
}  // namespace bt_test
