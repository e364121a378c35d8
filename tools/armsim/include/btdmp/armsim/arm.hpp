// The arm's end of the CAN protocol (docs/can.md, "btdmp armsim"): the ODE plant of a trial
// (sim::TrialScene) behind the bus. Per cycle it samples the plant, sends feedback, features and
// SYNC, waits for the controller's setpoint of that SYNC (lockstep, bounded by a wall timeout),
// commands the plant with it and steps the plant one period. The trial ends and is judged as
// `btdmp sim` judges it.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "btdmp/armsim/transport.hpp"
#include "btdmp/rt/can.hpp"
#include "btdmp/sim/sim.hpp"

namespace btdmp::armsim {

enum class Direction : std::uint8_t { Sent, Received };

struct ArmConfig {
  rt::can::Link link{};
  std::uint32_t period_us = 1000;  // bus cycle; a whole number of 1 ms plant steps
  int setpoint_timeout_ms = 2000;  // wall time to wait for a setpoint before counting it missing
  int startup_timeout_ms = 30000;  // wall time to wait for the controller's first status
  // Wall time to wait for the answer to Start (a status in Running) before taking it as refused:
  // its own limit, so that a short setpoint timeout (a lossy bus under an emulator) does not make
  // a slow first answer look like a refusal.
  int start_timeout_ms = 2000;
  std::uint32_t heartbeat_us = 100'000;  // the arm's heartbeat period, bus time
  std::uint64_t model_hash = 0;          // sent with Start
  // A fault in the controller's status ends the trial (as in `btdmp sim`), unless this is set:
  // then the arm sends ResetFault `reset_after` cycles after the fault is first reported and the
  // trial goes on.
  bool reset_faults = false;
  std::uint32_t reset_after = 50;
  // Every frame sent or received, with the arm's bus time (SYNCs sent x period), for the log.
  std::function<void(const rt::can::Frame&, Direction, std::uint64_t bus_us)> on_frame;
};

struct ArmResult {
  sim::TrialResult trial;
  std::uint32_t cycles = 0;             // plant cycles run after Start
  std::uint32_t setpoints = 0;          // setpoints received in time
  std::uint32_t missing_setpoints = 0;  // cycles that kept the last command
  std::uint32_t e2e_errors = 0;         // frames the arm's E2E receiver rejected
  std::uint32_t emcy = 0;               // controller EMCY frames with a non-zero code
  std::uint32_t resets = 0;             // ResetFault commands sent
  std::vector<std::string> faults;      // fault codes the status reported, in order
};

// Bad input the arm detects (the controller refuses Start: another model). what() names it.
class ArmError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Runs one trial over `bus`. Throws sim::SimError on a bad model or configuration, ArmError when
// the controller never reports or refuses Start, TransportError on I/O failure.
ArmResult run_arm(Transport& bus, const rt::Model& model, const sim::ModelNames& names,
                  const sim::TrialConfig& trial, const ArmConfig& config);

// "stale-input", "sync-lost", ...: the status frame's fault field as a trial reason names it.
std::string fault_name(std::uint8_t code);

}  // namespace btdmp::armsim
