// The in-process loopback: the real controller node (rt::can::ControllerNode over an rt controller) on the
// other end of a transport, with optional fault injection between the two. Time is bus time:
// the node's clock advances one period per SYNC it receives, so a run is deterministic.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>

#include "btdmp/armsim/transport.hpp"
#include "btdmp/rt/can_node.hpp"
#include "btdmp/sim/sim.hpp"

namespace btdmp::armsim {

enum class Hop : std::uint8_t { ToController, ToArm };

struct LoopbackConfig {
  rt::Config controller{};     // the rt controller's configuration
  rt::can::NodeConfig node{};  // pacing is SYNC
  // Sees every frame on its way; may change it; returns false to drop it. `cycle` = SYNCs that
  // reached the controller so far.
  std::function<bool(rt::can::Frame&, Hop, std::uint32_t cycle)> tamper;
  // Every frame the controller node sent (before tamper), with its clock.
  std::function<void(const rt::can::Frame&, std::uint64_t now_us)> on_controller_frame;
};

class Loopback : public Transport {
 public:
  // Throws sim::SimError when the runtime or the node rejects the model or the configuration.
  Loopback(const rt::Model& model, const LoopbackConfig& config);
  void send(const rt::can::Frame& frame) override;
  bool receive(rt::can::Frame& frame, int timeout_ms) override;
  std::string name() const override { return "loop0"; }
  const rt::can::ControllerNode& node() const { return node_; }

 private:
  void deliver(const rt::can::Outbox& out);
  LoopbackConfig config_;
  std::unique_ptr<sim::HostController> controller_;
  rt::can::ControllerNode node_{};
  std::uint64_t now_us_ = 0;
  std::uint32_t syncs_ = 0;
  std::deque<rt::can::Frame> to_arm_;
};

}  // namespace btdmp::armsim
