// QEMU self-test: the hand-written reference model's scripted scene (targets/host-sim/
// run_reference.cpp) on the M4F, SYNC-less, one step per loop iteration. Exit code 0 when the
// actions play in the order the scene implies (Sequence 3: actions 6, 7; at 7 s Sequence 1
// takes over: 0, 1, 2), the root ends in Success without a fault after 7 s + three 5 s DMPs
// (cycle 22001), and the command ends within 5 mm of the last DMP's goal (from the model's
// tables; Success comes at the DMP's duration, end_hold 0, before it has fully converged).
#include <cmath>

#include "btdmp/rt/controller.hpp"
#include "cycle_meter.hpp"
#include "reference_model.hpp"
#include "semihost.hpp"
#include "startup.hpp"

using namespace btdmp;
namespace sh = btdmp::fw::semihost;

namespace {

constinit rt::Controller<test::kReferenceCapacity> controller;
constexpr std::uint16_t kExpectedActions[] = {6, 7, 0, 1, 2};
constexpr int kCycles = 30'000;

// Commanded distance from a DMP's goal, in micrometres.
std::int32_t goal_error_um(const rt::Outputs& out, std::uint16_t dmp) {
  const rt::real* goal = rt::dmp_goal(test::reference_model(true), dmp);
  rt::real sum = 0;
  for (int i = 0; i < 3; ++i) sum += (out.position[i] - goal[i]) * (out.position[i] - goal[i]);
  return static_cast<std::int32_t>(std::sqrt(sum) * rt::real(1e6));
}

}  // namespace

void btdmp::fw::on_fault() {
  sh::write("selftest: fault exception\n");
  sh::exit(3);
}

int main() {
  rt::Config config;
  config.limits.box_min[2] = 0;  // the table, as run_reference
  if (!controller.init(test::reference_model(true), config).ok()) {
    sh::write("selftest: init failed\n");
    sh::exit(2);
  }
  fw::meter::start();
  rt::Inputs in{};
  rt::Outputs out{};
  for (int i = 0; i < 3; ++i) in.position[i] = test::kReferenceStart[i];
  for (int i = 0; i < 4; ++i) in.quaternion[i] = test::kReferenceStart[3 + i];
  const rt::real scene_a[6] = {0, 1, 0, 1, 1, 1};
  const rt::real scene_b[6] = {1, 1, 0, 1, 1, 1};
  std::uint16_t played[8] = {};
  int played_count = 0;
  std::uint16_t last_action = rt::kNoAction, last_dmp = rt::kNoAction;
  int k = 0;
  for (; k < kCycles; ++k) {
    const rt::real* scene = k < 7000 ? scene_a : scene_b;
    for (int f = 0; f < 6; ++f) in.features[f] = scene[f];
    in.now_us = static_cast<std::uint64_t>(k + 1) * 1000;
    in.stamp_us = in.now_us;
    fw::meter::begin();
    controller.step(in, out);
    fw::meter::end();
    if (out.active_action != last_action && out.active_action != rt::kNoAction && played_count < 8)
      played[played_count++] = out.active_action;
    last_action = out.active_action;
    if (out.active_dmp != rt::kNoAction) last_dmp = out.active_dmp;
    if (out.status == rt::Status::Success || out.fault != rt::Fault::None) break;
  }
  bool order_ok = played_count == 5;
  for (int i = 0; i < played_count && i < 5; ++i) order_ok &= played[i] == kExpectedActions[i];
  const std::int32_t error_um = last_dmp == rt::kNoAction ? -1 : goal_error_um(out, last_dmp);
  sh::write("selftest: actions");
  for (int i = 0; i < played_count; ++i) {
    sh::write(" ");
    sh::write_uint(played[i]);
  }
  sh::write("\n");
  sh::write_line("cycles", k + 1);
  sh::write_line("root_status", static_cast<std::int32_t>(out.status));
  sh::write_line("fault", static_cast<std::int32_t>(out.fault));
  sh::write_line("goal_error_um", error_um);
  fw::report_meter();
  sh::write_line("stack_high_water", static_cast<std::int32_t>(btdmp::fw::stack_high_water()));
  const bool ok = order_ok && out.status == rt::Status::Success && out.fault == rt::Fault::None &&
                  error_um >= 0 && error_um <= 5000 && k + 1 == 22001;
  sh::write(ok ? "selftest: pass\n" : "selftest: FAIL\n");
  sh::exit(ok ? 0 : 1);
}
