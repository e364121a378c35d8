// Runs the runtime on the hand-written reference model for a scripted scene and prints a summary
// of the commanded trajectory: which actions played, for how long, and where they went.
// `run_reference --trace` also dumps the trace ring buffer as CSV.
#include <cmath>
#include <cstdio>
#include <cstring>

#include "btdmp/rt/controller.hpp"
#include "reference_model.hpp"

using namespace btdmp;

namespace {

struct Segment {
  std::uint16_t action = rt::kNoAction;
  double start_s = 0;
  double max_speed = 0;
  rt::real from[3] = {};
};

void print_segment(const Segment& s, double end_s, const rt::Outputs& out) {
  std::printf(
      "  action %u  %6.3f s -> %6.3f s  from (%.4f, %.4f, %.4f) to (%.4f, %.4f, %.4f)  "
      "max speed %.3f m/s\n",
      s.action, s.start_s, end_s, double(s.from[0]), double(s.from[1]), double(s.from[2]),
      double(out.position[0]), double(out.position[1]), double(out.position[2]), s.max_speed);
}

}  // namespace

// One line per trace event, oldest first: cycle,kind,id,value.
void dump_trace(const rt::TraceLog& log) {
  std::printf("cycle,kind,id,value\n");
  for (std::uint16_t i = 0; i < log.size(); ++i) {
    const rt::TraceEvent& e = log.at(i);
    std::printf("%u,%s,%u,%u\n", e.cycle, rt::to_string(e.kind), e.id, e.value);
  }
  if (log.dropped() > 0) std::printf("# %u older events overwritten\n", log.dropped());
}

int main(int argc, char** argv) {
  const bool trace = argc > 1 && std::strcmp(argv[1], "--trace") == 0;
  constinit static rt::Controller<test::kReferenceCapacity> ctl;
  rt::Config config;
  config.limits.box_min[2] = 0;  // the table
  if (const rt::InitResult r = ctl.init(test::reference_model(true), config); !r.ok()) {
    std::fprintf(stderr, "run_reference: init failed: %s (%s %u: %s)\n", rt::to_string(r.error),
                 rt::to_string(r.model.table), static_cast<unsigned>(r.model.index),
                 rt::to_string(r.model.error));
    return 1;
  }
  rt::Inputs in{};
  rt::Outputs out{};
  for (int i = 0; i < 3; ++i) in.position[i] = test::kReferenceStart[i];
  for (int i = 0; i < 4; ++i) in.quaternion[i] = test::kReferenceStart[3 + i];
  // Sequence 3 applies; 7 s in, Sequence 1's conditions become true and it takes over.
  const rt::real scene_a[6] = {0, 1, 0, 1, 1, 1};
  const rt::real scene_b[6] = {1, 1, 0, 1, 1, 1};
  std::printf("reference model: %u nodes, %u DMPs (N = %d), reactive Fallback root\n",
              test::reference_model(true).node_count, test::reference_model(true).dmp_count,
              test::kReferenceBasis);
  Segment seg;
  const int cycles = 30'000;  // 7 s in Sequence 3, then Sequence 1: three 5 s DMPs
  int k = 0;
  for (; k < cycles; ++k) {
    const rt::real* scene = k < 7000 ? scene_a : scene_b;
    for (int f = 0; f < 6; ++f) in.features[f] = scene[f];
    in.now_us = static_cast<std::uint64_t>(k + 1) * 1000;
    in.stamp_us = in.now_us;
    const rt::Outputs before = out;
    ctl.step(in, out);
    const double t = (k + 1) * 1e-3;
    if (out.active_action != seg.action) {
      if (seg.action != rt::kNoAction) print_segment(seg, t - 1e-3, before);
      seg = Segment{out.active_action, t, 0, {out.position[0], out.position[1], out.position[2]}};
    }
    const double speed =
        std::sqrt(double(out.velocity[0] * out.velocity[0] + out.velocity[1] * out.velocity[1] +
                         out.velocity[2] * out.velocity[2]));
    if (speed > seg.max_speed) seg.max_speed = speed;
    if (out.status == rt::Status::Success || out.fault != rt::Fault::None) break;
  }
  if (seg.action != rt::kNoAction) print_segment(seg, (k + 1) * 1e-3, out);
  std::printf("root %s after %.3f s, fault: %s, %u trace events\n", rt::to_string(out.status),
              (k + 1) * 1e-3, rt::to_string(out.fault), ctl.trace().size() + 0u);
  if (trace) dump_trace(ctl.trace());
  return out.status == rt::Status::Success ? 0 : 1;
}
