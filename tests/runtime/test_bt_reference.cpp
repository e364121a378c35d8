// Differential test: the table interpreter against an independent, object-per-node executor
// written the way BehaviorTree.CPP 4.10 structures its nodes (member cursors and counters,
// onStart only from IDLE, resetChildren()/haltChild() resetting every sibling to IDLE), ticked
// as Tree::tickExactlyOnce() does. It models BT.CPP as it is, including the SequenceWithMemory
// yield and RetryUntilSuccessful's same-tick retry after a Running attempt failed; each
// deliberate difference of docs/bt-semantics.md is a named switch in RefOptions. Parallel is
// built with failure_count = N - M + 1, the port value `btdmp export` writes.
//
// Random trees, features, motion outcomes and halts; compared every tick: the root status, the
// motion slot (owner, request number, events) and the set of Running nodes. With the switches
// on, the runtime must agree everywhere; against the plain reference, the only disagreements
// must follow a same-tick retry, and such disagreements must occur.
#include <memory>
#include <random>
#include <sstream>

#include "test_bt_rig.hpp"
#include "trace_history.hpp"

namespace bt_test {
namespace {

// The deliberate differences of docs/bt-semantics.md ("Differences from BehaviorTree.CPP").
struct RefOptions {
  // RetryUntilSuccessful: after an attempt that had been Running fails, return Running and make
  // the next attempt on the next tick (BT.CPP: the next attempt within the same tick).
  bool retry_next_tick = false;
};

struct RefWorld {
  const real* features = nullptr;
  std::uint32_t now_ms = 0;
  ActionSlot slot{};
  RefOptions options{};
  // Per tick: the request number the tick began with and the Actions started in it, in order.
  std::uint16_t base_seq = 0;
  std::vector<class RefAction*> started;
  bool wake_up = false;       // emitWakeUpSignal() called in this root tick
  int same_tick_retries = 0;  // RetryUntilSuccessful re-ticked its child within one tick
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
      ++idx_;  // plain Sequence/Fallback: no yield (only AsyncSequence/AsyncFallback do)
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
 public:
  explicit RefSequenceWithMemory(RefWorld& w) : world_(w) {}

 private:
  Status tick() override {
    while (idx_ < children.size()) {
      const Status prev = children[idx_]->status;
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
      // BT.CPP >= 4.5: requiresWakeUp() holds in every factory-built tree.
      if (prev == Status::Idle && idx_ < children.size()) {
        world_.wake_up = true;
        return Status::Running;
      }
    }
    reset_children();
    idx_ = 0;
    return Status::Success;
  }
  RefWorld& world_;
  std::size_t idx_ = 0;  // kept by halt, as in v4
};

class RefParallel : public RefNode {
 public:
  explicit RefParallel(std::size_t m) : m_(m) {}

