// Cost of the BT stage (learn_bt: CART, pruning path, minimisation and a BT per level, checks).
//
//   paper3   D of the paper's three demonstrations merged (Sec. 4.3) plus the recovery of
//            Sec. 4.4: features S0, S1, S2, OBS and the shovel's occupancy SH; 8 action
//            classes (scoop / carry per operation, sweep after a fall) and the goal rows.
//   random10 a random ground-truth tree over 10 boolean features labelling all 1024 states
//            (the property test's largest size), to show how the cost grows.
// Issue 4 asks for <= 0.1 s on paper3 (the paper: 12.9 s per demonstration, 17.2 s combined).
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "btdmp/learn/bt_learn.hpp"

namespace {

using btdmp::learn::Dataset;

Dataset paper3() {
  Dataset d;
  d.features = {"S0", "S1", "S2", "OBS", "SH"};
  // O1: S1 free -> place in S1; O2: S1 occupied -> place in S2; O3: obstacle at S1.
  d.add_row({1, 0, 0, 0, 0}, "o1_scoop");
  d.add_row({0, 0, 0, 0, 1}, "o1_carry_s1");
  d.add_row({0, 1, 0, 0, 0}, "GOAL");
  d.add_row({1, 1, 0, 0, 0}, "o2_scoop");
  d.add_row({0, 1, 0, 0, 1}, "o2_carry_s2");
  d.add_row({0, 1, 1, 0, 0}, "GOAL");
  d.add_row({1, 0, 0, 1, 0}, "o3_scoop");
  d.add_row({0, 0, 0, 1, 1}, "o3_carry_around");
  d.add_row({0, 1, 0, 1, 0}, "GOAL");
  // Sec. 4.4: the ball fell off the shovel (nothing anywhere): sweep it back to S0.
  d.add_row({0, 0, 0, 0, 0}, "sweep");
  d.add_row({0, 0, 0, 1, 0}, "sweep_obs");
  return d;
}

// A priority list over 10 boolean features: "if f_i (or not) and f_j then A_k", 6 rules and a
// default, labelling every state.
Dataset random10(unsigned seed) {
  std::mt19937 rng(seed);
  struct Rule {
    int a, b;
    bool pa, pb;
    int action;
  };
  std::vector<Rule> rules;
  rules.reserve(6);
  for (int i = 0; i < 6; ++i) {
    rules.push_back({static_cast<int>(rng() % 10), static_cast<int>(rng() % 10), rng() % 2 == 0,
                     rng() % 2 == 0, static_cast<int>(rng() % 4)});
  }
  Dataset d;
  for (int f = 0; f < 10; ++f) {
    std::string name = "f";
    name += std::to_string(f);
    d.features.push_back(name);
  }
  for (unsigned s = 0; s < 1024; ++s) {
    std::vector<double> x(10);
    for (int f = 0; f < 10; ++f) {
      x[static_cast<std::size_t>(f)] = (s >> f) & 1U;
    }
    int action = 4;
    for (const Rule& r : rules) {
      if (((s >> r.a) & 1U) == (r.pa ? 1U : 0U) && ((s >> r.b) & 1U) == (r.pb ? 1U : 0U)) {
        action = r.action;
        break;
      }
    }
    std::string label = "A";
    label += std::to_string(action);
    d.add_row(x, label);
  }
  return d;
}

void run(benchmark::State& state, const Dataset& d) {
  std::size_t nodes = 0;
  std::size_t levels = 0;
  for (auto _ : state) {
    const auto r = btdmp::learn::learn_bt(d);
    benchmark::DoNotOptimize(r.tree);
    nodes = r.report.bt_nodes;
    levels = r.report.levels.size();
  }
  state.counters["bt_nodes"] = static_cast<double>(nodes);
  state.counters["levels"] = static_cast<double>(levels);
  state.counters["rows"] = static_cast<double>(d.size());
}

void BM_learn_bt_paper3(benchmark::State& state) {
  run(state, paper3());
}
void BM_learn_bt_random10(benchmark::State& state) {
  run(state, random10(7));
}

}  // namespace

BENCHMARK(BM_learn_bt_paper3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_learn_bt_random10)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
