// A scripted bus for the controller session: the reference model behind rt::can::ControllerNode, an
// arm that encodes SYNC / feedback / features / commands with the protocol codec, and a Port whose
// receive and send results the test sets.
#pragma once

#include <deque>
#include <string>
#include <vector>

#include "btdmp/linux/session.hpp"
#include "btdmp/rt/can.hpp"
#include "btdmp/rt/can_node.hpp"
#include "btdmp/rt/controller.hpp"
#include "reference_model.hpp"

namespace btdmp::linux_test {

namespace can = rt::can;
namespace sc = socketcan;

class ScriptedPort : public linux_target::Port {
 public:
  struct Read {
    sc::Result result;
    sc::Received got;
  };
  std::deque<Read> reads;               // empty: WouldBlock
  std::deque<sc::Status> send_results;  // empty: Ok
  std::deque<sc::Status> reopen_results;
  std::vector<can::Frame> sent;  // frames the "kernel" took
  int send_calls = 0;
  int receive_calls = 0;
  int reopen_calls = 0;

  void queue_frame(const can::Frame& f, std::uint32_t dropped = 0) {
    Read r{};
    r.got.kind = sc::Received::Kind::Frame;
    r.got.frame = f;
    r.got.dropped = dropped;
    reads.push_back(r);
  }
  void queue_error(const sc::ErrorInfo& e) {
    Read r{};
    r.got.kind = sc::Received::Kind::Error;
    r.got.error = e;
    reads.push_back(r);
  }
  void queue_status(sc::Status s) {
    Read r{};
    r.result.status = s;
    r.result.message = std::string("vcan0: receive: ") + sc::to_string(s);
    reads.push_back(r);
  }

  sc::Result send(const can::Frame& frame) override {
    ++send_calls;
    sc::Result r{};
    if (!send_results.empty()) {
      r.status = send_results.front();
      send_results.pop_front();
      r.message = std::string("vcan0: send: ") + sc::to_string(r.status);
    }
    if (r.ok()) sent.push_back(frame);
    return r;
  }
  sc::Result receive(sc::Received& out) override {
    ++receive_calls;
    out = sc::Received{};
    if (reads.empty()) return sc::Result{sc::Status::WouldBlock, EAGAIN, {}};
    const Read r = reads.front();
    reads.pop_front();
    out = r.got;
    return r.result;
  }
  sc::Result reopen() override {
    ++reopen_calls;
    sc::Result r{};
    if (!reopen_results.empty()) {
      r.status = reopen_results.front();
      reopen_results.pop_front();
      if (!r.ok()) r.message = "vcan0: interface is not up: Network is down";
    }
    return r;
  }
};

// The controller side: the reference model in an rt core, the CAN node on top.
struct ControllerRig {
  rt::ControllerCore core{};
  rt::NodeState nodes[test::kReferenceCapacity.nodes]{};
  rt::Trace<256> trace{};
  rt::FeatureFilterStorage<test::kReferenceCapacity.features> filter{};
  can::ControllerNode node{};

  explicit ControllerRig(can::Pacing pacing, can::Bus bus = can::Bus::Fd) {
    rt::Config config{};
    config.period_us = bus == can::Bus::Fd ? 1000 : 2000;
    const rt::InitResult r =
        rt::init(core, test::reference_model(), test::kReferenceCapacity, config,
                 rt::Storage{nodes, test::kReferenceCapacity.nodes, &trace.log, nullptr, nullptr, 0,
                             filter.view()});
    if (!r.ok()) throw std::runtime_error("reference model init failed");
    can::NodeConfig nc{};
    nc.link = can::Link{bus, 1, 2};
    nc.pacing = pacing;
    if (can::node_init(node, core, nc) != can::NodeError::Ok)
      throw std::runtime_error("node_init failed");
  }
};

// The arm's end of the protocol, encoding with the codec.
struct Arm {
  can::Link link;
  can::TxState tx{};
  std::uint8_t sync = 0;

  explicit Arm(can::Link l) : link(l) {}

  can::Frame next_sync() {
    sync = static_cast<std::uint8_t>(sync % can::kSyncCounterMax + 1);
    can::Frame f{};
    can::encode_sync(sync, f);
    return f;
  }
  std::vector<can::Frame> feedback(const double* pose7) {
    can::FeedbackMsg m{};
    for (int i = 0; i < 3; ++i) m.position[i] = rt::real(pose7[i]);
    for (int i = 0; i < 4; ++i) m.quaternion[i] = rt::real(pose7[3 + i]);
    can::FrameSet set{};
    can::encode_feedback(link, m, tx, set);
    return {set.frames, set.frames + set.count};
  }
  std::vector<can::Frame> features(std::uint32_t bits) {
    can::FeaturesMsg m{};
    m.bits = bits;
    can::FrameSet set{};
    can::encode_features(link, m, tx, set);
    return {set.frames, set.frames + set.count};
  }
  can::Frame command(can::CommandCode code, std::uint64_t hash = 0) {
    can::Frame f{};
    can::encode_command(link, can::CommandMsg{code, hash}, tx, f);
    return f;
  }
};

inline void queue_all(ScriptedPort& port, const std::vector<can::Frame>& frames) {
  for (const can::Frame& f : frames) port.queue_frame(f);
}

inline std::size_t count_id(const std::vector<can::Frame>& frames, std::uint32_t id) {
  std::size_t n = 0;
  for (const can::Frame& f : frames) n += f.id == id;
  return n;
}

}  // namespace btdmp::linux_test
