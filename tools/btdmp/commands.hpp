// Subcommands of the btdmp CLI. Each add_* function registers its subcommands on the app; a
// subcommand's callback stores its exit code in `exit_code`.
#pragma once

#include <CLI/CLI.hpp>

namespace btdmp::cli {

struct Result {
  int exit_code = 0;
};

void add_learn_commands(CLI::App& app, Result& result);  // cmd_learn.cpp: learn, plot, bench
void add_gen_commands(CLI::App& app, Result& result);    // cmd_gen.cpp: codegen, import
void add_plant_commands(CLI::App& app, Result& result);  // cmd_plant.cpp: demo-gen, teacher-check
// cmd_bt.cpp: learn-bt, bt-eval, show, export, merge
void add_bt_commands(CLI::App& app, Result& result);
void add_sim_commands(CLI::App& app, Result& result);  // cmd_sim.cpp: sim
// cmd_experiments.cpp: experiments (the paper's Tables 1 and 2 and the recovery, simulated)
void add_experiments_commands(CLI::App& app, Result& result);
// cmd_armsim.cpp: armsim, can-check, replay (the arm on CAN and the checks on a candump log)
void add_armsim_commands(CLI::App& app, Result& result);

}  // namespace btdmp::cli
