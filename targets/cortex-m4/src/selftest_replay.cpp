// QEMU self-test on recorded inputs: the generated model (fw_model.hpp) replays episodes the host
// simulator recorded (tools/size-report: learned_cycle_driver record, tools/replay_to_cpp), one
// rt::step per recorded cycle, with the controller configuration of the recording. It reports
// the cycle meter's worst and median, the stack high-water mark, and the largest difference
// between the float command on the M4F and the host double build's command (position in
// nanometres, orientation in nanoradians). Exit code 0 when every episode ran without a fault and
// the differences stay within 1e-5 m and 1e-5 rad.
#include <cmath>

#include "btdmp/rt/controller.hpp"
#include "cycle_meter.hpp"
#include "fw_model.hpp"
#include "replay.hpp"
#include "semihost.hpp"
#include "startup.hpp"
#include "trace_storage.hpp"

using namespace btdmp;
namespace sh = btdmp::fw::semihost;

namespace {

constinit rt::ControllerCore core{};
constinit rt::NodeState nodes[fw_capacity.nodes > 0 ? fw_capacity.nodes : 1]{};
constinit rt::FeatureFilterStorage<fw_capacity.features> filter{};

rt::Config config_of(const fw::ReplayConfig& r) {
  rt::Config c;
  c.period_us = r.period_us;
  c.bt_divisor = static_cast<std::uint16_t>(r.bt_divisor);
  c.tau_scale = r.tau_scale;
  c.watchdog_us = r.watchdog_us;
  c.end_hold_us = r.end_hold_us;
  c.limits.max_speed = r.max_speed;
  c.limits.max_acceleration = r.max_acceleration;
  c.limits.max_angular_speed = r.max_angular_speed;
  c.limits.max_angular_acceleration = r.max_angular_acceleration;
  for (int i = 0; i < 3; ++i) {
    c.limits.box_min[i] = r.box_min[i];
    c.limits.box_max[i] = r.box_max[i];
  }
  return c;
}

// Rotation angle between two unit quaternions, from the vector part of conj(b) (x) a: it is
// sin(angle / 2), which float resolves near 0 (a dot product's cos does not).
rt::real angle_between(const rt::real* a, const float* b) {
  const rt::real x = b[0] * a[1] - b[1] * a[0] - b[2] * a[3] + b[3] * a[2];
  const rt::real y = b[0] * a[2] + b[1] * a[3] - b[2] * a[0] - b[3] * a[1];
  const rt::real z = b[0] * a[3] - b[1] * a[2] + b[2] * a[1] - b[3] * a[0];
  const rt::real s = std::sqrt(x * x + y * y + z * z);
  return rt::real(2) * std::asin(s < rt::real(1) ? s : rt::real(1));
}

struct Difference {
  std::int32_t nm = -1;    // largest position difference, nanometres (-1: a fault)
  std::int32_t nrad = -1;  // largest orientation difference, nanoradians
};

// Replays one episode; returns the largest command differences.
Difference replay(const fw::ReplayEpisode& episode) {
  const rt::Storage storage{nodes,        fw_capacity.nodes, fw::trace_log<fw_capacity.trace>(),
                            nullptr,      nullptr,           0,
                            filter.view()};
  if (!rt::init(core, fw_model(), fw_capacity, config_of(fw::kReplayConfig), storage).ok())
    return {};
  rt::real worst = 0;
  rt::real worst_angle = 0;
  for (std::uint32_t k = 0; k < episode.count; ++k) {
    const fw::ReplayCycle& c = episode.cycles[k];
    rt::Inputs in{};
    in.now_us = c.now_us;
    in.stamp_us = c.stamp_us;
    for (int i = 0; i < 3; ++i) in.position[i] = c.position[i];
    for (int i = 0; i < 4; ++i) in.quaternion[i] = c.quaternion[i];
    for (int i = 0; i < 8; ++i) in.features[i] = c.features[i];
    rt::Outputs out{};
    fw::meter::begin();
    rt::step(core, in, out);
    fw::meter::end();
    if (out.fault != rt::Fault::None) return {};
    for (int i = 0; i < 3; ++i)
      worst = std::fmax(worst, std::fabs(out.position[i] - c.expected[i]));
    worst_angle = std::fmax(worst_angle, angle_between(out.quaternion, c.expected_quaternion));
  }
  return {static_cast<std::int32_t>(worst * rt::real(1e9)),
          static_cast<std::int32_t>(worst_angle * rt::real(1e9))};
}

}  // namespace

void btdmp::fw::on_fault() {
  sh::write("selftest_replay: fault exception\n");
  sh::exit(3);
}

int main() {
  fw::meter::start();
  // tools/size-report runs this 40 times with -append j = 0..39 (cycle_meter.hpp: exact
  // counts); the first recorded measurement is an empty begin/end pair, the overhead.
  const std::uint32_t j = sh::last_argument(0);
  fw::meter::shift(j);
  fw::meter::record();
  fw::meter::begin();
  fw::meter::end();
  // The second: exactly 4000 NOPs, which the exact count must find (tools/size-report checks).
  fw::meter::begin();
  asm volatile(".rept 4000\n nop\n .endr" ::: "memory");
  fw::meter::end();
  bool ok = true;
  for (unsigned e = 0; e < fw::kReplayEpisodeCount; ++e) {
    const Difference d = replay(fw::kReplayEpisodes[e]);
    sh::write_line("episode_max_command_difference_nm", d.nm);
    sh::write_line("episode_max_angle_difference_nrad", d.nrad);
    // The bounds, 1e-5 m and 1e-5 rad, against the double build.
    ok &= d.nm >= 0 && d.nm <= 10'000 && d.nrad >= 0 && d.nrad <= 10'000;
  }
  fw::report_meter();
  std::uint32_t recorded = 0;
  const std::uint8_t* steps = fw::meter::recorded(recorded);
  sh::write_line("shift", static_cast<std::int32_t>(j));
  sh::write("steps_begin\n");
  sh::write_hex(steps, recorded);
  sh::write("steps_end\n");
  sh::write_line("stack_high_water", static_cast<std::int32_t>(fw::stack_high_water()));
  sh::write(ok ? "selftest_replay: pass\n" : "selftest_replay: FAIL\n");
  sh::exit(ok ? 0 : 1);
}
