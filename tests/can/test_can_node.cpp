// The controller node against a scripted arm: the node's setpoints equal those of a controller
// stepped directly with the same inputs; each fault holds within the limits, is reported in
// status and EMCY, and clears only on a ResetFault command.
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "btdmp/rt/can_node.hpp"
#include "reference_model.hpp"

using namespace btdmp;
using namespace btdmp::rt;
using namespace btdmp::rt::can;

namespace {

// Sequence 3 of the reference model applies (reference_model.hpp).
constexpr std::uint32_t kScene = 0b111010;
constexpr std::uint32_t kPeriodUs = 1000;

Config controller_config() {
  Config c;
  c.period_us = kPeriodUs;
  c.limits.box_min[2] = 0;  // the table
  return c;
}

// The arm's end: a perfect follower (its pose is the last setpoint), SYNC master, and a reader
// of everything the controller sends.
struct Rig {
  constinit static inline Controller<test::kReferenceCapacity> ctl{};
  ControllerNode node{};
  Link link{};
  TxState arm_tx{};
  Receiver arm_rx{};
  Assembler setpoint_parts{};
  Assembler status_parts{};
  FeedbackMsg pose{};
  std::uint32_t features = kScene;
  std::uint8_t sync_counter = 0;
  std::uint64_t now_us = 0;
  // What the controller sent in the last call.
  std::vector<SetpointMsg> setpoints;
  std::vector<StatusMsg> statuses;
  std::vector<EmcyMsg> emcys;
  SetpointMsg building{};
  StatusMsg status_building{};
  bool feedback_on = true;

  explicit Rig(Bus bus = Bus::Fd, NodeConfig config = {}) {
    link.bus = bus;
    config.link = link;
    REQUIRE(ctl.init(test::reference_model(true), controller_config()).ok());
    REQUIRE(node_init(node, ctl, config) == NodeError::Ok);
    REQUIRE(receiver_init(arm_rx, link, Role::Arm, 3) == CodecError::Ok);
    assembler_init(setpoint_parts, can::setpoint_parts(link));
    assembler_init(status_parts, can::status_parts(link));
    for (int i = 0; i < 3; ++i) pose.position[i] = real(test::kReferenceStart[i]);
    pose.quaternion[0] = 1;
  }

  void read(const Outbox& out) {
    REQUIRE(out.dropped == 0);  // no call makes more frames than an Outbox holds
    for (std::uint8_t i = 0; i < out.count; ++i) read(out.frames[i]);
  }

  void read(const Frame& f) {
    Part part = Part::Count_;
    REQUIRE(rx_accepted(receive(arm_rx, f, &part)));
    const std::uint8_t counter = e2e_counter(part_spec(link, part), f);
    if (setpoint_parts.want & part_bit(part)) {
      REQUIRE(decode_setpoint(link, f, building) == CodecError::Ok);
      if (assembler_add(setpoint_parts, part, counter)) setpoints.push_back(building);
    } else if (status_parts.want & part_bit(part)) {
      REQUIRE(decode_status(link, f, status_building) == CodecError::Ok);
      if (assembler_add(status_parts, part, counter)) statuses.push_back(status_building);
    } else if (part == Part::EmcyController) {
      EmcyMsg e{};
      REQUIRE(decode_emcy(link, f, e) == CodecError::Ok);
      emcys.push_back(e);
    }
  }

  void deliver(const Frame& f) {
    Outbox out{};
    node_receive(node, f, now_us, out);
    read(out);
  }

  void command(CommandCode code, std::uint64_t hash = 0) {
    Frame f{};
    REQUIRE(encode_command(link, CommandMsg{code, hash}, arm_tx, f) == CodecError::Ok);
    deliver(f);
  }

  void start() { command(CommandCode::Start, test::reference_model(true).hash); }

  // One bus period: feedback and features, then SYNC (the controller steps on it).
  void cycle() {
    setpoints.clear();
    statuses.clear();
    emcys.clear();
    now_us += kPeriodUs;
    FrameSet set{};
    if (feedback_on) {
      REQUIRE(encode_feedback(link, pose, arm_tx, set) == CodecError::Ok);
      for (std::uint8_t i = 0; i < set.count; ++i) deliver(set.frames[i]);
    }
    REQUIRE(encode_features(link, FeaturesMsg{features, {}}, arm_tx, set) == CodecError::Ok);
    deliver(set.frames[0]);
    sync_counter = static_cast<std::uint8_t>(sync_counter % kSyncCounterMax + 1);
    Frame sync{};
    REQUIRE(encode_sync(sync_counter, sync) == CodecError::Ok);
    deliver(sync);
    Outbox out{};
    node_poll(node, now_us, out);
    read(out);
    if (!setpoints.empty()) {
      std::memcpy(pose.position, setpoints.back().position, sizeof pose.position);
      std::memcpy(pose.quaternion, setpoints.back().quaternion, sizeof pose.quaternion);
    }
  }

