// btdmp can-check: every frame of a log against the codec and the DBC, E2E per role, and the
// setpoint period under SYNC pacing (check.hpp, docs/can.md "btdmp can-check").
#include <algorithm>
#include <cmath>
#include <sstream>

#include "btdmp/armsim/check.hpp"
#include "btdmp/armsim/dbc_text.hpp"

namespace btdmp::armsim {
namespace can = rt::can;
namespace {

constexpr std::size_t kMaxProblems = 20;

// The parts the link's bus carries: its own layouts of the cyclic messages and the frames that
// are the same on both buses.
std::uint32_t bus_parts(const can::Link& link) {
  return can::setpoint_parts(link) | can::feedback_parts(link) | can::features_parts(link) |
         can::status_parts(link) | can::part_bit(can::Part::Sync) |
         can::part_bit(can::Part::EmcyController) | can::part_bit(can::Part::EmcyArm) |
         can::part_bit(can::Part::HeartbeatController) | can::part_bit(can::Part::HeartbeatArm) |
         can::part_bit(can::Part::Command);
}

// Frames the controller sends; the arm (or a master) sends the rest.
bool from_controller(can::Part p) {
  const can::Link any{};
  return (can::setpoint_parts(any) | can::setpoint_parts(can::Link{can::Bus::Classic, 1, 2}) |
          can::status_parts(any) | can::part_bit(can::Part::EmcyController) |
          can::part_bit(can::Part::HeartbeatController)) &
         can::part_bit(p);
}

// The project's decoder for the part: Ok when the frame carries a valid message.
can::CodecError decode(const can::Link& link, can::Part p, const can::Frame& f) {
  switch (p) {
    case can::Part::Sync: {
      std::uint8_t c = 0;
      return can::decode_sync(f, c);
    }
    case can::Part::EmcyController:
    case can::Part::EmcyArm: {
      can::EmcyMsg m{};
      return can::decode_emcy(link, f, m);
    }
    case can::Part::HeartbeatController:
    case can::Part::HeartbeatArm: {
      can::NmtState s{};
      return can::decode_heartbeat(link, f, s);
    }
    case can::Part::Command: {
      can::CommandMsg m{};
      return can::decode_command(link, f, m);
    }
    default:
      break;
  }
  const std::uint32_t bit = can::part_bit(p);
  if (can::setpoint_parts(link) & bit) {
    can::SetpointMsg m{};
    return can::decode_setpoint(link, f, m);
  }
  if (can::feedback_parts(link) & bit) {
    can::FeedbackMsg m{};
    return can::decode_feedback(link, f, m);
  }
  if (can::features_parts(link) & bit) {
    can::FeaturesMsg m{};
    return can::decode_features(link, f, m);
  }
  can::StatusMsg m{};
  return can::decode_status(link, f, m);
}

// What the DBC says of the frame: empty when it matches (length, format, every signal in range).
std::string dbc_mismatch(const dbc::Database& db, const can::Frame& f) {
  const auto it = db.messages.find(f.id);
  if (it == db.messages.end()) return "id not in the DBC";
  const dbc::Message& m = it->second;
  if (m.len != f.len)
    return m.name + ": length " + std::to_string(f.len) + ", DBC " + std::to_string(m.len);
  if (m.fd != ((f.flags & can::kFlagFd) != 0)) return m.name + ": classic/FD format differs";
  for (const dbc::Signal& s : m.signals) {
    if (s.start + s.length > 8 * f.len) return m.name + "." + s.name + " beyond the payload";
    if (s.min >= s.max) continue;  // no range given
    const double v = dbc::physical(f.data, s);
    const double slack = 1e-9 * std::max(1.0, std::abs(s.max - s.min));
    if (v < s.min - slack || v > s.max + slack)
      return m.name + "." + s.name + " = " + std::to_string(v) + " outside its DBC range";
  }
  return {};
}

class Checker {
 public:
  Checker(const can::Link& link, const dbc::Database& db, const rt::Limits& limits,
          std::uint32_t period_us)
      : link_(link), db_(db), limits_(limits), period_us_(period_us) {
    can::receiver_init(controller_rx_, link, can::Role::Controller, 1);
    can::receiver_init(arm_rx_, link, can::Role::Arm, 1);
    can::receiver_init(node_rx_, link, can::Role::Controller, rt::can::NodeConfig{}.max_delta);
    can::assembler_init(setpoint_, can::setpoint_parts(link));
  }
  void frame(const LogFrame& lf, std::size_t line);
  CheckReport finish() {
    close_period();
    std::vector<std::uint32_t> periods(setpoint_sync_.size(), 1);
    for (std::size_t i = 1; i < periods.size(); ++i)
      periods[i] = setpoint_sync_[i] - setpoint_sync_[i - 1];
    const std::vector<std::size_t> over =
        limit_violations(setpoints_, limits_, period_us_ * 1e-6, link_.bus, periods);
    r_.limit_violations = static_cast<std::uint32_t>(over.size());
    for (std::size_t i = 0; i < over.size() && i < 3; ++i)
      problem(0, "setpoint " + std::to_string(over[i]) + " beyond the controller's limits");
    return r_;
  }

