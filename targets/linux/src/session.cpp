// The controller daemon's decisions: docs/can.md, "The Linux controller", says what it does on
// each fault.
#include "btdmp/linux/session.hpp"

#include <cstdio>
#include <utility>

namespace btdmp::linux_target {
namespace {

namespace can = rt::can;
using socketcan::Status;

bool is_emcy(const can::ControllerNode& node, const can::Frame& f) {
  return f.id == can::part_spec(node.config.link, can::Part::EmcyController).id;
}

}  // namespace

NextDeadline next_deadline(std::uint64_t deadline, std::uint64_t now, std::uint32_t period_us) {
  const std::uint64_t next = deadline + period_us;
  if (now <= next) return {next, 0};
  const std::uint64_t skipped = (now - next) / period_us + 1;  // deadlines at or before now
  return {next + skipped * period_us, skipped};
}

const char* fault_name(std::uint8_t code) {
  if (code >= static_cast<std::uint8_t>(can::NodeFault::SyncLost))
    return can::to_string(static_cast<can::NodeFault>(code));
  return rt::to_string(static_cast<rt::Fault>(code));
}

Session::Session(can::ControllerNode& node, Port& port, const SessionConfig& config, Log log)
    : node_(node), port_(port), config_(config), log_(std::move(log)) {
  reported_fault_ = can::node_fault_code(node_);
}

void Session::track_fault() {
  const std::uint8_t code = can::node_fault_code(node_);
  if (code == reported_fault_) return;
  char line[128];
  if (code != 0) {
    ++stats_.fault_counts[code];
    std::snprintf(line, sizeof line, "fault 0x%02X (%s) at cycle %u: holding", unsigned{code},
                  fault_name(code), unsigned{node_.counters.cycles});
  } else {
    std::snprintf(line, sizeof line, "fault cleared at cycle %u", unsigned{node_.counters.cycles});
  }
  log_(line);
  reported_fault_ = code;
}

void Session::send(can::Outbox& out, std::uint64_t now_us) {
  track_fault();
  for (std::uint8_t i = 0; i < out.count; ++i) {
    const can::Frame& f = out.frames[i];
    const socketcan::Result r = down_ ? socketcan::Result{Status::Down, 0, {}} : port_.send(f);
    switch (r.status) {
      case Status::Ok:
        ++stats_.frames_out;
        break;
      case Status::WouldBlock:
      case Status::NoBuffer:
        // The queue is full: the frame is dropped, never retried in a loop; the next cycle
        // sends a fresh setpoint anyway.
        ++stats_.tx_dropped;
        event(can::NodeEvent::TxOverflow, now_us);
        break;
      case Status::Down:
        ++stats_.down_dropped;
        if (is_emcy(node_, f) && pending_count_ < std::size(pending_emcy_))
          pending_emcy_[pending_count_++] = f;
        lost_link(r, now_us);  // no-op when already down
        break;
      case Status::Error:
        if (stats_.tx_errors++ == 0) log_(r.message);
        break;
    }
  }
  out.count = 0;
}

void Session::event(can::NodeEvent e, std::uint64_t now_us) {
  can::Outbox out{};
  can::node_event(node_, e, now_us, out);
  send(out, now_us);
}

void Session::lost_link(const socketcan::Result& why, std::uint64_t now_us) {
  if (down_) return;
  down_ = true;
  ++stats_.link_down;
  next_reopen_us_ = now_us + config_.reopen_interval_us;
  log_(why.message + "; holding, reopening every " +
       std::to_string(config_.reopen_interval_us / 1000) + " ms");
  event(can::NodeEvent::LinkDown, now_us);
}

void Session::drain(std::uint64_t now_us) {
  for (std::uint32_t n = 0; n < config_.max_frames_per_drain && !down_; ++n) {
    socketcan::Received got{};
    const socketcan::Result r = port_.receive(got);
    if (r.status == Status::WouldBlock) break;
    if (!r.ok()) {  // down, or an error the socket cannot recover from: reopen it
      lost_link(r, now_us);
      break;
    }
    if (got.dropped > 0) {
      stats_.rx_dropped += got.dropped;
      event(can::NodeEvent::RxOverflow, now_us);
    }
    if (got.kind == socketcan::Received::Kind::Frame) {
      ++stats_.frames_in;
      can::Outbox out{};
      can::node_receive(node_, got.frame, now_us, out);
      send(out, now_us);
    } else if (got.kind == socketcan::Received::Kind::Error) {
      ++stats_.error_frames;
      can::NodeEvent events[socketcan::kMaxErrorEvents];
      // CAN_ERR_CNT: the counters go out with the next status (StatusBus), first, so that the
      // status a bus-off sends at once carries them.
      if (got.error.has_counters)
        can::node_error_counters(node_, got.error.tx_errors, got.error.rx_errors);
      const std::size_t count = socketcan::to_events(got.error, events);
      for (std::size_t i = 0; i < count; ++i) event(events[i], now_us);
    }
  }
}

void Session::poll(std::uint64_t now_us) {
  if (down_ && now_us >= next_reopen_us_) {
    ++stats_.reopen_attempts;
    const socketcan::Result r = port_.reopen();
    if (r.ok()) {
      down_ = false;
      log_("interface back up; the fault stays latched until a reset command");
      can::Outbox out{};
      for (std::uint8_t i = 0; i < pending_count_; ++i) out.frames[out.count++] = pending_emcy_[i];
      pending_count_ = 0;
      send(out, now_us);
      event(can::NodeEvent::LinkUp, now_us);
    } else {
      if (r.message != last_reopen_error_) log_(r.message);  // said once, not 10x a second
      last_reopen_error_ = r.message;
      next_reopen_us_ = now_us + config_.reopen_interval_us;
    }
  }
  can::Outbox out{};
  can::node_poll(node_, now_us, out);
  send(out, now_us);
}

void Session::cycle(std::uint64_t now_us) {
  can::Outbox out{};
  can::node_cycle(node_, now_us, out);
  send(out, now_us);
}

void Session::late(std::uint64_t skipped, std::uint64_t now_us) {
  ++stats_.late_cycles;
  stats_.skipped_periods += skipped;
  event(can::NodeEvent::DeadlineMiss, now_us);
}

void Session::begin_shutdown(std::uint64_t now_us) {
  if (shutting_down_) return;
  shutting_down_ = true;
  shutdown_started_us_ = now_us;
  can::Outbox out{};
  can::node_shutdown(node_, out);
  send(out, now_us);
}

bool Session::done(std::uint64_t now_us) const {
  return shutting_down_ &&
         (can::node_at_rest(node_) || now_us - shutdown_started_us_ >= config_.shutdown_limit_us);
}

void Session::finish(std::uint64_t now_us) {
  can::Outbox out{};
  can::node_shutdown(node_, out);  // the last status frame: holding, at rest
  send(out, now_us);
}

std::string Session::summary() const {
  const can::NodeCounters& c = node_.counters;
  std::string s = "cycles " + std::to_string(c.cycles) + ", setpoints " +
                  std::to_string(c.setpoints) + ", commands " + std::to_string(c.commands) +
                  " (refused " + std::to_string(c.refused) + "); rx";
  for (std::size_t i = 0; i < can::kRxResultCount; ++i)
    s += std::string(i == 0 ? " " : ", ") + can::to_string(static_cast<can::RxResult>(i)) + " " +
         std::to_string(node_.rx.counts[i]);
  s += "; faults";
  bool any = false;
  for (std::size_t code = 1; code < 256; ++code) {
    if (stats_.fault_counts[code] == 0) continue;
    s += std::string(any ? ", " : " ") + fault_name(static_cast<std::uint8_t>(code)) + " x" +
         std::to_string(stats_.fault_counts[code]);
    any = true;
  }
  if (!any) s += " none";
  s += "; tx dropped " + std::to_string(stats_.tx_dropped) + ", rx dropped " +
       std::to_string(stats_.rx_dropped) + ", bus-off " + std::to_string(c.bus_off) +
       ", error-passive " + std::to_string(c.error_passive) + ", link down " +
       std::to_string(stats_.link_down) + ", deadline misses " + std::to_string(c.deadline_misses);
  return s;
}

}  // namespace btdmp::linux_target