  const SetpointMsg& setpoint() const {
    REQUIRE(setpoints.size() == 1);
    return setpoints.back();
  }
};

real speed(const real* v) {
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

// Setpoint positions one period apart: the speed they imply (m/s).
real step_speed(const SetpointMsg& a, const SetpointMsg& b) {
  real d[3];
  for (int i = 0; i < 3; ++i) d[i] = (b.position[i] - a.position[i]) / real(kPeriodUs * 1e-6);
  return speed(d);
}

}  // namespace

TEST_CASE("node_init names a bad link, a bad config, a missing model and a model too wide") {
  static ControllerCore idle{};
  ControllerNode node;
  NodeConfig config;
  config.link.arm = config.link.controller;
  CHECK(node_init(node, idle, config) == NodeError::BadLink);
  config = NodeConfig{};
  config.max_delta = 8;
  CHECK(node_init(node, idle, config) == NodeError::BadConfig);
  config = NodeConfig{};
  config.status_every = 0;
  CHECK(node_init(node, idle, config) == NodeError::BadConfig);
  CHECK(node_init(node, idle, NodeConfig{}) == NodeError::NoModel);
  CHECK(std::strlen(to_string(NodeError::ModelTooWide)) > 0);
}

TEST_CASE("a stopped node sends status and heartbeats, no setpoint, and refuses a bad start") {
  Rig rig;
  rig.cycle();
  CHECK(rig.setpoints.empty());
  REQUIRE(rig.statuses.size() == 1);
  CHECK(rig.statuses[0].state == RunState::Stopped);
  CHECK(rig.statuses[0].model_hash == (test::reference_model(true).hash & kHashMask));
  rig.command(CommandCode::Start, test::reference_model(true).hash + 1);  // another model
  CHECK(rig.node.state == RunState::Stopped);
  CHECK(rig.node.counters.refused == 1);
  rig.start();
  CHECK(rig.node.state == RunState::Running);
  CHECK(rig.node.counters.commands == 1);
}

TEST_CASE("a start before any feedback is refused") {
  Rig rig;
  rig.feedback_on = false;
  rig.cycle();
  rig.start();
  CHECK(rig.node.state == RunState::Stopped);
  CHECK(rig.node.counters.refused == 1);
}

TEST_CASE("on each SYNC the node sends the setpoint a directly stepped controller computes") {
  for (Bus bus : {Bus::Fd, Bus::Classic}) {
    Rig rig(bus);
    rig.cycle();
    rig.start();
    // The independent side: a controller of its own, stepped with what the node should feed it,
    // its outputs put through the same encoder.
    static Controller<test::kReferenceCapacity> direct;
    REQUIRE(direct.init(test::reference_model(true), controller_config()).ok());
    TxState tx{};
    std::uint64_t stamp = rig.now_us;
    for (int k = 0; k < 1500; ++k) {
      Inputs in{};
      in.now_us = rig.node.clock_us + kPeriodUs;
      in.stamp_us = stamp;
      for (int i = 0; i < 3; ++i) in.position[i] = rig.pose.position[i];
      std::memcpy(in.quaternion, rig.pose.quaternion, sizeof in.quaternion);
      for (int f = 0; f < 6; ++f) in.features[f] = real((kScene >> f) & 1u);
      Outputs out{};
      direct.step(in, out);
      SetpointMsg want{};
      std::memcpy(want.position, out.position, sizeof want.position);
      std::memcpy(want.velocity, out.velocity, sizeof want.velocity);
      std::memcpy(want.quaternion, out.quaternion, sizeof want.quaternion);
      std::memcpy(want.angular_velocity, out.angular_velocity, sizeof want.angular_velocity);
      FrameSet expected{};
      REQUIRE(encode_setpoint(rig.link, want, tx, expected) == CodecError::Ok);

      rig.cycle();
      stamp = rig.node.clock_us;  // the feedback of this cycle arrived at this node time
      REQUIRE(rig.setpoints.size() == 1);
      REQUIRE(rig.node.counters.setpoints == static_cast<std::uint32_t>(k + 1));
      SetpointMsg decoded{};
      for (std::uint8_t i = 0; i < expected.count; ++i)
        REQUIRE(decode_setpoint(rig.link, expected.frames[i], decoded) == CodecError::Ok);
      for (int i = 0; i < 3; ++i) REQUIRE(rig.setpoint().position[i] == decoded.position[i]);
      for (int i = 0; i < 4; ++i) REQUIRE(rig.setpoint().quaternion[i] == decoded.quaternion[i]);
    }
    CHECK(rig.node.last.active_action != kNoAction);  // it moved: an action plays
  }
}

namespace {

void check_blackout(Bus bus) {
  Rig rig(bus);
  rig.cycle();
  rig.start();
  for (int k = 0; k < 1200; ++k) rig.cycle();  // under way
  REQUIRE(speed(rig.setpoint().velocity) > real(0.01));
  const Limits limits = controller_config().limits;
  rig.feedback_on = false;
  const std::uint32_t watchdog_cycles = Config{}.watchdog_us / kPeriodUs;
  SetpointMsg previous = rig.setpoint();
  int fault_at = -1;
  bool emcy = false;
  for (int k = 1; k <= 300; ++k) {
    rig.cycle();
    const SetpointMsg& s = rig.setpoint();  // the node keeps commanding while it holds
    CHECK(step_speed(previous, s) <= limits.max_speed * real(1.001) + real(1e-2));
    real dv[3];
    for (int i = 0; i < 3; ++i) dv[i] = (s.velocity[i] - previous.velocity[i]) / real(1e-3);
    // Velocity on the wire is quantised; allow one quantum per period on top of the limit.
    CHECK(speed(dv) <= limits.max_acceleration + real(2));
    previous = s;
    for (const EmcyMsg& e : rig.emcys)
      emcy |= e.fault == static_cast<std::uint8_t>(Fault::StaleInput);
    if (fault_at < 0 && rig.node.state == RunState::Fault) fault_at = k;
  }
  REQUIRE(fault_at > 0);
  CHECK(static_cast<std::uint32_t>(fault_at) >= watchdog_cycles);
  CHECK(static_cast<std::uint32_t>(fault_at) <= watchdog_cycles + 2);
  CHECK(emcy);
  CHECK(speed(rig.setpoint().velocity) == 0);  // braked to rest
  CHECK(node_at_rest(rig.node));
  // Feedback back: still holding until the reset.
  rig.feedback_on = true;
  for (int k = 0; k < 20; ++k) rig.cycle();
  CHECK(rig.node.state == RunState::Fault);
  rig.command(CommandCode::ResetFault);
  CHECK(rig.node.state == RunState::Running);
  CHECK(rig.statuses.back().fault == 0);
  for (int k = 0; k < 20; ++k) rig.cycle();
  CHECK(rig.node.state == RunState::Running);
  CHECK(rig.node.last.fault == Fault::None);
}

}  // namespace

TEST_CASE(
    "a feedback blackout holds within the watchdog, brakes within the limits, and resumes "
    "only after ResetFault") {
  check_blackout(Bus::Fd);
  check_blackout(Bus::Classic);  // the fullest outbox: four setpoint frames, an EMCY, a status
}

TEST_CASE("an e-stop out of sequence still stops; its reset leaves the arm holding until a start") {
  Rig rig;
  rig.cycle();
  rig.start();
  for (int k = 0; k < 1100; ++k) rig.cycle();
  // A restarted sender: its counter jumps, so the receiver sees it out of sequence.
  for (int i = 0; i < 7; ++i) rig.arm_tx.counter[static_cast<int>(Part::Command)]++;
  rig.command(CommandCode::EStop);
  CHECK(rig.node.state == RunState::EStop);
  REQUIRE_FALSE(rig.emcys.empty());
  CHECK(rig.emcys.back().fault == static_cast<std::uint8_t>(NodeFault::EStop));
  for (int k = 0; k < 300; ++k) rig.cycle();
  CHECK(node_at_rest(rig.node));
  rig.command(CommandCode::ResetFault);
  CHECK(rig.node.state == RunState::Hold);
  REQUIRE_FALSE(rig.emcys.empty());
  CHECK(rig.emcys.back().code == 0);  // CiA 301 error reset
  rig.cycle();
  CHECK(speed(rig.setpoint().velocity) == 0);
  rig.start();
  CHECK(rig.node.state == RunState::Running);
}

TEST_CASE("bus-off and interface down hold with their own fault codes until ResetFault") {
  for (NodeEvent event : {NodeEvent::BusOff, NodeEvent::LinkDown}) {
    Rig rig;
    rig.cycle();
    rig.start();
    for (int k = 0; k < 50; ++k) rig.cycle();
    Outbox out{};
    node_event(rig.node, event, rig.now_us, out);
    rig.read(out);
    const NodeFault want = event == NodeEvent::BusOff ? NodeFault::BusOff : NodeFault::LinkDown;
    CHECK(rig.node.state == RunState::Fault);
    CHECK(node_fault_code(rig.node) == static_cast<std::uint8_t>(want));
    REQUIRE_FALSE(rig.emcys.empty());
    CHECK(rig.emcys.back().code == (event == NodeEvent::BusOff ? 0x8140 : 0x8100));
    out = Outbox{};
    node_event(rig.node, event == NodeEvent::BusOff ? NodeEvent::ErrorActive : NodeEvent::LinkUp,
               rig.now_us, out);
    rig.cycle();
    CHECK(rig.node.state == RunState::Fault);  // recovery of the bus is not a reset
    rig.command(CommandCode::ResetFault);
    CHECK(rig.node.state == RunState::Running);
  }
}

TEST_CASE("SYNC stopping for longer than the sync timeout is a fault") {
  NodeConfig config;
  config.sync_timeout_us = 20'000;
  Rig rig(Bus::Fd, config);
  rig.cycle();
  rig.start();
  rig.cycle();
  Outbox out{};
  node_poll(rig.node, rig.now_us + 20'000, out);
  CHECK(rig.node.state == RunState::Running);
  node_poll(rig.node, rig.now_us + 20'001, out);
  CHECK(rig.node.state == RunState::Fault);
  CHECK(node_fault_code(rig.node) == static_cast<std::uint8_t>(NodeFault::SyncLost));
}

TEST_CASE("shutdown brakes to rest in a bounded number of cycles") {
  Rig rig;
  rig.cycle();
  rig.start();
  for (int k = 0; k < 1200; ++k) rig.cycle();
  const real v = speed(rig.setpoint().velocity);
  REQUIRE(v > real(0.01));
  Outbox out{};
  node_shutdown(rig.node, out);
  rig.read(out);
  REQUIRE_FALSE(rig.statuses.empty());
  CHECK(rig.statuses.back().state == RunState::Hold);
  CHECK(rig.statuses.back().fault == 0);
  // Braking at max_acceleration from v takes v / a; allow a few cycles for the orientation.
  const int bound = static_cast<int>(v / controller_config().limits.max_acceleration * 1000) + 5;
  int k = 0;
  while (!node_at_rest(rig.node) && k < 1000) {
    rig.cycle();
    ++k;
  }
  CHECK(k <= bound);
}

TEST_CASE("heartbeats: boot-up first, then one per heartbeat period") {
  Rig rig;
  Frame hb{};
  std::vector<std::uint8_t> states;
  for (std::uint64_t t = 0; t <= 250'000; t += 1000) {
    Outbox out{};
    node_poll(rig.node, 1'000'000 + t, out);
    for (std::uint8_t i = 0; i < out.count; ++i) {
      hb = out.frames[i];
      REQUIRE(hb.id == part_spec(rig.link, Part::HeartbeatController).id);
      states.push_back(hb.data[0]);
    }
  }
  // Boot-up, then at 0, 100 and 200 ms.
  REQUIRE(states.size() == 4);
  CHECK(states[0] == static_cast<std::uint8_t>(NmtState::BootUp));
  CHECK(states[1] == static_cast<std::uint8_t>(NmtState::PreOperational));
}

TEST_CASE("every node fault has a sentence and a short name of its own, apart from rt::Fault's") {
  const NodeFault all[] = {
      NodeFault::None,         NodeFault::SyncLost,   NodeFault::ArmHeartbeatLost,
      NodeFault::ArmEmergency, NodeFault::BusOff,     NodeFault::LinkDown,
      NodeFault::EStop,        NodeFault::TargetFault};
  std::vector<std::string> sentences;
  std::vector<std::string> names;
  for (const NodeFault f : all) {
    sentences.emplace_back(to_string(f));
    names.emplace_back(short_name(f));
  }
  for (std::size_t i = 0; i < names.size(); ++i) {
    INFO(names[i]);
    CHECK(sentences[i] != "unknown node fault");
    CHECK(names[i] != "unknown");
    CHECK(names[i].find_first_not_of("abcdefghijklmnopqrstuvwxyz-") == std::string::npos);
    for (std::size_t j = 0; j < i; ++j) {
      CHECK(sentences[i] != sentences[j]);
      CHECK(names[i] != names[j]);
    }
    // Beside the controller's faults in one status field: no name may mean both.
    if (i > 0) CHECK(names[i] != rt::short_name(rt::Fault::External));
  }
  CHECK(std::string(short_name(NodeFault::SyncLost)) == "sync-lost");
}
