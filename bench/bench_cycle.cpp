// Wall time of one control cycle and of one tree tick on the reference workload.
#include <benchmark/benchmark.h>

#include "cycle_workload.hpp"

namespace {

void run(benchmark::State& state, bool reactive, bool tick_only) {
  btdmp::bench::CycleWorkload work;
  if (!work.setup(reactive)) {
    state.SkipWithError("workload did not reach its steady state");
    return;
  }
  for (auto _ : state) {
    if (tick_only) {
      benchmark::DoNotOptimize(work.tick());
    } else {
      work.cycle();
      benchmark::DoNotOptimize(work.outputs().position[0]);
    }
  }
}

void BM_ControlCycle(benchmark::State& s) { run(s, false, false); }
void BM_BtTick(benchmark::State& s) { run(s, false, true); }
void BM_ControlCycleReactive(benchmark::State& s) { run(s, true, false); }
void BM_BtTickReactive(benchmark::State& s) { run(s, true, true); }

}  // namespace

BENCHMARK(BM_ControlCycle);
BENCHMARK(BM_BtTick);
BENCHMARK(BM_ControlCycleReactive);
BENCHMARK(BM_BtTickReactive);
BENCHMARK_MAIN();
