// btdmp: learn behaviour trees of DMPs from demonstrations, inspect them, and run them.
#include <exception>
#include <iostream>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"btdmp: learn behaviour trees of DMPs from demonstrations and run them"};
  app.require_subcommand(1);
  btdmp::cli::Result result;
  btdmp::cli::add_learn_commands(app, result);
  btdmp::cli::add_gen_commands(app, result);
  btdmp::cli::add_plant_commands(app, result);
  btdmp::cli::add_bt_commands(app, result);
  btdmp::cli::add_sim_commands(app, result);
  btdmp::cli::add_experiments_commands(app, result);
  btdmp::cli::add_armsim_commands(app, result);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "btdmp: error: " << e.what() << "\n";
    return 1;
  }
  return result.exit_code;
}
