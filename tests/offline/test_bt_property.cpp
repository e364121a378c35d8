// Property test of the BT stage: random ground-truth trees label every state they act in; the
// tree learned from those rows must select the same action in every one of them, and should not
// be larger than the ground truth (issue 4: no larger in >= 80% of cases, never > 1.5x).
#include <algorithm>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "btdmp/learn/bt_learn.hpp"

using namespace btdmp::learn;

namespace {

// --- an evaluator written independently of bt_eval.cpp, for the states of this test only ---
enum class St { Ok, Fail, Run };

St tick(const BtNode& n, const std::vector<std::string>& names, const std::vector<double>& x,
        std::string& action) {
  switch (n.kind) {
    case BtKind::Condition: {
      const auto f = static_cast<std::size_t>(std::find(names.begin(), names.end(), n.feature) -
                                              names.begin());
      REQUIRE(f < names.size());
      const double v = x[f];
      const bool ok = n.op == CompareOp::IsTrue   ? v > 0.5
                      : n.op == CompareOp::LessEq ? v <= n.threshold
                                                  : v > n.threshold;
      return ok ? St::Ok : St::Fail;
    }
    case BtKind::Action:
      action = n.action;
      return St::Run;
    case BtKind::Sequence:
    case BtKind::ReactiveSequence:
      for (const auto& c : n.children) {
        const St s = tick(c, names, x, action);
        if (s != St::Ok) {
          return s;
        }
      }
      return St::Ok;
    case BtKind::Fallback:
    case BtKind::ReactiveFallback:
      for (const auto& c : n.children) {
        const St s = tick(c, names, x, action);
        if (s != St::Fail) {
          return s;
        }
      }
      return St::Fail;
    default:
      FAIL("unexpected node kind in a property-test tree");
      return St::Fail;
  }
}

// (Built with +=: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string.)
std::string numbered(const char* prefix, int i) {
  std::string s = prefix;
  s += std::to_string(i);
  return s;
}

BtNode leaf_action(int a) {
  BtNode n;
  n.kind = BtKind::Action;
  n.action = numbered("A", a);
  return n;
}

BtNode leaf_condition(int f, bool positive) {
  BtNode n;
  n.kind = BtKind::Condition;
  n.feature = numbered("f", f);
  n.op = positive ? CompareOp::IsTrue : CompareOp::LessEq;
  n.threshold = 0.5;
  return n;
}

// A priority Fallback of Sequences (conditions, then an action or a nested Fallback), nested up
// to `max_depth` levels of Fallback; the last child is an unconditional action half the time.
BtNode random_fallback(std::mt19937& rng, int features, int actions, int depth, int max_depth) {
  auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  BtNode fb;
  fb.kind = BtKind::Fallback;
  const int k = pick(2, 4);
  for (int i = 0; i < k; ++i) {
    if (i == k - 1 && pick(0, 1) == 1) {
      fb.children.push_back(leaf_action(pick(0, actions - 1)));
      break;
    }
    BtNode seq;
    seq.kind = BtKind::Sequence;
    std::vector<int> used;
    const int m = pick(1, 2);
    while (static_cast<int>(used.size()) < m) {
      const int f = pick(0, features - 1);
      if (std::find(used.begin(), used.end(), f) != used.end()) {
        continue;
      }
      used.push_back(f);
      seq.children.push_back(leaf_condition(f, pick(0, 1) == 1));
    }
    if (depth < max_depth && pick(0, 2) == 0) {
      seq.children.push_back(random_fallback(rng, features, actions, depth + 1, max_depth));
    } else {
      seq.children.push_back(leaf_action(pick(0, actions - 1)));
    }
    fb.children.push_back(std::move(seq));
  }
  return fb;
}

struct Case {
  BtNode truth;
  Dataset data;
};

// Labels every state of `features` booleans where the ground truth starts an action.
Case make_case(std::mt19937& rng) {
  auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  for (;;) {
    const int features = pick(2, 10);
    Case c;
    c.truth = random_fallback(rng, features, pick(2, 5), 1, 3);
    for (int f = 0; f < features; ++f) {
      c.data.features.push_back(numbered("f", f));
    }
    for (unsigned s = 0; s < (1U << features); ++s) {
      std::vector<double> x(static_cast<std::size_t>(features));
      for (int f = 0; f < features; ++f) {
        x[static_cast<std::size_t>(f)] = (s >> f) & 1U;
      }
      std::string action;
      if (tick(c.truth, c.data.features, x, action) == St::Run) {
        c.data.add_row(x, action);
      }
    }
    if (!c.data.empty()) {
      return c;
    }
  }
}

}  // namespace

TEST_CASE("learned BTs reproduce random ground-truth trees and are no larger", "[property]") {
  std::mt19937 rng(20240613);
  constexpr int kCases = 300;
  int not_larger = 0;
  double worst = 0.0;
  std::map<int, int> histogram;  // (learned - truth) nodes -> cases
  std::vector<double> ratios;
  for (int i = 0; i < kCases; ++i) {
    const Case c = make_case(rng);
    const BtLearnResult r = learn_bt(c.data);
    for (std::size_t row = 0; row < c.data.size(); ++row) {
      std::string got;
      const St s = tick(r.tree, c.data.features, c.data.rows[row], got);
      INFO("case " << i << " row " << row);
      REQUIRE(s == St::Run);
      REQUIRE(got == c.data.labels[row]);
    }
    CHECK(r.report.accuracy == 1.0);
    const auto learned = static_cast<int>(count_nodes(r.tree));
    const auto truth = static_cast<int>(count_nodes(c.truth));
    not_larger += learned <= truth ? 1 : 0;
    ++histogram[learned - truth];
    const double ratio = static_cast<double>(learned) / truth;
    ratios.push_back(ratio);
    worst = std::max(worst, ratio);
    INFO("case " << i << ": learned " << learned << " nodes, ground truth " << truth);
    CHECK(ratio <= 1.5);
  }
  std::sort(ratios.begin(), ratios.end());
  std::printf(
      "property: %d cases, learned <= ground truth in %d (%.1f%%), worst ratio %.3f, "
      "median ratio %.3f\n",
      kCases, not_larger, 100.0 * not_larger / kCases, worst, ratios[ratios.size() / 2]);
  std::printf("property: node difference (learned - ground truth) -> cases:");
  for (const auto& [d, n] : histogram) {
    std::printf(" %+d:%d", d, n);
  }
  std::printf("\n");
  CHECK(not_larger >= kCases * 8 / 10);
}
