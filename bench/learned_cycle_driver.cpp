// The control cycle of a learned model, cycle by cycle, as it runs in the simulator.
//   learned_cycle_driver record MODEL.json O1|O2|O3 FILE   one simulated trial (runtime + ODE
//       plant); writes the controller's configuration and every cycle's inputs and outputs
//   learned_cycle_driver replay MODEL.json FILE FLAGS      the controller alone on those inputs;
//       fails unless every output is the recorded one, bit for bit; FLAGS gets one line per
//       cycle: the action playing after it (-1 = none)
// tools/count-instructions runs `replay` under callgrind with a dump after setup_done() and after
// each rt::step, so dump 1 holds the set-up and dump k + 1 control cycle k (plus the few
// instructions of the replay loop): the first cycle, which starts the first action, counts too.
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <string>
#include <vector>

#include "btdmp/learn/model.hpp"
#include "btdmp/sim/sim.hpp"

namespace {

using namespace btdmp;

// The end of the set-up, for callgrind's --dump-after (kept out of line and not folded away).
[[gnu::noinline]] void setup_done() {
  asm volatile("");
}

struct Cycle {
  rt::Inputs in;
  rt::Outputs out;
};

int record(const sim::SimModel& model, const char* scenario_name, const char* path) {
  const auto scenario = plant::parse_scenario(scenario_name);
  if (!scenario) throw std::runtime_error(std::string("unknown scenario '") + scenario_name + "'");
  std::ofstream file(path, std::ios::binary);
  sim::TrialConfig config;
  config.scenario = *scenario;
  bool first = true;
  config.on_cycle = [&](const rt::Config& c, const rt::Inputs& in, const rt::Outputs& out) {
    if (first) file.write(reinterpret_cast<const char*>(&c), sizeof c);
    first = false;
    const Cycle cycle{in, out};
    file.write(reinterpret_cast<const char*>(&cycle), sizeof cycle);
  };
  const sim::TrialResult r = sim::run_trial(model.model(), model.names(), config);
  std::printf("learned_cycle_driver: %s %s in %.3f s\n", scenario_name,
              r.success ? "success" : "failure", r.duration);
  return file ? 0 : 1;
}

int replay(const sim::SimModel& model, const char* path, const char* flags_path) {
  std::ifstream file(path, std::ios::binary);
  rt::Config config;
  file.read(reinterpret_cast<char*>(&config), sizeof config);
  std::vector<Cycle> cycles;
  for (Cycle c; file.read(reinterpret_cast<char*>(&c), sizeof c);) cycles.push_back(c);
  const rt::Model& m = model.model();
  std::vector<rt::NodeState> nodes(m.node_count);
  rt::Trace<256> trace;
  rt::Capacity cap = rt::required_capacity(m);
  cap.trace = 256;
  // A tick memo as Controller<C> has one, sized from the model.
  std::vector<rt::NodeState> before(m.node_count);
  rt::TickMemo memo;
  memo.before = before.data();
  memo.capacity = m.node_count;
  // And room for every DMP's start constants, as Controller<C> has with C.dmps = dmp_count.
  std::vector<rt::DmpConstants> constants(m.dmp_count);
  rt::FeatureFilterStorage<rt::kMaxFeatures> filter;
  rt::ControllerCore core;
  const rt::Storage storage{
      nodes.data(),     static_cast<std::uint32_t>(nodes.size()),     &trace.log,   &memo,
      constants.data(), static_cast<std::uint32_t>(constants.size()), filter.view()};
  if (!rt::init(core, m, cap, config, storage).ok()) throw std::runtime_error("init failed");
  std::vector<rt::Outputs> outs(cycles.size());
  setup_done();
  for (std::size_t k = 0; k < cycles.size(); ++k) rt::step(core, cycles[k].in, outs[k]);
  std::ofstream flags(flags_path);
  for (std::size_t k = 0; k < cycles.size(); ++k) {
    if (std::memcmp(&outs[k], &cycles[k].out, sizeof(rt::Outputs)) != 0) {
      throw std::runtime_error("cycle " + std::to_string(k) + ": replay differs from the trial");
    }
    flags << (outs[k].active_action == rt::kNoAction ? -1 : int(outs[k].active_action)) << '\n';
  }
  std::printf("learned_cycle_driver: replayed %zu cycles bit for bit\n", cycles.size());
  return flags ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const bool rec = argc == 5 && std::strcmp(argv[1], "record") == 0;
  const bool rep = argc == 5 && std::strcmp(argv[1], "replay") == 0;
  if (!rec && !rep) {
    std::fprintf(stderr,
                 "usage: learned_cycle_driver record MODEL.json O1|O2|O3 FILE\n"
                 "       learned_cycle_driver replay MODEL.json FILE FLAGS\n");
    return 2;
  }
  try {
    const sim::SimModel model(learn::load_model(argv[2]));
    return rec ? record(model, argv[3], argv[4]) : replay(model, argv[3], argv[4]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "learned_cycle_driver: %s\n", e.what());
    return 1;
  }
}
