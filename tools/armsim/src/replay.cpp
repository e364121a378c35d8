// btdmp replay: a fresh controller node on a log's frames reproduces its setpoints (check.hpp).
#include <memory>

#include "btdmp/armsim/check.hpp"
#include "btdmp/sim/sim.hpp"

namespace btdmp::armsim {
namespace can = rt::can;
namespace {

// What the controller node takes from the bus.
bool to_controller(const can::Link& link, const can::Frame& f) {
  if (f.flags & can::kFlagExtended) return false;
  const can::Part p = can::part_for_id(link, f.id);
  const std::uint32_t in = can::feedback_parts(link) | can::features_parts(link) |
                           can::part_bit(can::Part::Sync) | can::part_bit(can::Part::Command) |
                           can::part_bit(can::Part::HeartbeatArm) |
                           can::part_bit(can::Part::EmcyArm);
  return p != can::Part::Count_ && (in & can::part_bit(p));
}

bool is_setpoint(const can::Link& link, const can::Frame& f) {
  if (f.flags & can::kFlagExtended) return false;
  const can::Part p = can::part_for_id(link, f.id);
  return p != can::Part::Count_ && (can::setpoint_parts(link) & can::part_bit(p));
}

// Bit for bit: id, format, length and payload (BRS is how it was sent, not what it carries).
bool same(const can::Frame& a, const can::Frame& b) {
  if (a.id != b.id || a.len != b.len || ((a.flags ^ b.flags) & can::kFlagFd)) return false;
  for (std::uint8_t i = 0; i < a.len; ++i)
    if (a.data[i] != b.data[i]) return false;
  return true;
}

}  // namespace

ReplayReport replay_log(const std::vector<LogFrame>& log, const rt::Model& model,
                        const rt::Config& config, const can::NodeConfig& node_config) {
  auto controller = std::make_unique<sim::HostController>();
  sim::init_controller(*controller, model, config);
  auto node = std::make_unique<can::ControllerNode>();
  can::NodeConfig nc = node_config;
  nc.pacing = can::Pacing::Sync;
  if (const can::NodeError e = can::node_init(*node, controller->core, nc); e != can::NodeError::Ok)
    throw sim::SimError(std::string("the controller node rejects its configuration: ") +
                        can::to_string(e));
  const can::Link& link = nc.link;
  std::vector<can::Frame> produced, logged;
  for (const LogFrame& lf : log) {
    if (lf.error_frame || lf.remote) continue;
    if (is_setpoint(link, lf.frame)) logged.push_back(lf.frame);
    if (!to_controller(link, lf.frame)) continue;
    can::Outbox out{};
    can::node_poll(*node, lf.time_us, out);
    can::node_receive(*node, lf.frame, lf.time_us, out);
    for (std::uint8_t i = 0; i < out.count; ++i)
      if (is_setpoint(link, out.frames[i])) produced.push_back(out.frames[i]);
  }
  ReplayReport r;
  r.replayed_setpoints = node->counters.setpoints;
  r.logged_frames = static_cast<std::uint32_t>(logged.size());
  const std::size_t n = std::max(produced.size(), logged.size());
  for (std::size_t i = 0; i < n; ++i) {
    const bool match = i < produced.size() && i < logged.size() && same(produced[i], logged[i]);
    if (match) continue;
    ++r.mismatches;
    if (r.first_mismatch < 0) r.first_mismatch = static_cast<std::int64_t>(i);
  }
  return r;
}

}  // namespace btdmp::armsim
