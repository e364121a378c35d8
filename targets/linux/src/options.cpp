// btdmp-controller's options: docs/can.md, "The Linux controller", lists them.
#include "btdmp/linux/options.hpp"

#include <charconv>
#include <string_view>

namespace btdmp::linux_target {
namespace {

// A whole decimal number in [lo, hi]; false for anything else ("12x", "", "-1", overflow).
bool parse_number(std::string_view text, std::uint64_t lo, std::uint64_t hi, std::uint64_t& out) {
  std::uint64_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || v < lo || v > hi)
    return false;
  out = v;
  return true;
}

std::string range_error(std::string_view option, std::string_view value, std::uint64_t lo,
                        std::uint64_t hi) {
  return "bad " + std::string(option) + " '" + std::string(value) + "': expected a whole number " +
         std::to_string(lo) + ".." + std::to_string(hi);
}

// Reads the value of one option into `o`; the error names the option and the value.
std::string apply(std::string_view name, std::string_view value, Options& o) {
  std::uint64_t n = 0;
  const auto number = [&](std::uint64_t lo, std::uint64_t hi) {
    return parse_number(value, lo, hi, n) ? std::string() : range_error(name, value, lo, hi);
  };
  std::string e;
  if (name == "--can") {
    if (value.empty()) return "--can needs an interface name";
    o.interface = value;
  } else if (name == "--model") {
    o.model = value;
  } else if (name == "--bus") {
    if (value != "fd" && value != "classic")
      return "unknown --bus '" + std::string(value) + "' (fd, classic)";
    o.bus = value == "fd" ? rt::can::Bus::Fd : rt::can::Bus::Classic;
  } else if (name == "--pace") {
    if (value != "sync" && value != "free")
      return "unknown --pace '" + std::string(value) + "' (sync, free)";
    o.pacing = value == "sync" ? rt::can::Pacing::Sync : rt::can::Pacing::FreeRunning;
  } else if (name == "--node") {
    if ((e = number(1, rt::can::kMaxNode)).empty()) o.node = static_cast<std::uint8_t>(n);
  } else if (name == "--arm-node") {
    if ((e = number(1, rt::can::kMaxNode)).empty()) o.arm_node = static_cast<std::uint8_t>(n);
  } else if (name == "--period-us") {
    if ((e = number(1, rt::kMaxPeriodUs)).empty()) o.period_us = static_cast<std::uint32_t>(n);
  } else if (name == "--watchdog-us") {
    if ((e = number(1, 10'000'000)).empty()) o.watchdog_us = static_cast<std::uint32_t>(n);
  } else if (name == "--end-hold-us") {
    if ((e = number(0, rt::kMaxEndHoldUs)).empty()) o.end_hold_us = static_cast<std::uint32_t>(n);
  } else if (name == "--sync-timeout-us") {
    if ((e = number(0, 60'000'000)).empty()) o.sync_timeout_us = static_cast<std::uint32_t>(n);
  } else if (name == "--sched-fifo") {
    if ((e = number(1, 99)).empty()) o.sched_fifo = static_cast<int>(n);
  } else if (name == "--status-every") {
    if ((e = number(1, 65535)).empty()) o.status_every = static_cast<std::uint16_t>(n);
  } else {
    return "unknown option '" + std::string(name) + "'";
  }
  return e;
}

bool takes_value(std::string_view name) {
  for (const char* v :
       {"--can", "--model", "--bus", "--pace", "--node", "--arm-node", "--period-us",
        "--watchdog-us", "--end-hold-us", "--sync-timeout-us", "--sched-fifo", "--status-every"})
    if (name == v) return true;
  return false;
}

std::string check(const Options& o, bool builtin_model) {
  if (!builtin_model && o.model.empty()) return "--model MODEL.json is required";
  if (o.node == o.arm_node)
    return "--node and --arm-node are both " + std::to_string(o.node) + ": they must differ";
  return {};
}

}  // namespace

