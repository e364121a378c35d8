// btdmp armsim: the ODE arm of one trial behind the CAN protocol (tools/armsim, docs/can.md).
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "btdmp/armsim/arm.hpp"
#include "btdmp/armsim/candump.hpp"
#include "btdmp/armsim/check.hpp"
#include "btdmp/armsim/loopback.hpp"
#include "btdmp/learn/model.hpp"
#include "commands.hpp"

namespace btdmp::cli {
namespace {

namespace can = rt::can;

struct ArmsimArgs {
  std::string can_iface;
  std::string slcan;
  bool loopback = false;
  std::string scenario;
  std::string model;
  std::string bus = "fd";
  std::vector<std::string> disturb;
  std::uint64_t seed = 1;
  std::string profile = "ideal";
  std::uint32_t period_us = 0;  // 0 = the bus's: 1000 on FD, 2000 on classic
  double time_limit = 30.0;
  std::string log;
  bool reset_faults = false;
  int setpoint_timeout_ms = 2000;
  int startup_timeout_ms = 30000;
  int start_timeout_ms = 2000;
};

std::unique_ptr<armsim::Transport> open_transport(const ArmsimArgs& a, const sim::SimModel& m,
                                                  const sim::TrialScene& probe, can::Link link) {
  const int chosen =
      (a.can_iface.empty() ? 0 : 1) + (a.slcan.empty() ? 0 : 1) + (a.loopback ? 1 : 0);
  if (chosen != 1)
    throw sim::SimError("give exactly one of --can IFACE, --slcan SOCKET, --loopback");
  if (a.loopback) {
    armsim::LoopbackConfig lc;
    lc.controller = probe.controller_config();
    lc.controller.period_us = a.period_us;
    lc.node.link = link;
    return std::make_unique<armsim::Loopback>(m.model(), lc);
  }
  if (!a.slcan.empty()) return armsim::open_slcan(a.slcan);
  return armsim::open_socketcan(a.can_iface, link);
}

int run_armsim(ArmsimArgs a) {
  sim::TrialConfig config;
  config.scenario = sim::parse_trial_scenario(a.scenario);
  for (const std::string& d : a.disturb)
    config.disturbances.push_back(sim::parse_disturbance_spec(d));
  sim::apply_profile(config, *plant::parse_profile(a.profile));
  if (!(a.time_limit > 0.0)) throw sim::SimError("--time-limit must be positive");
  config.time_limit = a.time_limit;
  config.seed = a.seed;
  const can::Link link{a.bus == "fd" ? can::Bus::Fd : can::Bus::Classic, 1, 2};
  if (a.period_us == 0) a.period_us = link.bus == can::Bus::Fd ? 1000 : 2000;
  const sim::SimModel model(learn::load_model(a.model));
  const sim::TrialScene probe(model.model(), model.names(), config);  // checks the model
  std::unique_ptr<armsim::Transport> bus = open_transport(a, model, probe, link);

  armsim::ArmConfig ac;
  ac.link = link;
  ac.period_us = a.period_us;
  ac.model_hash = model.model().hash;
  ac.reset_faults = a.reset_faults;
  ac.setpoint_timeout_ms = a.setpoint_timeout_ms;
  ac.startup_timeout_ms = a.startup_timeout_ms;
  ac.start_timeout_ms = a.start_timeout_ms;
  std::ofstream log;
  if (!a.log.empty()) {
    log.open(a.log);
    if (!log) throw sim::SimError("cannot write '" + a.log + "'");
    const std::string iface = bus->name();
    ac.on_frame = [&log, iface](const can::Frame& f, armsim::Direction, std::uint64_t t) {
      log << armsim::format_log_line(f, t, iface) << '\n';
    };
  }
  const armsim::ArmResult r = armsim::run_arm(*bus, model.model(), model.names(), config, ac);
  std::printf("seed %llu %s %.2f s%s%s\n", static_cast<unsigned long long>(r.trial.seed),
              r.trial.success ? "success" : "FAILURE", r.trial.duration,
              r.trial.success ? "" : "  ", r.trial.reason.c_str());
  std::string actions;
  for (const std::string& s : r.trial.actions) actions += (actions.empty() ? "" : " ") + s;
  std::printf("actions: %s\n", actions.c_str());
  std::printf("cycles %u\nsetpoints %u\nmissing_setpoints %u\ne2e_errors %u\nemcy %u\n", r.cycles,
              r.setpoints, r.missing_setpoints, r.e2e_errors, r.emcy);
  std::printf("success %d\n", r.trial.success ? 1 : 0);
  return r.trial.success ? 0 : 1;
}

can::Link link_of(const std::string& bus) {
  return can::Link{bus == "fd" ? can::Bus::Fd : can::Bus::Classic, 1, 2};
}

struct LogArgs {
  std::string log;
  std::string bus = "fd";
  std::string model;
  std::uint32_t period_us = 0;
  std::uint32_t watchdog_us = 0;  // 0 = ten periods, btdmp-controller's default
  std::uint32_t end_hold_us = 100'000;
  std::uint32_t sync_timeout_us = 50'000;  // btdmp-controller's default
};

int run_can_check(const LogArgs& a) {
  const std::vector<armsim::LogFrame> log = armsim::read_log_file(a.log);
  const armsim::CheckReport r =
      armsim::check_log(log, link_of(a.bus), armsim::protocol_dbc(), rt::Limits{}, a.period_us);
  for (const std::string& p : r.problems) std::cerr << "can-check: " << p << "\n";
  if (!r.started) std::cerr << "can-check: no Start command in the log\n";
  std::printf("frames %u\ne2e_errors %u\ninvalid_frames %u\nextra_setpoints %u\n", r.frames,
              r.e2e_errors, r.invalid_frames, r.extra_setpoints);
  std::printf("limit_violations %u\nstale_hold_cycles %d\n", r.limit_violations,
              r.stale_hold_cycles);
  std::printf("sync %u\nsetpoints %u\nmissing_setpoints %u\n", r.sync, r.setpoints,
              r.missing_setpoints);
  return r.ok() ? 0 : 1;
}

int run_replay(const LogArgs& a) {
  const std::vector<armsim::LogFrame> log = armsim::read_log_file(a.log);
  const sim::SimModel model(learn::load_model(a.model));
  rt::Config config;
  const can::Link link = link_of(a.bus);
  config.period_us = a.period_us != 0 ? a.period_us : link.bus == can::Bus::Fd ? 1000 : 2000;
  config.watchdog_us = a.watchdog_us != 0 ? a.watchdog_us : 10 * config.period_us;
  config.end_hold_us = a.end_hold_us;
  can::NodeConfig node;
  node.link = link;
  // On the log's clock: a gap between SYNCs longer than the controller's timeout holds it
  // (SyncLost), in the replay as it would have in the run.
  node.sync_timeout_us = a.sync_timeout_us;
  const armsim::ReplayReport r = armsim::replay_log(log, model.model(), config, node);
  if (r.first_mismatch >= 0)
    std::cerr << "replay: setpoint frame " << r.first_mismatch << " is the first that differs\n";
  std::printf("logged_setpoint_frames %u\nreplayed_setpoints %u\nmismatches %u\n", r.logged_frames,
              r.replayed_setpoints, r.mismatches);
  return r.mismatches == 0 && r.replayed_setpoints > 0 ? 0 : 1;
}

// Exit 2 on bad input (unreadable or malformed log, bad model), as armsim.
template <typename F>
void guarded(Result& result, F&& f) {
  try {
    result.exit_code = f();
  } catch (const std::exception& e) {
    std::cerr << "btdmp: error: " << e.what() << "\n";
    result.exit_code = 2;
  }
}

void add_log_commands(CLI::App& app, Result& result) {
  auto a = std::make_shared<LogArgs>();
  CLI::App* c = app.add_subcommand(
      "can-check", "Check a candump -l log: codec, DBC, E2E per role, one setpoint per SYNC");
  c->add_option("LOG", a->log, "candump -l log")->required();
  c->add_option("--bus", a->bus, "fd or classic")
      ->check(CLI::IsMember({"fd", "classic"}))
      ->capture_default_str();
  c->add_option("--period-us", a->period_us,
                "the controller's period, for the limits check (default 1000 fd, 2000 classic)");
  c->callback([a, &result] { guarded(result, [&] { return run_can_check(*a); }); });

  auto b = std::make_shared<LogArgs>();
  CLI::App* r = app.add_subcommand(
      "replay", "Re-run a fresh controller on a candump log; compare its setpoints bit for bit");
  r->add_option("LOG", b->log, "candump -l log")->required();
  r->add_option("--model", b->model, "model.json the controller ran")->required();
  r->add_option("--bus", b->bus, "fd or classic")
      ->check(CLI::IsMember({"fd", "classic"}))
      ->capture_default_str();
  r->add_option("--period-us", b->period_us, "control period (default 1000 fd, 2000 classic)");
  r->add_option("--watchdog-us", b->watchdog_us,
                "the controller's watchdog (default ten periods, as btdmp-controller)");
  r->add_option("--end-hold-us", b->end_hold_us, "the controller's end hold")
      ->capture_default_str();
  r->add_option("--sync-timeout-us", b->sync_timeout_us,
                "the controller's SYNC timeout (0 = off), as btdmp-controller's")
      ->capture_default_str();
  r->callback([b, &result] { guarded(result, [&] { return run_replay(*b); }); });
}

}  // namespace

void add_armsim_commands(CLI::App& app, Result& result) {
  auto a = std::make_shared<ArmsimArgs>();
  CLI::App* c = app.add_subcommand(
      "armsim", "The simulated arm on CAN: one trial of the ODE plant behind the protocol");
  c->add_option("--can", a->can_iface, "SocketCAN interface (e.g. vcan0)");
  c->add_option("--slcan", a->slcan, "Unix stream socket speaking SLCAN (QEMU serial chardev)");
  c->add_flag("--loopback", a->loopback, "run the controller node in this process");
  c->add_option("--scenario", a->scenario, "starting scene: O1, O2 or O3");
  c->add_option("--model", a->model, "model.json (the controller's; its hash goes with Start)");
  c->add_option("--bus", a->bus, "fd or classic")
      ->check(CLI::IsMember({"fd", "classic"}))
      ->capture_default_str();
  c->add_option("--disturb", a->disturb,
                "KIND@SECONDS (repeatable): S1-occupied, S1-free, OBS, OBS-free, ball-drop");
  c->add_option("--seed", a->seed, "trial seed")->capture_default_str();
  c->add_option("--profile", a->profile, "sensors: ideal or realistic")
      ->check(CLI::IsMember({"ideal", "realistic"}))
      ->capture_default_str();
  c->add_option("--period-us", a->period_us,
                "bus cycle in us, a multiple of 1000 (default 1000 on fd, 2000 on classic)");
  c->add_option("--time-limit", a->time_limit, "simulated seconds")->capture_default_str();
  c->add_option("--log", a->log, "write every frame sent and received, candump -l format");
  c->add_flag("--reset-faults", a->reset_faults,
              "send ResetFault 50 cycles after a reported fault instead of ending the trial");
  c->add_option("--setpoint-timeout-ms", a->setpoint_timeout_ms,
                "wall time to wait for each setpoint")
      ->capture_default_str();
  c->add_option("--startup-timeout-ms", a->startup_timeout_ms,
                "wall time to wait for the controller's first status")
      ->capture_default_str();
  c->add_option("--start-timeout-ms", a->start_timeout_ms,
                "wall time to wait for the answer to Start before taking it as refused")
      ->capture_default_str();
  add_log_commands(app, result);
  c->callback([a, &result] {
    try {
      result.exit_code = run_armsim(*a);
    } catch (const armsim::TransportError& e) {
      std::cerr << "btdmp: error: " << e.what() << "\n";
      result.exit_code = 1;
    } catch (const std::exception& e) {  // bad input: model, scenario, options, Start refused
      std::cerr << "btdmp: error: " << e.what() << "\n";
      result.exit_code = 2;
    }
  });
}

}  // namespace btdmp::cli
