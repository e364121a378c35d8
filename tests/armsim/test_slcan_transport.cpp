// armsim's SLCAN transport against a stand-in for QEMU's serial chardev: a Unix stream server
// whose far end is the loopback controller node, speaking SLCAN lines (rt/slcan.hpp). The trial
// must be the in-process loopback's, frame for frame, also when what follows a setpoint (a
// status, an EMCY) comes late, as it may on a loaded machine.
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

#include "btdmp/armsim/arm.hpp"
#include "btdmp/armsim/loopback.hpp"
#include "btdmp/learn/learn.hpp"
#include "btdmp/rt/slcan.hpp"

namespace {

using namespace btdmp;
namespace can = rt::can;

class SlcanServer {
 public:
  // `late`: the frames that follow a setpoint in one answer go out that much later.
  SlcanServer(const std::string& path, const rt::Model& model, const armsim::LoopbackConfig& lc,
              std::chrono::microseconds late)
      : loop_(model, lc), late_(late) {
    listener_ = ::socket(AF_UNIX, SOCK_STREAM, 0);
    REQUIRE(listener_ >= 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path.c_str(), sizeof addr.sun_path - 1);
    REQUIRE(::bind(listener_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0);
    REQUIRE(::listen(listener_, 1) == 0);
    thread_ = std::thread([this] { serve(); });
  }
  ~SlcanServer() {
    thread_.join();
    ::close(listener_);
  }
  std::uint32_t decode_errors = 0;

 private:
  void serve() {
    const int c = ::accept(listener_, nullptr, nullptr);
    if (c < 0) return;
    rt::slcan::Decoder d{};
    char buf[4096];
    for (;;) {
      const ssize_t n = ::read(c, buf, sizeof buf);
      if (n <= 0) break;
      for (ssize_t i = 0; i < n; ++i) {
        can::Frame f{};
        if (rt::slcan::feed(d, buf[i], f) == rt::slcan::Result::Frame) loop_.send(f);
      }
      can::Frame out{};
      bool after_setpoint = false;
      while (loop_.receive(out, 0)) {
        if (after_setpoint && late_.count() > 0) std::this_thread::sleep_for(late_);
        after_setpoint = out.id == setpoint_id_;
        char line[rt::slcan::kMaxLine];
        const std::size_t len = rt::slcan::encode(out, line, sizeof line);
        // The arm may have closed after its last command: EPIPE, not SIGPIPE.
        if (len == 0) ++decode_errors;
        if (::send(c, line, len, MSG_NOSIGNAL) != static_cast<ssize_t>(len)) break;
      }
    }
    decode_errors += d.errors;
    ::close(c);
  }
  armsim::Loopback loop_;
  std::chrono::microseconds late_;
  std::uint32_t setpoint_id_ = can::part_spec({}, can::Part::SetpointFd).id;
  int listener_ = -1;
  std::thread thread_;
};

}  // namespace

TEST_CASE("armsim over SLCAN on a Unix socket runs the loopback's trial frame for frame",
          "[armsim]") {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("btdmp-slcan-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const sim::SimModel m(learn::learn_files({std::string(BTDMP_DEMOS_DIR) + "/O1.csv"},
                                           (dir / "O1.json").string(), {}));
  sim::TrialConfig tc;
  tc.scenario = plant::Scenario::O1;
  tc.seed = 5;
  armsim::LoopbackConfig lc;
  lc.controller = sim::TrialScene(m.model(), m.names(), tc).controller_config();
  armsim::ArmConfig ac;
  ac.model_hash = m.model().hash;
  std::vector<std::string> frames[2];
  auto record = [&](int k) {
    return [&frames, k](const can::Frame& f, armsim::Direction d, std::uint64_t) {
      frames[k].push_back(std::to_string(static_cast<int>(d)) + ":" + std::to_string(f.id) + ":" +
                          std::string(reinterpret_cast<const char*>(f.data), f.len));
    };
  };
  armsim::Loopback loop(m.model(), lc);
  ac.on_frame = record(1);
  const armsim::ArmResult direct = armsim::run_arm(loop, m.model(), m.names(), tc, ac);
  CHECK(direct.trial.success);

  // 0: as the socket hands the lines over; 2 ms: every status reaches the arm after it has
  // already gone on with its setpoint (the arm waits for the setpoint only).
  const auto late = GENERATE(std::chrono::microseconds(0), std::chrono::microseconds(2000));
  INFO("frames after a setpoint " << late.count() << " us late");
  frames[0].clear();
  armsim::ArmResult over_slcan;
  {
    const std::string path = (dir / "serial.sock").string();
    std::filesystem::remove(path);
    SlcanServer server(path, m.model(), lc, late);
    {
      const std::unique_ptr<armsim::Transport> bus = armsim::open_slcan(path);
      ac.on_frame = record(0);
      over_slcan = armsim::run_arm(*bus, m.model(), m.names(), tc, ac);
    }  // closing the socket ends the server
    CHECK(server.decode_errors == 0);
  }
  std::filesystem::remove_all(dir);
  CHECK(over_slcan.trial.success);
  CHECK(over_slcan.trial.actions == direct.trial.actions);
  CHECK(over_slcan.missing_setpoints == 0);
  // The arm acts on a status at the setpoint after it, so the end, read from the status, comes on
  // the same cycle over any transport.
  CHECK(over_slcan.cycles == direct.cycles);
  CHECK(over_slcan.trial.duration == direct.trial.duration);
  const std::string setpoint = "1:" + std::to_string(can::part_spec({}, can::Part::SetpointFd).id);
  // Sent frames from the Start command on: before it, how many cycles the arm sends until the
  // first status comes back depends on the machine's load.
  const std::string command = "0:" + std::to_string(can::part_spec({}, can::Part::Command).id);
  std::vector<std::string> split[2][2];  // [run][sent, received setpoints]
  for (int run = 0; run < 2; ++run)
    for (const std::string& f : frames[run]) {
      if (f.rfind(command + ":", 0) == 0 || !split[run][0].empty()) {
        if (f[0] == '0') split[run][0].push_back(f);
      }
      if (f.rfind(setpoint + ":", 0) == 0) split[run][1].push_back(f);
    }
  for (int way = 0; way < 2; ++way) {
    const std::vector<std::string>& a = split[0][way];
    const std::vector<std::string>& b = split[1][way];
    std::size_t first = 0;
    while (first < a.size() && first < b.size() && a[first] == b[first]) ++first;
    INFO("direction " << way << ": first difference at " << first << " of " << a.size() << " and "
                      << b.size());
    CHECK(a.size() == b.size());
    CHECK(first == a.size());
    CHECK(a.size() > 1000);
  }
}
