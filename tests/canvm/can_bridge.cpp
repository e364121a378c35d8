// can_bridge: forwards CAN (FD) frames between two SocketCAN interfaces both ways and injects
// faults on a schedule, so the fault tests can break the link between the controller and the arm
// in controlled, repeatable ways. It runs inside the CAN VM (tools/canvm/run); docs/can.md,
// "Testing on a real kernel", describes it.
//
//   can_bridge IF_A IF_B [--seed N] [--clock-from ID] [--sync-clock-us P] [--duration-ms MS]
//              [--rule RULE]...
//
// RULE is KIND:ID[:ARG][@T0+D]: ID is a hex or decimal CAN id or "any"; the optional window is
// T0..T0+D ms on the bridge's clock (from its start, or from the first frame of --clock-from ID).
//   drop:ID[:P]        drop each matching frame with probability P (default 1; seeded by --seed)
//   corrupt:ID[:BYTE]  XOR data byte BYTE (default the last) with 0xFF: a CRC or data error
//   replay:ID          send the last frame forwarded with this id again instead (stale counter)
//   length:ID[:LEN]    forward with length LEN (default one valid length shorter)
// The first drop that hits ends a frame's processing; the other kinds apply in the order given.
// On SIGINT or SIGTERM (or after --duration-ms) it prints what it forwarded and did, and exits 0.
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <charconv>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace {

enum class Kind { Drop, Corrupt, Replay, Length };

struct Rule {
  std::string text;  // as given, for the report
  Kind kind = Kind::Drop;
  std::optional<canid_t> id;  // empty: any id
  double probability = 1.0;
  std::optional<unsigned> arg;  // corrupt: byte; length: new length
  std::optional<std::int64_t> t0_ms, duration_ms;
  unsigned long matched = 0, applied = 0;
};

struct Options {
  std::string if_a, if_b;
  std::uint64_t seed = 1;
  std::optional<canid_t> clock_from;
  // The clock counts bus time, this many microseconds per SYNC (0x080) after the clock starts,
  // instead of wall time: a fault window then covers the same control cycles however slowly
  // the emulator runs.
  std::optional<std::int64_t> sync_clock_us;
  std::optional<std::int64_t> duration_ms;
  std::vector<Rule> rules;
};

[[noreturn]] void fail(const std::string& message) {
  throw std::runtime_error(message);
}

std::uint64_t parse_number(std::string_view s, const std::string& what) {
  int base = 10;
  if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
    s.remove_prefix(2);
    base = 16;
  }
  std::uint64_t v = 0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v, base);
  if (s.empty() || ec != std::errc{} || end != s.data() + s.size()) {
    fail("bad " + what + " '" + std::string(s) + "'");
  }
  return v;
}

double parse_probability(std::string_view s) {
  const std::string str(s);
  char* end = nullptr;
  const double p = std::strtod(str.c_str(), &end);
  if (str.empty() || *end != '\0' || !(p >= 0.0 && p <= 1.0)) {
    fail("bad probability '" + str + "' (want 0..1)");
  }
  return p;
}

std::optional<canid_t> parse_id(std::string_view s) {
  if (s == "any") return std::nullopt;
  const std::uint64_t id = parse_number(s, "CAN id");
  if (id > CAN_EFF_MASK) fail("CAN id '" + std::string(s) + "' above 29 bits");
  return static_cast<canid_t>(id);
}

// The window suffix "@T0+D" (ms), removed from spec.
void parse_window(std::string& spec, Rule& rule) {
  const auto at = spec.find('@');
  if (at == std::string::npos) return;
  const std::string window = spec.substr(at + 1);
  spec.resize(at);
  const auto plus = window.find('+');
  if (plus == std::string::npos) fail("bad window '@" + window + "' (want @T0+D in ms)");
  rule.t0_ms = static_cast<std::int64_t>(parse_number(window.substr(0, plus), "window start"));
  rule.duration_ms =
      static_cast<std::int64_t>(parse_number(window.substr(plus + 1), "window length"));
}