std::string require_interface(const Options& o) {
  return o.interface.empty() ? "--can IFACE is required (e.g. --can can0)" : std::string();
}

ParseResult parse_options(int argc, const char* const* argv, bool builtin_model) {
  ParseResult r;
  for (int i = 1; i < argc; ++i) {
    std::string_view arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      r.options.help = true;
      return r;
    }
    if (arg == "--mlock") {
      r.options.mlock = true;
      continue;
    }
    std::string_view value;
    bool has_value = false;
    if (const std::size_t eq = arg.find('=');
        arg.starts_with("--") && eq != std::string_view::npos) {
      value = arg.substr(eq + 1);  // --bus=fd
      arg = arg.substr(0, eq);
      has_value = true;
    }
    if (!takes_value(arg)) {
      r.error = arg.starts_with("-") ? "unknown option '" + std::string(arg) + "'"
                                     : "unexpected argument '" + std::string(arg) + "'";
      return r;
    }
    if (builtin_model && arg == "--model") {
      r.error = "--model: this controller has its model built in (btdmp_add_controller)";
      return r;
    }
    if (!has_value) {
      if (i + 1 >= argc) {
        r.error = std::string(arg) + " needs a value";
        return r;
      }
      value = argv[++i];
    }
    if (r.error = apply(arg, value, r.options); !r.ok()) return r;
  }
  r.error = check(r.options, builtin_model);
  return r;
}

std::string usage(const std::string& program, bool builtin_model) {
  std::string s = "usage: " + program + " --can IFACE" +
                  (builtin_model ? "" : " --model MODEL.json") + " [options]\n";
  s += "  --bus fd|classic     CAN FD (1 kHz) or classic CAN 2.0 (500 Hz); default fd\n"
       "  --node N             controller node id 1..63; default 1\n"
       "  --arm-node N         arm node id 1..63; default 2\n"
       "  --pace sync|free     step on each SYNC frame, or on the own clock; default sync\n"
       "  --period-us N        control period; default 1000 (fd) or 2000 (classic)\n"
       "  --watchdog-us N      oldest feedback the controller acts on; default 10 periods\n"
       "  --end-hold-us N      end hold of an action's last DMP; default 100000\n"
       "  --sync-timeout-us N  SYNC pacing: hold after N us without SYNC; 0 = off; default 50000\n"
       "  --sched-fifo PRIO    run under SCHED_FIFO at PRIO 1..99\n"
       "  --mlock              lock all pages in memory (mlockall)\n"
       "  --status-every N     cycles between status messages; default 10 (fd, 100 Hz) or\n"
       "                       50 (classic, 10 Hz)\n";
  return s;
}

std::uint32_t period_us(const Options& o) {
  if (o.period_us != 0) return o.period_us;
  return o.bus == rt::can::Bus::Fd ? 1'000'000 / rt::can::kFdConfig.cycle_hz
                                   : 1'000'000 / rt::can::kClassicConfig.cycle_hz;
}

std::uint32_t watchdog_us(const Options& o) {
  return o.watchdog_us != 0 ? o.watchdog_us : 10 * period_us(o);
}

std::uint16_t status_every(const Options& o) {
  if (o.status_every != 0) return o.status_every;
  const rt::can::BusConfig& c =
      o.bus == rt::can::Bus::Fd ? rt::can::kFdConfig : rt::can::kClassicConfig;
  return static_cast<std::uint16_t>(c.cycle_hz / c.status_hz);
}

rt::Config controller_config(const Options& o) {
  rt::Config c;
  c.period_us = period_us(o);
  c.watchdog_us = watchdog_us(o);
  c.end_hold_us = o.end_hold_us;
  return c;
}

rt::can::NodeConfig node_config(const Options& o) {
  rt::can::NodeConfig c;
  c.link = rt::can::Link{o.bus, o.node, o.arm_node};
  c.pacing = o.pacing;
  c.status_every = status_every(o);
  c.sync_timeout_us = o.sync_timeout_us;
  return c;
}

}  // namespace btdmp::linux_target
