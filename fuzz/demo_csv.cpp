// libFuzzer target: arbitrary bytes as a demonstration file. Parsing must either succeed or
// throw DemoError; whatever parses is split into trajectories, resampled if needed, and its first
// trajectory fitted and rolled out with the runtime integrator, so those paths see odd values too.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <sstream>
#include <stdexcept>
#include <string>

#include "btdmp/learn/demo.hpp"
#include "btdmp/learn/dmp_fit.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace btdmp::learn;
  DemoOptions options;
  options.min_samples = 3;
  options.max_line_bytes = 1024;  // small enough for the fuzzer to reach the cap
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const Demo demo = parse_demo(in, "fuzz.csv", options);
    const std::vector<Trajectory> trajectories = split_trajectories(demo, options);
    PoseSeries pose = trajectories.front().pose;
    if (is_nonuniform(pose)) pose = resample_uniform(pose);
    if (pose.size() >= 2 && pose.size() <= 256) {
      const FitTargets targets = prepare_fit(pose);
      const DmpParams dmp = fit_dmp(targets, 10, 3.0);
      if (targets.dt > 0) rollout(dmp, targets.start, targets.dt, pose.size());
    }
  } catch (const DemoError&) {
    // The expected outcome for most inputs.
  } catch (const std::runtime_error&) {
    // rollout: the runtime refused a degenerate DMP (e.g. non-finite constants).
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
