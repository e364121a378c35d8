// btdmp sim: run a learned model in the simulated scoop scene (tools/sim) over many seeded
// trials and report successes, failure reasons, the actions run and the tracking error.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "btdmp/extras/cpu_time.hpp"
#include "btdmp/sim/sim.hpp"
#include "commands.hpp"

namespace btdmp::cli {
namespace {

struct SimArgs {
  std::string model;
  std::string scenario;
  int trials = 1;
  std::uint64_t seed = 1;
  std::vector<std::string> disturb;
  double time_limit = 30.0;
  double flip_prob = 0.0;
  std::string profile = "ideal";
  CLI::Option* flip_option = nullptr;
  double end_hold = 0.0;
  CLI::Option* end_hold_option = nullptr;  // unset: sim::default_end_hold of model and profile
  bool json = false;
  std::string trace;
};

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string out;
  for (const std::string& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

// --trace: one CSV row per control cycle of trial 0.
class TraceWriter {
 public:
  TraceWriter(const std::string& path, const sim::ModelNames& names) : out_(path), names_(names) {
    if (!out_) throw std::runtime_error("cannot write '" + path + "'");
    out_
        << "t,cmd_x,cmd_y,cmd_z,cmd_qw,cmd_qx,cmd_qy,cmd_qz,x,y,z,qw,qx,qy,qz,ball_x,ball_y,ball_z,"
           "action";
    for (const std::string& f : names.features) out_ << ',' << f;
    out_ << '\n';
  }
  void write(const sim::StepRecord& s) {
    char line[512];
    const plant::Pose& c = s.commanded;
    const plant::Pose& a = s.actual;
    std::snprintf(line, sizeof line,
                  "%.3f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,"
                  "%.4f,%.4f,%.4f,",
                  s.t, c.p.x(), c.p.y(), c.p.z(), c.q.w(), c.q.x(), c.q.y(), c.q.z(), a.p.x(),
                  a.p.y(), a.p.z(), a.q.w(), a.q.x(), a.q.y(), a.q.z(), s.ball.x(), s.ball.y(),
                  s.ball.z());
    out_ << line << (s.action < 0 ? "" : names_.actions[static_cast<std::size_t>(s.action)]);
    for (std::size_t i = 0; i < names_.features.size(); ++i) out_ << ',' << s.features[i];
    out_ << '\n';
  }

 private:
  std::ofstream out_;
  const sim::ModelNames& names_;
};

void print_trial(const sim::TrialResult& r, double cpu) {
  char head[160];
  std::snprintf(head, sizeof head, "seed %-4llu %-7s %6.2f s  %5.0f ms CPU  ",
                static_cast<unsigned long long>(r.seed), r.success ? "success" : "FAILURE",
                r.duration, cpu * 1000.0);
  std::cout << head << (r.success ? "" : r.reason + "  ") << "actions: " << join(r.actions, " ")
            << "\n";
}

void print_summary(const sim::Summary& s, double cpu) {
  std::printf(
      "%d/%d successes; tracking error median %.2f mm (std %.2f), %.2f mrad (std %.2f); "
      "%.0f ms CPU per trial; ODE messages %llu\n",
      s.successes, s.trials, s.translation.median * 1e3, s.translation.std * 1e3,
      s.orientation.median * 1e3, s.orientation.std * 1e3, cpu * 1000.0 / s.trials,
      static_cast<unsigned long long>(plant::Plant::ode_message_count()));
  std::printf("success_rate %g\n", s.success_rate);
}

nlohmann::json to_json(const std::vector<sim::TrialResult>& results, const std::vector<double>& cpu,
                       double end_hold) {
  const sim::Summary s = sim::summarize(results);
  nlohmann::json trials = nlohmann::json::array();
  for (std::size_t i = 0; i < results.size(); ++i) {
    const sim::TrialResult& r = results[i];
    trials.push_back({{"seed", r.seed},
                      {"outcome", r.success ? "success" : "failure"},
                      {"reason", r.reason},
                      {"duration", r.duration},
                      {"cpu_seconds", cpu[i]},
                      {"actions", r.actions}});
  }
  return {{"success_rate", s.success_rate},
          {"end_hold_s", end_hold},
          {"successes", s.successes},
          {"ode_messages", plant::Plant::ode_message_count()},
          {"trials", trials},
          {"tracking_error",
           {{"translation_m", {{"median", s.translation.median}, {"std", s.translation.std}}},
            {"orientation_rad", {{"median", s.orientation.median}, {"std", s.orientation.std}}}}}};
}

int run_sim(const SimArgs& a) {
  sim::TrialConfig config;
  config.scenario = sim::parse_trial_scenario(a.scenario);
  for (const std::string& d : a.disturb)
    config.disturbances.push_back(sim::parse_disturbance_spec(d));
  if (a.trials < 1) throw std::runtime_error("--trials must be at least 1");
  if (!(a.time_limit > 0.0)) throw std::runtime_error("--time-limit must be positive");
  config.time_limit = a.time_limit;
  sim::apply_profile(config, *plant::parse_profile(a.profile));
  // --flip-prob replaces the profile's flips (to test a model at a harder sensor).
  if (a.flip_option->count() > 0) config.flip_prob = a.flip_prob;
  if (a.end_hold_option->count() > 0) {
    if (!(a.end_hold >= 0.0 && a.end_hold <= 10.0)) {
      throw std::runtime_error("--end-hold must be between 0 and 10 s");
    }
    config.end_hold = a.end_hold;
  }
  const sim::SimModel model(learn::load_model(a.model));

  std::vector<sim::TrialResult> results;
  std::vector<double> cpu;
  for (int i = 0; i < a.trials; ++i) {
    config.seed = a.seed + static_cast<std::uint64_t>(i);
    std::unique_ptr<TraceWriter> trace;
    if (i == 0 && !a.trace.empty()) {
      trace = std::make_unique<TraceWriter>(a.trace, model.names());
      config.on_step = [&trace](const sim::StepRecord& s) { trace->write(s); };
    } else {
      config.on_step = nullptr;
    }
    const double c0 = cpu_seconds();
    results.push_back(sim::run_trial(model.model(), model.names(), config));
    cpu.push_back(cpu_seconds() - c0);
    if (!a.json) print_trial(results.back(), cpu.back());
  }
  if (a.json) {
    const double hold =
        config.end_hold.value_or(sim::default_end_hold(model.model(), config.profile));
    std::cout << to_json(results, cpu, hold).dump(2) << "\n";
  } else {
    double total = 0.0;
    for (double c : cpu) total += c;
    print_summary(sim::summarize(results), total);
  }
  return 0;
}

}  // namespace

void add_sim_commands(CLI::App& app, Result& result) {
  auto a = std::make_shared<SimArgs>();
  CLI::App* c = app.add_subcommand(
      "sim", "Run a model in the simulated scoop scene: the runtime against the ODE plant");
  c->add_option("MODEL", a->model, "model.json")->required();
  c->add_option("--scenario", a->scenario, "starting scene: O1, O2 or O3")->required();
  c->add_option("--trials", a->trials, "number of trials (seeds SEED, SEED+1, ...)")
      ->capture_default_str();
  c->add_option("--seed", a->seed, "seed of the first trial")->capture_default_str();
  c->add_option("--disturb", a->disturb,
                "KIND@SECONDS (repeatable): S1-occupied, S1-free, OBS, OBS-free, ball-drop");
  c->add_option("--time-limit", a->time_limit, "simulated seconds per trial")
      ->capture_default_str();
  c->add_option("--profile", a->profile,
                "sensors: ideal or realistic (3 mm / 0.03 rad, latency 1-2 frames, 1 % flips, "
                "ball +-2 cm)")
      ->check(CLI::IsMember({"ideal", "realistic"}))
      ->capture_default_str();
  a->flip_option =
      c->add_option("--flip-prob", a->flip_prob,
                    "probability a feature reads inverted in a frame (default: the profile's)")
          ->check(CLI::Range(0.0, 1.0))
          ->capture_default_str();
  a->end_hold_option = c->add_option(
      "--end-hold", a->end_hold,
      "s the last DMP of an action keeps playing before it succeeds (0 = none; default: "
      "max(0.1, the model's largest debounce + the profile's largest latency + one frame))");
  c->add_flag("--json", a->json, "print the results as JSON");
  c->add_option("--trace", a->trace, "CSV of every control cycle of the first trial");
  c->callback([a, &result] { result.exit_code = run_sim(*a); });
}

}  // namespace btdmp::cli
