// armsim's SLCAN transport against a stand-in for QEMU's serial chardev: a Unix stream server
// whose far end is the loopback controller node, speaking SLCAN lines (rt/slcan.hpp). The trial
// must be the in-process loopback's, frame for frame.
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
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
  SlcanServer(const std::string& path, const rt::Model& model, const armsim::LoopbackConfig& lc)
      : loop_(model, lc) {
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
      while (loop_.receive(out, 0)) {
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
  armsim::ArmResult over_slcan;
  {
    const std::string path = (dir / "serial.sock").string();
    SlcanServer server(path, m.model(), lc);
    {
      const std::unique_ptr<armsim::Transport> bus = armsim::open_slcan(path);
      ac.on_frame = record(0);
      over_slcan = armsim::run_arm(*bus, m.model(), m.names(), tc, ac);
    }  // closing the socket ends the server
    CHECK(server.decode_errors == 0);
  }
  armsim::Loopback loop(m.model(), lc);
  ac.on_frame = record(1);
  const armsim::ArmResult direct = armsim::run_arm(loop, m.model(), m.names(), tc, ac);
  std::filesystem::remove_all(dir);
  CHECK(over_slcan.trial.success);
  CHECK(direct.trial.success);
  CHECK(over_slcan.trial.actions == direct.trial.actions);
  CHECK(over_slcan.missing_setpoints == 0);
  // The status frames that follow a setpoint can reach the arm a cycle later over a socket than
  // in-process, and the end rules read the status: the trial may end one cycle apart. Up to there
  // each direction carries the same frames in the same order.
  CHECK(std::abs(static_cast<long>(over_slcan.cycles) - static_cast<long>(direct.cycles)) <= 1);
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
    // The shorter run's last cycle (feedback, features, heartbeat, SYNC) and Stop may differ.
    const std::size_t n = std::min(a.size(), b.size()) - (way == 0 ? 5 : 0);
    std::size_t first = 0;
    while (first < n && a[first] == b[first]) ++first;
    INFO("direction " << way << ": first difference at " << first << " of " << n);
    CHECK(n + 20 >= std::max(a.size(), b.size()));
    CHECK(first == n);
  }
}