Rule parse_rule(const std::string& text) {
  Rule rule;
  rule.text = text;
  std::string spec = text;
  parse_window(spec, rule);
  std::vector<std::string> parts;
  for (std::size_t start = 0;;) {
    const auto colon = spec.find(':', start);
    parts.push_back(spec.substr(start, colon - start));
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  if (parts.size() < 2 || parts.size() > 3) fail("bad rule '" + text + "' (want KIND:ID[:ARG])");
  const std::string& kind = parts[0];
  if (kind == "drop")
    rule.kind = Kind::Drop;
  else if (kind == "corrupt")
    rule.kind = Kind::Corrupt;
  else if (kind == "replay")
    rule.kind = Kind::Replay;
  else if (kind == "length")
    rule.kind = Kind::Length;
  else
    fail("unknown rule kind '" + kind + "' in '" + text + "'");
  rule.id = parse_id(parts[1]);
  if (parts.size() == 3) {
    if (rule.kind == Kind::Drop)
      rule.probability = parse_probability(parts[2]);
    else if (rule.kind == Kind::Replay)
      fail("replay takes no argument: '" + text + "'");
    else
      rule.arg = static_cast<unsigned>(parse_number(parts[2], "argument"));
    if (rule.arg && *rule.arg > CANFD_MAX_DLEN) fail("argument above 64 in '" + text + "'");
  }
  return rule;
}

Options parse_options(int argc, char** argv) {
  Options o;
  std::vector<std::string> positional;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) fail(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "--seed")
      o.seed = parse_number(value(), "seed");
    else if (arg == "--clock-from")
      o.clock_from = parse_id(value());
    else if (arg == "--sync-clock-us")
      o.sync_clock_us = static_cast<std::int64_t>(parse_number(value(), "sync clock"));
    else if (arg == "--duration-ms")
      o.duration_ms = static_cast<std::int64_t>(parse_number(value(), "duration"));
    else if (arg == "--rule")
      o.rules.push_back(parse_rule(value()));
    else if (arg.rfind("--", 0) == 0)
      fail("unknown option '" + arg + "'");
    else
      positional.push_back(arg);
  }
  if (positional.size() != 2) fail("want two interfaces: can_bridge IF_A IF_B [options]");
  o.if_a = positional[0];
  o.if_b = positional[1];
  return o;
}

int open_socket(const std::string& name) {
  const int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK, CAN_RAW);
  if (fd < 0) fail("socket(PF_CAN): " + std::string(std::strerror(errno)));
  const int on = 1;
  if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) != 0) {
    fail(name + ": CAN_RAW_FD_FRAMES: " + std::strerror(errno));
  }
  const unsigned index = if_nametoindex(name.c_str());
  if (index == 0) fail("no interface '" + name + "'");
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    fail("bind " + name + ": " + std::strerror(errno));
  }
  return fd;
}

volatile std::sig_atomic_t stop_requested = 0;
void on_signal(int) {
  stop_requested = 1;
}

std::int64_t now_ms() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000 + ts.tv_nsec / 1000000;
}

// splitmix64: a seeded, portable stream (std:: distributions differ between libraries).
struct Random {
  std::uint64_t state;
  double next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  }
};

struct Frame {
  canfd_frame f{};
  bool fd = false;  // read as a CAN FD frame (CANFD_MTU)
  canid_t id() const { return f.can_id & (f.can_id & CAN_EFF_FLAG ? CAN_EFF_MASK : CAN_SFF_MASK); }
};

// The valid FD data lengths; a classic frame takes 0..8.
unsigned shorter_length(unsigned len, bool fd) {
  static constexpr std::array<unsigned, 15> lengths{0, 1,  2,  3,  4,  5,  6, 7,
                                                    8, 12, 16, 20, 24, 32, 48};
  if (len == 0) return 1;
  if (!fd) return len - 1;
  unsigned shorter = 0;
  for (unsigned l : lengths) {
    if (l < len) shorter = l;
  }
  return shorter;
}

bool valid_length(unsigned len, bool fd) {
  if (len <= CAN_MAX_DLEN) return true;
  return fd &&
         (len == 12 || len == 16 || len == 20 || len == 24 || len == 32 || len == 48 || len == 64);
}

// The last frame forwarded per id, for replay; bounded (the protocol uses a few dozen ids).
class LastFrames {
 public:
  void remember(const Frame& frame) {
    for (std::size_t i = 0; i < used_; ++i) {
      if (slots_[i].id() == frame.id()) {
        slots_[i] = frame;
        return;
      }
    }
    if (used_ < slots_.size()) slots_[used_++] = frame;
  }
  const Frame* find(canid_t id) const {
    for (std::size_t i = 0; i < used_; ++i) {
      if (slots_[i].id() == id) return &slots_[i];
    }
    return nullptr;
  }

 private:
  std::array<Frame, 128> slots_{};
  std::size_t used_ = 0;
};

class Bridge {
 public:
  explicit Bridge(Options options) : o_(std::move(options)), random_{o_.seed} {}
  int run();

 private:
  bool in_window(const Rule& r, std::int64_t t) const {
    if (!r.t0_ms) return true;
    return clock_started_ && t >= *r.t0_ms && t < *r.t0_ms + *r.duration_ms;
  }
  bool apply_rules(Frame& frame);
  void pump(int from, int to, unsigned long& forwarded, bool& error_seen);
  void report() const;

  Options o_;
  Random random_;
  LastFrames last_;
  std::int64_t start_ms_ = 0;
  std::int64_t syncs_ = 0;  // SYNCs since the clock started (--sync-clock-us)
  bool clock_started_ = false;
  unsigned long a2b_ = 0, b2a_ = 0, rx_errors_ = 0, tx_errors_ = 0, tx_full_ = 0;
};

