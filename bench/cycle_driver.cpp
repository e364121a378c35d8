// Runs the cycle workload for a given number of cycles; tools/count-instructions runs it under
// callgrind at two lengths and takes the difference, so set-up cost cancels out.
//   cycle_driver tick|cycle|reactive-tick|reactive-cycle CYCLES
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "cycle_workload.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: cycle_driver tick|cycle|reactive-tick|reactive-cycle CYCLES\n");
    return 2;
  }
  const bool reactive = std::strncmp(argv[1], "reactive-", 9) == 0;
  const char* mode = reactive ? argv[1] + 9 : argv[1];
  const long cycles = std::strtol(argv[2], nullptr, 10);
  btdmp::bench::CycleWorkload work;
  if (!work.setup(reactive)) {
    std::fprintf(stderr, "cycle_driver: the workload did not reach its steady state\n");
    return 1;
  }
  unsigned running = 0;
  if (std::strcmp(mode, "tick") == 0) {
    for (long i = 0; i < cycles; ++i) running += work.tick() == btdmp::rt::Status::Running;
  } else if (std::strcmp(mode, "cycle") == 0) {
    for (long i = 0; i < cycles; ++i) {
      work.cycle();
      running += work.outputs().status == btdmp::rt::Status::Running;
    }
  } else {
    std::fprintf(stderr, "cycle_driver: unknown mode %s\n", argv[1]);
    return 2;
  }
  // Every measured cycle must have seen the steady state, or the count measures something else.
  if (running != static_cast<unsigned>(cycles) || work.outputs().active_action != 8) {
    std::fprintf(stderr, "cycle_driver: left the steady state (%u of %ld running)\n", running,
                 cycles);
    return 1;
  }
  return 0;
}
