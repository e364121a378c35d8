// The arm's end of the protocol: docs/can.md, "btdmp armsim", says what each step does and why.
#include "btdmp/armsim/arm.hpp"

#include <chrono>
#include <cstdio>
#include <cstring>

#include "btdmp/rt/can_node.hpp"

namespace btdmp::armsim {
namespace can = rt::can;
namespace {

using Clock = std::chrono::steady_clock;

// What the arm knows of the controller, from its status and EMCY frames. While the plant runs, a
// status is acted on only when the next setpoint has come: the controller sends the setpoint of
// a SYNC before that SYNC's status, so by then everything it sent on the SYNC before is in,
// however late a socket or a serial line hands it over. The arm thus acts on the same status in
// the same cycle over any transport.
struct ControllerView {
  bool status_seen = false;
  can::StatusMsg status{};    // the one the arm acts on
  can::StatusMsg received{};  // the latest complete one
  bool fresh = false;         // received is newer than status
  can::Assembler status_parts{};
  can::StatusMsg building{};

  void accept() {
    if (!fresh) return;
    status = received;
    status_seen = true;
    fresh = false;
  }
};

class Arm {
 public:
  Arm(Transport& bus, const rt::Model& model, const sim::ModelNames& names,
      const sim::TrialConfig& trial, const ArmConfig& config)
      : bus_(bus), model_(model), scene_(model, names, trial), c_(config) {
    if (config.period_us == 0 || config.period_us % 1000 != 0)
      throw sim::SimError("period " + std::to_string(config.period_us) +
                          " us is not a whole number of 1 ms plant steps");
    if (!can::link_valid(config.link)) throw sim::SimError("CAN node ids outside 1..63 or equal");
    can::receiver_init(rx_, config.link, can::Role::Arm, 3);
    can::assembler_init(view_.status_parts, can::status_parts(config.link));
    can::assembler_init(setpoint_parts_, can::setpoint_parts(config.link));
  }

  ArmResult run();

 private:
  void send(const can::Frame& f) {
    if (c_.on_frame) c_.on_frame(f, Direction::Sent, bus_us_);
    bus_.send(f);
  }
  void send(const can::FrameSet& set) {
    for (std::uint8_t i = 0; i < set.count; ++i) send(set.frames[i]);
  }
  void send_command(can::CommandCode code, std::uint64_t hash);
  void send_cycle_frames();
  bool wait(int timeout_ms, bool want_setpoint, bool want_status);
  bool handle(const can::Frame& f, bool& got_status);
  void start();
  sim::CycleReport report();