// Applies the rules to one frame; false: drop it.
bool Bridge::apply_rules(Frame& frame) {
  const canid_t id = frame.id();
  if (!clock_started_ && (!o_.clock_from || *o_.clock_from == id)) {
    clock_started_ = true;
    if (o_.clock_from) start_ms_ = now_ms();
  }
  if (clock_started_ && id == 0x080) ++syncs_;
  const std::int64_t t =
      o_.sync_clock_us ? syncs_ * *o_.sync_clock_us / 1000 : now_ms() - start_ms_;
  for (Rule& r : o_.rules) {
    if ((r.id && *r.id != id) || !in_window(r, t)) continue;
    ++r.matched;
    switch (r.kind) {
      case Kind::Drop:
        // Drawn for every match so the drops depend only on the seed and the frame sequence.
        if (random_.next() < r.probability) {
          ++r.applied;
          return false;
        }
        break;
      case Kind::Corrupt: {
        const unsigned byte = r.arg.value_or(frame.f.len == 0 ? 0u : frame.f.len - 1u);
        if (byte < frame.f.len) {
          frame.f.data[byte] ^= 0xFF;
          ++r.applied;
        }
        break;
      }
      case Kind::Replay:
        if (const Frame* old = last_.find(id)) {
          frame = *old;
          ++r.applied;
        }
        break;
      case Kind::Length: {
        const unsigned len = r.arg.value_or(shorter_length(frame.f.len, frame.fd));
        if (valid_length(len, frame.fd) && len != frame.f.len) {
          if (len > frame.f.len) std::memset(frame.f.data + frame.f.len, 0, len - frame.f.len);
          frame.f.len = static_cast<__u8>(len);
          ++r.applied;
        }
        break;
      }
    }
  }
  return true;
}

// Moves what is waiting on one socket to the other: at most a batch per call, so that one busy
// direction cannot starve the other.
void Bridge::pump(int from, int to, unsigned long& forwarded, bool& error_seen) {
  for (int n = 0; n < 64; ++n) {
    Frame frame;
    const ssize_t got = read(from, &frame.f, sizeof frame.f);
    if (got < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
        ++rx_errors_;  // e.g. ENETDOWN while the script takes the interface down
        error_seen = true;
      }
      return;
    }
    if (got != CAN_MTU && got != CANFD_MTU) {
      ++rx_errors_;
      continue;
    }
    frame.fd = got == CANFD_MTU;
    if (!apply_rules(frame)) continue;
    const std::size_t size = frame.fd ? CANFD_MTU : CAN_MTU;
    if (write(to, &frame.f, size) == static_cast<ssize_t>(size)) {
      ++forwarded;
      last_.remember(frame);
    } else if (errno == ENOBUFS || errno == EAGAIN) {
      ++tx_full_;  // the other side's queue is full: the frame is lost, as on a real bus
    } else {
      ++tx_errors_;
      error_seen = true;
    }
  }
}

void Bridge::report() const {
  std::printf("can_bridge: forwarded %s->%s %lu %s->%s %lu\n", o_.if_a.c_str(), o_.if_b.c_str(),
              a2b_, o_.if_b.c_str(), o_.if_a.c_str(), b2a_);
  std::printf("can_bridge: rx_errors %lu tx_errors %lu tx_full %lu\n", rx_errors_, tx_errors_,
              tx_full_);
  for (const Rule& r : o_.rules) {
    std::printf("can_bridge: rule %s matched %lu applied %lu\n", r.text.c_str(), r.matched,
                r.applied);
  }
  std::fflush(stdout);
}

int Bridge::run() {
  const int a = open_socket(o_.if_a);
  const int b = open_socket(o_.if_b);
  start_ms_ = now_ms();
  std::array<pollfd, 2> fds{pollfd{a, POLLIN, 0}, pollfd{b, POLLIN, 0}};
  std::printf("can_bridge: %s <-> %s, %zu rules\n", o_.if_a.c_str(), o_.if_b.c_str(),
              o_.rules.size());
  std::fflush(stdout);
  while (!stop_requested) {
    if (o_.duration_ms && now_ms() - start_ms_ >= *o_.duration_ms) break;
    const int ready = poll(fds.data(), fds.size(), 50);
    if (ready < 0 && errno != EINTR) fail(std::string("poll: ") + std::strerror(errno));
    bool error_a = false, error_b = false;
    if (ready > 0 && fds[0].revents) pump(a, b, a2b_, error_a);
    if (ready > 0 && fds[1].revents) pump(b, a, b2a_, error_b);
    // A socket on a downed interface reports POLLERR until it comes back: do not spin on it.
    if (error_a || error_b) usleep(10000);
  }
  report();
  close(a);
  close(b);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  try {
    return Bridge(parse_options(argc, argv)).run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "can_bridge: error: %s\n", e.what());
    return 2;
  }
}
