// The codegen command shared by the standalone btdmp-codegen tool (codegen/tool) and `btdmp
// codegen`: model.json -> NAME_model.hpp / NAME_model.cpp, each rewritten only when its text
// changed (so a build that reruns the command recompiles nothing when the tables are the same).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "btdmp/gen/tables.hpp"

namespace btdmp::gen {

struct CodegenArgs {
  std::string model;
  std::string name;
  std::string out_dir;
  std::string real = "both";  // both, double or float
  std::uint16_t trace = kDefaultTrace;
  std::uint32_t period_us = 1000;  // the period the DMP start constants are for
  bool quiet = false;
};

// argv[1..] of btdmp-codegen: MODEL --name NAME --out-dir DIR [--real both|double|float]
// [--trace N] [--period-us N] [--quiet]. Throws GenError naming the bad or missing argument. `help`
// is set, and nothing else checked, when -h or --help is given.
CodegenArgs parse_codegen_args(const std::vector<std::string>& args, bool& help);

// The usage text of btdmp-codegen.
std::string codegen_usage();

// Generates the two files (generate_files) and returns the one-line summary the tools print
// ("" with --quiet). Throws learn::ModelFileError or GenError.
std::string run_codegen(const CodegenArgs& args);

}  // namespace btdmp::gen