 private:
  void problem(std::size_t line, const std::string& what) {
    if (r_.problems.size() < kMaxProblems)
      r_.problems.push_back("frame " + std::to_string(line) + ": " + what);
  }
  void close_period() {
    if (!in_period_) return;
    if (period_setpoints_ == 0) ++r_.missing_setpoints;
    if (period_setpoints_ > 1) r_.extra_setpoints += period_setpoints_ - 1;
  }
  bool valid(const LogFrame& lf, can::Part part, std::size_t line);
  void e2e(const can::Frame& f, can::Part part, std::size_t line);
  void period(const can::Frame& f, can::Part part, std::size_t line);
  void watchdog(const can::Frame& f, can::Part part);

  can::Link link_;
  const dbc::Database& db_;
  can::Receiver controller_rx_{}, arm_rx_{};
  can::Receiver node_rx_{};          // as the controller's node receives (its max_delta)
  std::int32_t since_feedback_ = 0;  // SYNCs since the last feedback node_rx_ accepted
  bool stale_reported_ = false;      // a stale-input EMCY came since that feedback
  can::Assembler setpoint_{};
  can::SetpointMsg building_{};
  std::vector<can::SetpointMsg> setpoints_;
  std::vector<std::uint32_t> setpoint_sync_;  // SYNCs seen when each setpoint completed
  rt::Limits limits_;
  std::uint32_t period_us_;
  bool in_period_ = false;
  std::uint32_t period_setpoints_ = 0;
  CheckReport r_;
};

bool Checker::valid(const LogFrame& lf, can::Part part, std::size_t line) {
  std::string why;
  if (lf.error_frame) {
    why = "error frame";
  } else if (lf.remote) {
    why = "remote frame";
  } else if (part == can::Part::Count_) {
    why = "unknown id";
  } else if (!(bus_parts(link_) & can::part_bit(part))) {
    why = std::string(can::part_spec(link_, part).name) + " does not belong on this bus";
  } else if (const can::CodecError e = decode(link_, part, lf.frame); e != can::CodecError::Ok) {
    why = std::string(can::part_spec(link_, part).name) + ": " + can::to_string(e);
  } else {
    why = dbc_mismatch(db_, lf.frame);
  }
  if (why.empty()) return true;
  ++r_.invalid_frames;
  char id[16];
  std::snprintf(id, sizeof id, "%03X", static_cast<unsigned>(lf.frame.id));
  problem(line, std::string(id) + ": " + why);
  return false;
}

void Checker::e2e(const can::Frame& f, can::Part part, std::size_t line) {
  auto check = [&](can::Receiver& rx, const char* role) {
    const can::RxResult res = can::receive(rx, f, nullptr);
    if (res == can::RxResult::Ok) return;
    ++r_.e2e_errors;
    problem(line, std::string(role) + " receiver: " + can::to_string(res));
  };
  if (part == can::Part::Sync || !from_controller(part)) check(controller_rx_, "controller");
  if (part == can::Part::Sync || from_controller(part)) check(arm_rx_, "arm");
}

void Checker::period(const can::Frame& f, can::Part part, std::size_t line) {
  if (part == can::Part::Command) {
    can::CommandMsg cmd{};
    if (can::decode_command(link_, f, cmd) == can::CodecError::Ok &&
        cmd.command == can::CommandCode::Start)
      r_.started = true;
    return;
  }
  if (!r_.started) return;
  if (part == can::Part::Sync) {
    close_period();
    if (in_period_ && period_setpoints_ == 0) problem(line, "no setpoint since the last SYNC");
    ++r_.sync;
    in_period_ = true;
    period_setpoints_ = 0;
  } else if (can::setpoint_parts(link_) & can::part_bit(part)) {
    can::decode_setpoint(link_, f, building_);  // valid(): it decodes
    if (can::assembler_add(setpoint_, part, can::e2e_counter(can::part_spec(link_, part), f))) {
      setpoints_.push_back(building_);
      setpoint_sync_.push_back(r_.sync);
      ++r_.setpoints;
      ++period_setpoints_;
    }
  }
}

// What the controller saw of the feedback, and when it reported a stale-input hold.
void Checker::watchdog(const can::Frame& f, can::Part part) {
  if (part == can::Part::Sync) {
    ++since_feedback_;
  } else if (can::feedback_parts(link_) & can::part_bit(part)) {
    if (can::rx_accepted(can::receive(node_rx_, f, nullptr))) {
      since_feedback_ = 0;
      stale_reported_ = false;
    }
  } else if (part == can::Part::EmcyController) {
    // The first stale-input EMCY of an outage: after a ResetFault during the same outage the
    // controller holds again at once, which is right, and not a watchdog latency.
    can::EmcyMsg e{};
    if (can::decode_emcy(link_, f, e) == can::CodecError::Ok &&
        e.fault == static_cast<std::uint8_t>(rt::Fault::StaleInput) && !stale_reported_) {
      r_.stale_hold_cycles = std::max(r_.stale_hold_cycles, since_feedback_);
      stale_reported_ = true;
    }
  }
}

void Checker::frame(const LogFrame& lf, std::size_t line) {
  ++r_.frames;
  const can::Part part = lf.frame.flags & can::kFlagExtended ? can::Part::Count_
                                                             : can::part_for_id(link_, lf.frame.id);
  if (part != can::Part::Count_ && !lf.error_frame && !lf.remote) watchdog(lf.frame, part);
  if (!valid(lf, part, line)) return;
  e2e(lf.frame, part, line);
  period(lf.frame, part, line);
}

}  // namespace

const dbc::Database& protocol_dbc() {
  static const dbc::Database db = [] {
    std::istringstream in(detail::kProtocolDbc);
    return dbc::parse(in, "btdmp.dbc");
  }();
  return db;
}

double norm3(const rt::real* v) {
  return std::sqrt(double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2]);
}

