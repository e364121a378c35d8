// Checks on a candump log of the protocol (docs/can.md, "btdmp can-check" and "btdmp replay").
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "btdmp/armsim/candump.hpp"
#include "btdmp/rt/can.hpp"
#include "btdmp/rt/can_node.hpp"
#include "btdmp/rt/controller.hpp"
#include "dbc.hpp"

namespace btdmp::armsim {

// The DBC the build embeds (targets/can/btdmp.dbc), parsed.
const dbc::Database& protocol_dbc();

struct CheckReport {
  std::uint32_t frames = 0;
  std::uint32_t e2e_errors = 0;         // frames a role's fresh Receiver did not take as Ok
  std::uint32_t invalid_frames = 0;     // unknown id, other bus's layout, DBC or codec mismatch
  std::uint32_t sync = 0;               // SYNCs after the first Start command
  std::uint32_t setpoints = 0;          // complete setpoints after it
  std::uint32_t missing_setpoints = 0;  // SYNC periods without a setpoint
  std::uint32_t extra_setpoints = 0;    // setpoints beyond one in a SYNC period
  std::uint32_t limit_violations = 0;   // setpoints beyond the controller's limits (below)
  // Stale-input holds: SYNC periods from the last feedback the controller could accept (E2E as
  // its receiver checks it) to the first EMCY after it reporting Fault::StaleInput; the largest
  // over the outages, -1 = none.
  std::int32_t stale_hold_cycles = -1;
  bool started = false;               // a Start command was seen
  std::vector<std::string> problems;  // the first few findings, "line N: ..."
  bool ok() const {
    return started && sync > 0 && e2e_errors == 0 && invalid_frames == 0 &&
           missing_setpoints == 0 && extra_setpoints == 0 && limit_violations == 0;
  }
};

// The indices of the setpoints that command more than the limits allow: speed, angular speed,
// the step between two consecutive setpoints (position, velocity, angular velocity) over the
// periods between them, each with the wire's quantisation as allowance (docs/can.md, "Signals and
// scalings"). periods[i] is the number of periods from setpoint i - 1 to setpoint i (the SYNCs
// between them: more than 1 where setpoints are missing from the log); empty = 1 each.
std::vector<std::size_t> limit_violations(const std::vector<rt::can::SetpointMsg>& setpoints,
                                          const rt::Limits& limits, double period_s,
                                          rt::can::Bus bus,
                                          const std::vector<std::uint32_t>& periods = {});

// `limits` and `period_us` are the controller's (its defaults: rt::Limits{} and the bus's cycle).
CheckReport check_log(const std::vector<LogFrame>& log, const rt::can::Link& link,
                      const dbc::Database& db, const rt::Limits& limits = {},
                      std::uint32_t period_us = 0);

struct ReplayReport {
  std::uint32_t replayed_setpoints = 0;  // setpoint messages the fresh node produced
  std::uint32_t logged_frames = 0;       // setpoint frames in the log
  std::uint32_t mismatches = 0;          // setpoint frames that differ, are missing or extra
  std::int64_t first_mismatch = -1;      // index of the first differing setpoint frame
};

// Feeds the frames the controller received (SYNC, feedback, features, commands, the arm's
// heartbeat and EMCY), in log order with the log's stamps as its clock, to a fresh controller and
// can_node (SYNC pacing), and compares the setpoint frames it sends with the log's, bit for bit.
// Throws sim::SimError when the runtime or the node rejects the model or configuration.
ReplayReport replay_log(const std::vector<LogFrame>& log, const rt::Model& model,
                        const rt::Config& config, const rt::can::NodeConfig& node);

}  // namespace btdmp::armsim
