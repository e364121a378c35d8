// The in-process loopback: the real controller node behind a Transport (loopback.hpp).
#include "btdmp/armsim/loopback.hpp"

namespace btdmp::armsim {
namespace can = rt::can;

Loopback::Loopback(const rt::Model& model, const LoopbackConfig& config)
    : config_(config), controller_(std::make_unique<sim::HostController>()) {
  sim::init_controller(*controller_, model, config.controller);
  config_.node.pacing = can::Pacing::Sync;
  if (const can::NodeError e = can::node_init(node_, controller_->core, config_.node);
      e != can::NodeError::Ok) {
    throw sim::SimError(std::string("the controller node rejects its configuration: ") +
                        can::to_string(e));
  }
}

void Loopback::deliver(const can::Outbox& out) {
  for (std::uint8_t i = 0; i < out.count; ++i) {
    can::Frame f = out.frames[i];
    if (config_.on_controller_frame) config_.on_controller_frame(f, now_us_);
    if (config_.tamper && !config_.tamper(f, Hop::ToArm, syncs_)) continue;
    to_arm_.push_back(f);
  }
}

// The node's clock for node_poll is bus time: one period per SYNC that reached it.
void Loopback::send(const can::Frame& frame) {
  can::Frame f = frame;
  if (config_.tamper && !config_.tamper(f, Hop::ToController, syncs_)) return;
  can::Outbox out{};
  can::node_poll(node_, now_us_, out);
  deliver(out);
  out.count = 0;
  const bool sync = f.id == can::part_spec(config_.node.link, can::Part::Sync).id;
  if (sync) {
    ++syncs_;
    now_us_ += config_.controller.period_us;
  }
  can::node_receive(node_, f, now_us_, out);
  deliver(out);
}

bool Loopback::receive(can::Frame& frame, int) {
  if (to_arm_.empty()) return false;  // everything the node will send is here already
  frame = to_arm_.front();
  to_arm_.pop_front();
  return true;
}

}  // namespace btdmp::armsim
