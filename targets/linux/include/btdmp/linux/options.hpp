// btdmp-controller's command line (docs/can.md, "The Linux controller"). Parsing is a pure
// function so that every refusal is tested on the host: one line naming the problem, exit code 2.
#pragma once

#include <cstdint>
#include <string>

#include "btdmp/rt/can.hpp"
#include "btdmp/rt/can_node.hpp"
#include "btdmp/rt/controller.hpp"

namespace btdmp::linux_target {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  // the interface could not be opened, an I/O error
inline constexpr int kExitUsage = 2;    // bad arguments, a model that does not load or init

struct Options {
  std::string interface;  // --can
  std::string model;      // --model (empty when the model is built in)
  rt::can::Bus bus = rt::can::Bus::Fd;
  std::uint8_t node = 1;      // the controller's CANopen node id
  std::uint8_t arm_node = 2;  // the arm's
  rt::can::Pacing pacing = rt::can::Pacing::Sync;
  std::uint32_t period_us = 0;  // 0: the bus's rate (FD 1000 us = 1 kHz, classic 2000 us = 500 Hz)
  // 0: ten periods (10 ms on FD, 20 ms on classic). Feedback is stamped when it arrives, so this
  // bounds a bus outage: 10 % random loss would need 9 feedback messages lost in a row to reach
  // it (1e-9 per cycle on FD), a 20 ms blackout does reach it.
  std::uint32_t watchdog_us = 0;
  // The last DMP of an action keeps playing this long before the action succeeds: btdmp sim's
  // default (docs/sim.md, sim::TrialConfig::end_hold), so the bus runs the model as sim does.
  std::uint32_t end_hold_us = 100'000;
  // SYNC pacing: hold when no SYNC came for this long while running (NodeConfig); 0 = off.
  std::uint32_t sync_timeout_us = rt::can::NodeConfig{}.sync_timeout_us;
  int sched_fifo = 0;  // SCHED_FIFO priority 1..99; 0 = keep SCHED_OTHER
  bool mlock = false;
  // 0: the bus's status rate (docs/can.md, "Bus load": 100 Hz on FD, 10 Hz on classic, where
  // a faster status would take the load above 50 %).
  std::uint16_t status_every = 0;
  bool help = false;
};

struct ParseResult {
  Options options;
  std::string error;  // empty when the arguments are good (or --help)
  bool ok() const { return error.empty(); }
};

// argv[0] is the program; `builtin_model`: the tables are linked in, so --model is refused.
// A missing --can is not checked here but by require_interface(), which the program calls after
// loading the model: `btdmp-controller --model missing.json` names the missing file.
ParseResult parse_options(int argc, const char* const* argv, bool builtin_model);
std::string require_interface(const Options& o);  // "" when --can was given
std::string usage(const std::string& program, bool builtin_model);

// The period the options ask for: --period-us, else the bus's default rate (docs/can.md,
// "Bus load": 1 kHz on FD, 500 Hz on classic CAN at 1 Mbit/s).
std::uint32_t period_us(const Options& o);
// Cycles between status messages: --status-every, else the bus configuration's rates.
std::uint16_t status_every(const Options& o);
// The watchdog the options ask for: --watchdog-us, else ten periods.
std::uint32_t watchdog_us(const Options& o);
// What rt::init and node_init take.
rt::Config controller_config(const Options& o);
rt::can::NodeConfig node_config(const Options& o);

}  // namespace btdmp::linux_target
