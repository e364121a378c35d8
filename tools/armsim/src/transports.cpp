// The transports of a separate controller: SocketCAN (targets/linux's btdmp_socketcan) and SLCAN
// lines over a Unix stream socket (QEMU's serial chardev). Both wait with poll(), never spin.
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <deque>

#include "btdmp/armsim/transport.hpp"
#include "btdmp/rt/slcan.hpp"
#include "btdmp/socketcan/socketcan.hpp"

namespace btdmp::armsim {
namespace can = rt::can;
namespace {

using Clock = std::chrono::steady_clock;

int remaining_ms(Clock::time_point deadline) {
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
  return ms > 0 ? static_cast<int>(ms) : 0;
}

// Waits for POLLIN on fd; false on timeout. EINTR retries with the time left.
bool wait_readable(int fd, Clock::time_point deadline) {
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    const int n = ::poll(&p, 1, remaining_ms(deadline));
    if (n > 0) return true;
    if (n == 0) return false;
    if (errno != EINTR) throw TransportError(std::string("poll: ") + std::strerror(errno));
  }
}

class SocketCan : public Transport {
 public:
  SocketCan(const std::string& iface, const can::Link& link) {
    socketcan::Options o;
    o.interface = iface;
    o.fd = link.bus == can::Bus::Fd;  // a classic interface (kvaser_pci) refuses CAN_RAW_FD_FRAMES
    o.filters = socketcan::receive_filters(link, can::Role::Arm);
    o.error_frames = false;
    const socketcan::Result r = socket_.open(o);
    if (!r.ok()) throw TransportError(r.message);
  }
  void send(const can::Frame& frame) override {
    // A full tx queue (ENOBUFS) is retried briefly: lockstep pacing sends a handful per cycle.
    for (int attempt = 0;; ++attempt) {
      const socketcan::Result r = socket_.send(frame);
      if (r.ok()) return;
      if ((r.status != socketcan::Status::NoBuffer && r.status != socketcan::Status::WouldBlock) ||
          attempt == 1000)
        throw TransportError(r.message);
      ::usleep(100);
    }
  }
  bool receive(can::Frame& frame, int timeout_ms) override {
    const Clock::time_point deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
    for (;;) {
      socketcan::Received got;
      const socketcan::Result r = socket_.receive(got);
      if (r.ok() && got.kind == socketcan::Received::Kind::Frame) {
        frame = got.frame;
        return true;
      }
      if (!r.ok() && r.status != socketcan::Status::WouldBlock) throw TransportError(r.message);
      if (r.ok()) continue;  // an error frame or a frame the conversion skipped
      if (!wait_readable(socket_.fd(), deadline)) return false;
    }
  }
  std::string name() const override { return socket_.options().interface; }

 private:
  socketcan::Socket socket_;
};

class Slcan : public Transport {
 public:
  explicit Slcan(const std::string& path) : path_(path) {
    fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw TransportError(std::string("socket: ") + std::strerror(errno));
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    if (path.size() >= sizeof addr.sun_path) throw TransportError("socket path too long: " + path);
    std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
    if (::connect(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
      const int e = errno;
      ::close(fd_);
      throw TransportError(path + ": connect: " + std::strerror(e));
    }
  }
  ~Slcan() override { ::close(fd_); }
  void send(const can::Frame& frame) override {
    char line[rt::slcan::kMaxLine];
    const std::size_t n = rt::slcan::encode(frame, line, sizeof line);
    if (n == 0) throw TransportError("a frame SLCAN cannot carry");
    std::size_t done = 0;
    while (done < n) {
      const ssize_t w = ::send(fd_, line + done, n - done, MSG_NOSIGNAL);  // EPIPE, not SIGPIPE
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) throw TransportError(path_ + ": write: " + std::strerror(errno));
      done += static_cast<std::size_t>(w);
    }
  }
  bool receive(can::Frame& frame, int timeout_ms) override {
    const Clock::time_point deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
    for (;;) {
      while (pos_ < len_) {
        if (rt::slcan::feed(decoder_, buffer_[pos_++], frame) == rt::slcan::Result::Frame)
          return true;
      }
      if (!wait_readable(fd_, deadline)) return false;
      const ssize_t n = ::read(fd_, buffer_, sizeof buffer_);
      if (n < 0 && errno == EINTR) continue;
      if (n == 0) throw TransportError(path_ + ": connection closed");
      if (n < 0) throw TransportError(path_ + ": read: " + std::strerror(errno));
      pos_ = 0;
      len_ = static_cast<std::size_t>(n);
    }
  }
  std::string name() const override { return "slcan0"; }

 private:
  std::string path_;
  int fd_ = -1;
  rt::slcan::Decoder decoder_{};
  char buffer_[4096];
  std::size_t pos_ = 0, len_ = 0;
};

}  // namespace

std::unique_ptr<Transport> open_socketcan(const std::string& iface, const can::Link& link) {
  return std::make_unique<SocketCan>(iface, link);
}

std::unique_ptr<Transport> open_slcan(const std::string& path) {
  return std::make_unique<Slcan>(path);
}

}  // namespace btdmp::armsim