 private:
  Status tick() override {
    const std::size_t n = children.size();
    const std::size_t failure_count = n - m_ + 1;  // the exported port value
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
      if (successes_ >= m_ || n - failures_ < m_ || failures_ == failure_count) {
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

// RetryNode::tick() of 4.10: loops while attempts remain; a failed attempt that started from
// IDLE returns RUNNING (with a wake-up), one that had been RUNNING is retried at once.
class RefRetry : public RefNode {
 public:
  RefRetry(std::uint32_t n, RefWorld& w) : n_(n), world_(w) {}

 private:
  Status tick() override {
    bool again = tries_ < n_;
    while (again) {
      const Status prev = children[0]->status;
      const Status s = children[0]->execute();
      if (s == Status::Running) {
        return s;
      }
      halt_child(0);
      if (s == Status::Success) {
        tries_ = 0;
        return s;
      }
      ++tries_;
      again = tries_ < n_;
      if (again && (prev == Status::Idle || world_.options.retry_next_tick)) {
        world_.wake_up = true;
        return Status::Running;
      }
      if (again) {
        ++world_.same_tick_retries;
      }
    }
    tries_ = 0;
    return Status::Failure;
  }
  void on_halt() override {
    tries_ = 0;
    reset_children();
  }
  std::uint32_t n_;
  RefWorld& world_;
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

// A stateful action in BT.CPP terms (onStart from IDLE, onRunning while RUNNING, onHalted)
// playing the slot protocol: onStart only records a request; RefTree::tick() hands the slot to
// the last Action started in the tick that is still RUNNING when the tick ends.
class RefAction : public RefNode {
 public:
  RefAction(std::uint16_t action, std::uint16_t id, RefWorld& w) : a_(action), id_(id), world_(w) {}
  std::uint16_t action() const { return a_; }
  std::uint16_t id() const { return id_; }
  std::uint16_t seq() const { return seq_; }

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
    world_.started.push_back(this);
    seq_ = static_cast<std::uint16_t>(world_.base_seq + world_.started.size());
    ++world_.slot.started;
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
    release();
    return slot.progress;
  }
  void on_halt() override {
    ++world_.slot.halted;
    if (world_.slot.requested != kNoAction && world_.slot.request_seq == seq_) {
      release();
    }
  }
  void release() {
    world_.slot.requested = kNoAction;
    world_.slot.node = kNoAction;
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
  // Tree::tickExactlyOnce() of v4: one executeTick() of the root; a completed root is reset to
  // IDLE for the next tick. Then the slot owner is committed.
  Status tick() { return tick_once(1).first; }

  // Tree::tickOnce(): the root is ticked again as long as it is RUNNING and a node emitted a
  // wake-up signal. Gives up after max_root_ticks; returns the status and the root ticks made.
  std::pair<Status, int> tick_once(int max_root_ticks) {
    world_.base_seq = world_.slot.request_seq;
    world_.started.clear();
    Status s = Status::Idle;
    int ticks = 0;
    do {
      world_.wake_up = false;
      s = nodes_[0]->execute();
      ++ticks;
    } while (s == Status::Running && world_.wake_up && ticks < max_root_ticks);
    if (s != Status::Running) {
      nodes_[0]->status = Status::Idle;
    }
    commit();
    return {s, ticks};
  }
  void halt() {
    if (nodes_[0]->status == Status::Running) {
      nodes_[0]->halt_node();
    }
    for (auto& n : nodes_) {
      n->status = Status::Idle;
    }
    world_.slot.requested = kNoAction;
    world_.slot.node = kNoAction;
  }
  std::string running() const {
    std::string s;
    for (const auto& n : nodes_) {
      s += n->status == Status::Running ? 'R' : '.';
    }
    return s;
  }

 private:
  void commit() {
    for (auto it = world_.started.rbegin(); it != world_.started.rend(); ++it) {
      if ((*it)->status == Status::Running) {
        world_.slot.requested = (*it)->action();
        world_.slot.node = (*it)->id();
        world_.slot.request_seq = (*it)->seq();
        return;
      }
    }
  }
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
        return std::make_unique<RefSequenceWithMemory>(world_);
      case NodeKind::Inverter:
        return std::make_unique<RefInverter>();
      case NodeKind::RetryUntilSuccessful:
        return std::make_unique<RefRetry>(n.arg, world_);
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

// The reference's own motion layer (written from the protocol text, not slot_poll()).
void start_motion(ActionSlot& slot) {
  slot.started = 0;
  slot.halted = 0;
  if (slot.requested != kNoAction && slot.request_seq != slot.active_seq) {
    slot.active_seq = slot.request_seq;
    slot.progress = Status::Running;
    slot.playing = true;
  } else if (slot.requested == kNoAction) {
    slot.playing = false;
  }
}

// One random trial: the runtime (through the rig) and the reference, fed the same features,
// motion outcomes and halts. Compares every tick; returns the first tick that differs, or -1.
struct Trial {
  std::vector<Node> table;
  int diverged_at = -1;
  int first_same_tick_retry = -1;  // tick of the reference's first same-tick retry, -1 = none
  std::string report;
};

// `events` = the reference slot's started/halted counts of this tick (its motion layer has
// cleared them since, as slot_poll() did for the rig).
bool same(const Rig& rig, Status got, const RefTree& ref, Status want, const RefWorld& world,
          const ActionSlot& events, std::string& report) {
  const ActionSlot& a = rig.slot;
  const ActionSlot& b = world.slot;
  const bool ok = to_char(got) == to_char(want) && running(rig) == ref.running() &&
                  a.requested == b.requested && a.request_seq == b.request_seq &&
                  a.active_seq == b.active_seq && a.node == b.node &&
                  rig.last_command.started == events.started &&
                  rig.last_command.halted == events.halted;
  if (!ok) {
    std::ostringstream out;
    out << "root " << to_char(got) << " vs " << to_char(want) << ", running " << running(rig)
        << " vs " << ref.running() << ", slot (req " << a.requested << " seq " << a.request_seq
        << " node " << a.node << " started " << rig.last_command.started << " halted "
        << rig.last_command.halted << ") vs (req " << b.requested << " seq " << b.request_seq
        << " node " << b.node << " started " << events.started << " halted " << events.halted
        << "), active_seq " << a.active_seq << " vs " << b.active_seq;
    report = out.str();
  }
  return ok;
}

Trial run_trial(std::mt19937& rng, const RefOptions& options, int ticks) {
  std::uniform_int_distribution<int> pick(0, 99);
  Trial trial;
  int budget = kMaxNodes - 1;
  trial.table = breadth_first(random_shape(rng, 1, budget));
  Rig rig(trial.table.data(), static_cast<std::uint16_t>(trial.table.size()));
  RefWorld world;
  world.options = options;
  std::array<real, kFeatures> ref_features{};
  world.features = ref_features.data();
  RefTree ref(trial.table, world);
  std::string bits = "0000";
  for (int t = 0; t < ticks; ++t) {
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
      if (world.slot.playing && world.slot.progress == Status::Running) {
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
    if (world.same_tick_retries > 0 && trial.first_same_tick_retry < 0) {
      trial.first_same_tick_retry = t;
    }
    const ActionSlot events = world.slot;
    start_motion(world.slot);
    if (!same(rig, got, ref, want, world, events, trial.report)) {
      trial.diverged_at = t;
      trial.report = "tick " + std::to_string(t) + " features " + bits + ": " + trial.report;
      return trial;
    }
  }
  return trial;
}

// The docs' example of the one difference: Retry(2)(A0), A0's motion fails while it plays.
TEST_CASE("Retry after a Running attempt failed: next tick here, same tick in BT.CPP 4.10",
          "[bt][reference]") {
  const std::vector<Node> table = {{NodeKind::RetryUntilSuccessful, 1, 1, 2},
                                   {NodeKind::Action, 0, 0, 0}};
  for (const bool next_tick : {false, true}) {
    RefWorld world;
    world.options.retry_next_tick = next_tick;
    const real features[kFeatures] = {};
    world.features = features;
    RefTree ref(table, world);
    REQUIRE(ref.tick() == Status::Running);  // A0 requested
    start_motion(world.slot);
    world.slot.progress = Status::Failure;  // the motion fails
    REQUIRE(ref.tick() == Status::Running);
    // BT.CPP: the second attempt is made in this tick, so A0 owns the slot again at once.
    CHECK(world.slot.requested == (next_tick ? kNoAction : 0));
    CHECK(world.same_tick_retries == (next_tick ? 0 : 1));
  }
  Rig rig(table.data(), 2);
  REQUIRE(rig.step() == Status::Running);
  rig.finish(Status::Failure);
  REQUIRE(rig.step() == Status::Running);
  CHECK(rig.requested() == -1);  // the runtime: the second attempt comes next tick
  REQUIRE(rig.step() == Status::Running);
  CHECK(rig.requested() == 0);
}

// Why the bounded retry: Tree::tickOnce() re-ticks the root while a wake-up is pending, and
// two Retries under a ReactiveFallback wake each other up for ever.
TEST_CASE("BT.CPP tickOnce() never returns on ReactiveFallback(Retry(2)(C0), Retry(2)(C1))",
          "[bt][reference]") {
  const std::vector<Node> table = {{NodeKind::ReactiveFallback, 1, 2, 0},
                                   {NodeKind::RetryUntilSuccessful, 3, 1, 2},
                                   {NodeKind::RetryUntilSuccessful, 4, 1, 2},
                                   {NodeKind::Condition, 0, 0, 0},
                                   {NodeKind::Condition, 0, 0, 1}};
  RefWorld world;
  const real features[kFeatures] = {};  // C0 and C1 false
  world.features = features;
  RefTree ref(table, world);
  const auto [status, root_ticks] = ref.tick_once(10000);
  CHECK(status == Status::Running);
  CHECK(root_ticks == 10000);  // gave up: the wake-ups never stop
  // tickExactlyOnce() and the runtime: one root tick each, Running.
  RefTree exact(table, world);
  CHECK(exact.tick() == Status::Running);
  Rig rig(table.data(), static_cast<std::uint16_t>(table.size()));
  CHECK(rig.step() == Status::Running);
}

constexpr int kTrials = 3000;
constexpr int kTicks = 80;

TEST_CASE("Executor agrees with the BT.CPP 4.10 reference with the documented switches on",
          "[bt][reference]") {
  std::mt19937 rng(20240611u);
  RefOptions documented;
  documented.retry_next_tick = true;
  for (int n = 0; n < kTrials; ++n) {
    const Trial trial = run_trial(rng, documented, kTicks);
    INFO("trial " << n << " tree " << describe(trial.table));
    INFO(trial.report);
    REQUIRE(trial.diverged_at == -1);
  }
}

// docs/bt-semantics.md lists one behavioural difference on these observables: the retry.
TEST_CASE("Against the plain BT.CPP 4.10 reference, the only differences follow a same-tick retry",
          "[bt][reference]") {
  std::mt19937 rng(20251216u);
  int diverged = 0;
  int retried = 0;
  for (int n = 0; n < kTrials; ++n) {
    const Trial trial = run_trial(rng, RefOptions{}, kTicks);
    INFO("trial " << n << " tree " << describe(trial.table));
    INFO(trial.report);
    retried += trial.first_same_tick_retry >= 0;
    if (trial.diverged_at >= 0) {
      ++diverged;
      // BT.CPP re-ticked a Retry's child within the tick, here or earlier in the trial.
      REQUIRE(trial.first_same_tick_retry >= 0);
      REQUIRE(trial.first_same_tick_retry <= trial.diverged_at);
    }
  }
  // The difference is real: it shows on a good share of the trials that retry in one tick.
  WARN("trials with a same-tick retry: " << retried << ", diverged: " << diverged);
  CHECK(retried > 50);
  CHECK(diverged > retried / 4);
}

bool same_states(Rig& a, Rig& b) {
  for (std::uint16_t i = 0; i < a.model().node_count; ++i) {
    const NodeState& x = a.states()[i];
    const NodeState& y = b.states()[i];
    if (x.status != y.status || x.cursor != y.cursor || x.counter != y.counter) return false;
  }
  return true;
}

bool same_slot(const ActionSlot& a, const ActionSlot& b) {
  return a.requested == b.requested && a.node == b.node && a.request_seq == b.request_seq &&
         a.started == b.started && a.halted == b.halted && a.active_seq == b.active_seq &&
         a.progress == b.progress && a.playing == b.playing;
}

// tick_memo() against tick() on the same random trees and inputs that mostly stay unchanged
// (features flip rarely, motions end rarely, some trials hold the clock): every tick the root
// status, every node state, the whole slot and the trace (the memo's TickRepeat events
// expanded) must be identical.
TEST_CASE("tick_memo() gives exactly what tick() gives, skipping unchanged ticks", "[bt][memo]") {
  std::mt19937 rng(7u);
  std::uniform_int_distribution<int> pick(0, 99);
  std::uint32_t skipped = 0;
  int ticks = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    int budget = kMaxNodes - 1;
    const std::vector<Node> table = breadth_first(random_shape(rng, 1, budget));
    const auto count = static_cast<std::uint16_t>(table.size());
    Rig plain(table.data(), count);
    Rig memo(table.data(), count);
    memo.use_memo = true;
    const bool trace = trial % 3 == 0;
    const bool hold_clock = trial % 2 == 0;
    plain.use_trace = memo.use_trace = trace;
    trace_test::TraceHistory plain_events;
    trace_test::TraceHistory memo_events;
    std::string bits = "0000";
    for (int t = 0; t < 60; ++t) {
      for (char& b : bits) {
        if (pick(rng) < 4) b = b == '0' ? '1' : '0';
      }
      plain.set_features(bits.c_str());
      memo.set_features(bits.c_str());
      const int outcome = pick(rng);
      if (outcome < 8) {
        const Status end = outcome < 5 ? Status::Success : Status::Failure;
        plain.finish(end);
        memo.finish(end);
      }
      if (pick(rng) < 2) {
        plain.halt();
        memo.halt();
      }
      if (hold_clock) {
        plain.now_ms = memo.now_ms = 0;
      }
      const Status a = plain.step();
      const Status b = memo.step();
      INFO("trial " << trial << " tick " << t << " tree " << describe(table));
      REQUIRE(a == b);
      REQUIRE(same_states(plain, memo));
      REQUIRE(same_slot(plain.slot, memo.slot));
      REQUIRE(plain.last_started == memo.last_started);
      plain_events.sync(plain.trace());
      memo_events.sync(memo.trace());
      REQUIRE(trace_test::first_difference(plain_events.events,
                                           trace_test::expand_repeats(memo_events.events)) == -1);
      ++ticks;
    }
    skipped += memo.memo.memo.skipped;
  }
  WARN("ticks " << ticks << ", skipped by tick_memo " << skipped);
  CHECK(skipped > static_cast<std::uint32_t>(ticks) / 5);  // the memo does skip work
}

}  // namespace
}  // namespace bt_test
