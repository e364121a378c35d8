// Static one-tick evaluation of a BtNode (semantics in bt_eval.hpp).
#include "btdmp/learn/bt_eval.hpp"

#include <algorithm>
#include <stdexcept>

namespace btdmp::learn {
namespace {

constexpr std::size_t kNoAction = static_cast<std::size_t>(-1);

bool is_sequence(BtKind k) {
  return k == BtKind::Sequence || k == BtKind::ReactiveSequence || k == BtKind::SequenceWithMemory;
}

}  // namespace

BtEvaluator::BtEvaluator(const BtNode& root, const std::vector<std::string>& features) {
  add(root, features);
}

std::size_t BtEvaluator::add(const BtNode& n, const std::vector<std::string>& features) {
  const std::size_t id = flat_.size();
  flat_.push_back({n.kind, n.op, n.arg, 0, n.threshold, 0, 0, kNoAction});
  if (n.kind == BtKind::Condition) {
    const auto it = std::find(features.begin(), features.end(), n.feature);
    if (it == features.end()) {
      throw std::invalid_argument("behaviour tree reads feature '" + n.feature +
                                  "', which the dataset does not have");
    }
    flat_[id].feature = static_cast<std::size_t>(it - features.begin());
  } else if (n.kind == BtKind::Action) {
    const auto it = std::find(actions_.begin(), actions_.end(), n.action);
    flat_[id].action = static_cast<std::size_t>(it - actions_.begin());
    if (it == actions_.end()) {
      actions_.push_back(n.action);
    }
  }
  std::vector<std::size_t> kids;
  kids.reserve(n.children.size());
  for (const BtNode& c : n.children) {
    kids.push_back(add(c, features));
  }
  flat_[id].first_child = children_.size();
  flat_[id].child_count = kids.size();
  children_.insert(children_.end(), kids.begin(), kids.end());
  return id;
}

Status BtEvaluator::tick(std::size_t i, const double* x, Requests& live) const {
  const Flat& n = flat_[i];
  const std::size_t* kids = children_.data() + n.first_child;
  switch (n.kind) {
    case BtKind::Condition:
      return rt::condition_holds(n.op, x[n.feature], n.threshold) ? Status::Success
                                                                  : Status::Failure;
    case BtKind::Action:
      live.push_back(n.action);  // a fresh Action requests the slot and runs
      return Status::Running;
    case BtKind::Inverter: {
      const Status s = tick(kids[0], x, live);
      if (s == Status::Running) return s;
      return s == Status::Success ? Status::Failure : Status::Success;
    }
    case BtKind::RetryUntilSuccessful: {
      // A failed first attempt: the next attempt is the next tick's, unless it was the last.
      const Status s = tick(kids[0], x, live);
      return s == Status::Failure && n.arg > 1 ? Status::Running : s;
    }
    case BtKind::Timeout:
      return tick(kids[0], x, live);
    case BtKind::Parallel:
      return parallel(n, kids, x, live);
    case BtKind::SequenceWithMemory: {
      // A first child that succeeds yields the tick when more children follow.
      const Status s = tick(kids[0], x, live);
      return s == Status::Success && n.child_count > 1 ? Status::Running : s;
    }
    default:
      break;
  }
  // Sequences stop at the first child that does not succeed, fallbacks at the first that does
  // not fail.
  const Status go_on = is_sequence(n.kind) ? Status::Success : Status::Failure;
  for (std::size_t k = 0; k < n.child_count; ++k) {
    const Status s = tick(kids[k], x, live);
    if (s != go_on) {
      return s;
    }
  }
  return go_on;
}

// Children in order until the outcome is decided: Success once M succeeded, Failure once more
// than N - M failed; then the Actions its children started are halted (their requests
// withdrawn), as the runtime resets a Parallel's children when it completes.
Status BtEvaluator::parallel(const Flat& n, const std::size_t* kids, const double* x,
                             Requests& live) const {
  const std::size_t before = live.size();
  std::size_t ok = 0;
  std::size_t failed = 0;
  for (std::size_t k = 0; k < n.child_count; ++k) {
    const Status s = tick(kids[k], x, live);
    ok += s == Status::Success ? 1 : 0;
    failed += s == Status::Failure ? 1 : 0;
    if (ok >= n.arg || failed + n.arg > n.child_count) {
      live.resize(before);
      return ok >= n.arg ? Status::Success : Status::Failure;
    }
  }
  return Status::Running;
}

Selection BtEvaluator::evaluate(const double* x) const {
  Requests live;
  Selection s;
  s.status = tick(0, x, live);
  // The slot goes to the latest request still live at the end of the tick (rt::tick's commit).
  if (s.status == Status::Running && !live.empty()) {
    s.action = actions_[live.back()];
  }
  return s;
}

std::string BtEvaluator::label(const double* x, const std::string& goal_label) const {
  Selection s = evaluate(x);
  if (s.status == Status::Running) {
    return s.action;
  }
  return s.status == Status::Success ? goal_label : std::string();
}

DatasetScore score_on_dataset(const BtNode& root, const Dataset& d) {
  const BtEvaluator eval(root, d.features);
  DatasetScore score;
  score.rows = d.size();
  score.nodes = count_nodes(root);
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (eval.label(d.rows[i].data(), d.goal_label) == d.labels[i]) {
      ++score.correct;
    } else {
      score.wrong_rows.push_back(i);
    }
  }
  score.accuracy =
      d.empty() ? 0.0 : static_cast<double>(score.correct) / static_cast<double>(d.size());
  return score;
}

}  // namespace btdmp::learn