  Transport& bus_;
  const rt::Model& model_;
  sim::TrialScene scene_;
  ArmConfig c_;
  can::TxState tx_{};
  can::Receiver rx_{};
  can::Assembler setpoint_parts_{};
  can::SetpointMsg setpoint_building_{};
  can::SetpointMsg setpoint_{};
  bool have_setpoint_ = false;
  ControllerView view_;
  bool lockstep_ = false;  // statuses wait for the next setpoint (ControllerView)
  std::uint8_t sync_counter_ = 0;
  std::uint64_t bus_us_ = 0;
  std::uint64_t last_heartbeat_us_ = 0;
  bool heartbeat_sent_ = false;
  std::uint8_t last_fault_ = 0;
  std::uint32_t fault_cycles_ = 0;
  ArmResult r_;
};

void Arm::send_command(can::CommandCode code, std::uint64_t hash) {
  can::Frame f{};
  if (can::encode_command(c_.link, can::CommandMsg{code, hash}, tx_, f) != can::CodecError::Ok)
    throw sim::SimError("cannot encode a command frame");
  send(f);
}

// Feedback and features of the plant now, then SYNC: the controller steps on SYNC with them.
void Arm::send_cycle_frames() {
  const rt::Inputs& in = scene_.sample();
  can::FeedbackMsg fb{};
  for (int i = 0; i < 3; ++i) fb.position[i] = in.position[i];
  std::memcpy(fb.quaternion, in.quaternion, sizeof fb.quaternion);
  can::FeaturesMsg ft{};
  for (std::uint16_t i = 0; i < model_.feature_count; ++i)
    if (in.features[i] != 0) ft.bits |= 1u << i;
  can::FrameSet set{};
  if (can::encode_feedback(c_.link, fb, tx_, set) != can::CodecError::Ok)
    throw sim::SimError("the plant's pose is outside what the feedback frame carries");
  send(set);
  if (can::encode_features(c_.link, ft, tx_, set) != can::CodecError::Ok)
    throw sim::SimError("cannot encode the features frame");
  send(set);
  if (!heartbeat_sent_ || bus_us_ - last_heartbeat_us_ >= c_.heartbeat_us) {
    can::Frame hb{};
    can::encode_heartbeat(c_.link, can::Part::HeartbeatArm,
                          view_.status.state == can::RunState::Running
                              ? can::NmtState::Operational
                              : can::NmtState::PreOperational,
                          hb);
    send(hb);
    heartbeat_sent_ = true;
    last_heartbeat_us_ = bus_us_;
  }
  sync_counter_ = static_cast<std::uint8_t>(sync_counter_ % can::kSyncCounterMax + 1);
  can::Frame sync{};
  can::encode_sync(sync_counter_, sync);
  send(sync);
  bus_us_ += c_.period_us;
}

// One received frame; true when it completes a setpoint.
bool Arm::handle(const can::Frame& f, bool& got_status) {
  if (c_.on_frame) c_.on_frame(f, Direction::Received, bus_us_);
  can::Part part = can::Part::Count_;
  if (!can::rx_accepted(can::receive(rx_, f, &part))) {
    ++r_.e2e_errors;
    return false;
  }
  const std::uint8_t counter =
      part == can::Part::Sync ? 0 : can::e2e_counter(can::part_spec(c_.link, part), f);
  if (can::setpoint_parts(c_.link) & can::part_bit(part)) {
    if (can::decode_setpoint(c_.link, f, setpoint_building_) != can::CodecError::Ok) return false;
    if (!can::assembler_add(setpoint_parts_, part, counter)) return false;
    setpoint_ = setpoint_building_;
    have_setpoint_ = true;
    view_.accept();
    return true;
  }
  if (can::status_parts(c_.link) & can::part_bit(part)) {
    if (can::decode_status(c_.link, f, view_.building) != can::CodecError::Ok) return false;
    if (can::assembler_add(view_.status_parts, part, counter)) {
      view_.received = view_.building;
      view_.fresh = true;
      if (!lockstep_) view_.accept();
      got_status = true;
    }
  } else if (part == can::Part::EmcyController) {
    can::EmcyMsg e{};
    if (can::decode_emcy(c_.link, f, e) == can::CodecError::Ok && e.code != 0) ++r_.emcy;
  }
  return false;
}

// Waits (bounded) for a setpoint and/or a status; true when what was wanted came. Frames that are
// already there are all read, so a status sent with the setpoint is not left for the next cycle.
bool Arm::wait(int timeout_ms, bool want_setpoint, bool want_status) {
  const Clock::time_point deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  bool got_setpoint = false;
  bool got_status = false;
  for (;;) {
    const bool done = (!want_setpoint || got_setpoint) && (!want_status || got_status);
    int left = 0;
    if (!done) {
      const auto ms =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
      left = ms > 0 ? static_cast<int>(ms) : 0;
    }
    can::Frame f{};
    if (!bus_.receive(f, left)) return done;
    got_setpoint = handle(f, got_status) || got_setpoint;
  }
}

// Cycles without stepping the plant until the controller reports, then Start with the model's
// hash; the plant's first step is the controller's first running cycle, as in `btdmp sim`.
void Arm::start() {
  const Clock::time_point deadline =
      Clock::now() + std::chrono::milliseconds(c_.startup_timeout_ms);
  while (!view_.status_seen) {
    if (Clock::now() >= deadline)
      throw ArmError("no status from the controller within " +
                     std::to_string(c_.startup_timeout_ms) + " ms");
    send_cycle_frames();
    wait(500, false, true);  // a daemon that starts later gets a fresh SYNC twice a second
  }
  send_command(can::CommandCode::Start, c_.model_hash);
  // The answer is a status sent at once; a periodic status already on its way may come first.
  const Clock::time_point answer = Clock::now() + std::chrono::milliseconds(c_.start_timeout_ms);
  while (view_.status.state != can::RunState::Running) {
    const auto ms =
        std::chrono::duration_cast<std::chrono::milliseconds>(answer - Clock::now()).count();
    if (ms <= 0 || !wait(static_cast<int>(ms), false, true)) {
      char msg[200];
      std::snprintf(msg, sizeof msg,
                    "the controller did not start (state %u): its model hash is %012llx, this "
                    "model's %012llx",
                    static_cast<unsigned>(view_.status.state),
                    static_cast<unsigned long long>(view_.status.model_hash),
                    static_cast<unsigned long long>(c_.model_hash & can::kHashMask));
      throw ArmError(msg);
    }
  }
  have_setpoint_ = false;
  lockstep_ = true;
}

sim::CycleReport Arm::report() {
  sim::CycleReport cycle;
  rt::Outputs out{};
  for (int i = 0; i < 3; ++i) {
    out.position[i] = setpoint_.position[i];
    out.velocity[i] = setpoint_.velocity[i];
    out.angular_velocity[i] = setpoint_.angular_velocity[i];
  }
  std::memcpy(out.quaternion, setpoint_.quaternion, sizeof out.quaternion);
  cycle.command = sim::command_from(out);
  const can::StatusMsg& s = view_.status;
  cycle.status = static_cast<rt::Status>(s.root_status);
  cycle.active_action = s.active_action == can::kWireNone ? rt::kNoAction : s.active_action;
  if (s.fault != 0 && s.fault != last_fault_) r_.faults.push_back(fault_name(s.fault));
  last_fault_ = s.fault;
  if (s.fault == 0) {
    fault_cycles_ = 0;
  } else if (!c_.reset_faults) {
    cycle.fault = fault_name(s.fault);
  } else if (++fault_cycles_ == c_.reset_after) {
    send_command(can::CommandCode::ResetFault, 0);
    ++r_.resets;
    fault_cycles_ = 0;
  }
  return cycle;
}

ArmResult Arm::run() {
  start();
  // Until the first setpoint the arm holds where it is (the plant's initial pose).
  const rt::Inputs& in0 = scene_.sample();
  for (int i = 0; i < 3; ++i) setpoint_.position[i] = in0.position[i];
  std::memcpy(setpoint_.quaternion, in0.quaternion, sizeof setpoint_.quaternion);
  const int steps = static_cast<int>(c_.period_us / 1000);
  for (;;) {
    // A setpoint that came after its timeout (or a status after its setpoint) is read now, so
    // that it is not taken for the answer to the next SYNC.
    wait(0, false, false);
    send_cycle_frames();
    if (wait(c_.setpoint_timeout_ms, true, false)) {
      ++r_.setpoints;
    } else {
      ++r_.missing_setpoints;
      view_.accept();  // no setpoint to order it by: the latest status is the best there is
    }
    ++r_.cycles;
    const sim::CycleReport cycle = report();
    if (const auto reason = scene_.advance(cycle, steps)) {
      r_.trial = scene_.finish(*reason);
      break;
    }
  }
  send_command(can::CommandCode::Stop, 0);
  wait(0, false, false);
  return r_;
}

}  // namespace

std::string fault_name(std::uint8_t code) {
  if (code < 0x40) return rt::short_name(static_cast<rt::Fault>(code));
  const char* name = can::short_name(static_cast<can::NodeFault>(code));
  return std::string(name) == "unknown" ? "node-fault-" + std::to_string(code) : name;
}

ArmResult run_arm(Transport& bus, const rt::Model& model, const sim::ModelNames& names,
                  const sim::TrialConfig& trial, const ArmConfig& config) {
  Arm arm(bus, model, names, trial, config);
  return arm.run();
}

}  // namespace btdmp::armsim