std::vector<std::size_t> limit_violations(const std::vector<can::SetpointMsg>& sp,
                                          const rt::Limits& l, double period_s, can::Bus bus,
                                          const std::vector<std::uint32_t>& periods) {
  // Worst quantisation per component (docs/can.md): a difference of two values is off by at
  // most twice that, a 3-vector by sqrt(3) times more.
  const double root3 = std::sqrt(3.0);
  const double dp_q = 2 * (bus == can::Bus::Fd ? 0.5e-6 : 8e-6) * root3;
  const double dv_q = 2 * 5e-5 * root3, dw_q = 2 * 5e-4 * root3;
  std::vector<std::size_t> over;
  for (std::size_t i = 0; i < sp.size(); ++i) {
    bool bad = norm3(sp[i].velocity) > l.max_speed + dv_q / 2 ||
               norm3(sp[i].angular_velocity) > l.max_angular_speed + dw_q / 2;
    if (i > 0) {
      // Setpoints lost on the way (a link down, a dropped frame) leave a gap of several periods:
      // the controller may have moved through it within the limits of each period.
      const double dt = period_s * (i < periods.size() && periods[i] > 1 ? periods[i] : 1);
      rt::real dv[3], dw[3], dp[3];
      for (int k = 0; k < 3; ++k) {
        dv[k] = sp[i].velocity[k] - sp[i - 1].velocity[k];
        dw[k] = sp[i].angular_velocity[k] - sp[i - 1].angular_velocity[k];
        dp[k] = sp[i].position[k] - sp[i - 1].position[k];
      }
      bad = bad || norm3(dv) > l.max_acceleration * dt + dv_q ||
            norm3(dw) > l.max_angular_acceleration * dt + dw_q ||
            norm3(dp) > l.max_speed * dt + dp_q;
    }
    if (bad) over.push_back(i);
  }
  return over;
}

CheckReport check_log(const std::vector<LogFrame>& log, const can::Link& link,
                      const dbc::Database& db, const rt::Limits& limits, std::uint32_t period_us) {
  if (period_us == 0)
    period_us = 1'000'000 /
                (link.bus == can::Bus::Fd ? can::kFdConfig.cycle_hz : can::kClassicConfig.cycle_hz);
  Checker c(link, db, limits, period_us);
  for (std::size_t i = 0; i < log.size(); ++i) c.frame(log[i], i + 1);
  return c.finish();
}

}  // namespace btdmp::armsim
