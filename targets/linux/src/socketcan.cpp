// SocketCAN CAN_RAW: docs/can.md, "The Linux controller", says how the controller uses it.
#include "btdmp/socketcan/socketcan.hpp"

#include <fcntl.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <utility>

namespace btdmp::socketcan {
namespace {

namespace can = rt::can;

bool valid_fd_length(std::uint8_t len) {
  if (len <= 8) return true;
  switch (len) {
    case 12:
    case 16:
    case 20:
    case 24:
    case 32:
    case 48:
    case 64:
      return true;
    default:
      return false;
  }
}

int set_option(int fd, int level, int name, const void* value, socklen_t size) {
  return setsockopt(fd, level, name, value, size) == 0 ? 0 : errno;
}

}  // namespace

const char* to_string(Status status) {
  switch (status) {
    case Status::Ok:
      return "ok";
    case Status::WouldBlock:
      return "would block";
    case Status::NoBuffer:
      return "no buffer space (tx queue full)";
    case Status::Down:
      return "interface down";
    case Status::Error:
      return "error";
  }
  return "unknown status";
}

Status classify_errno(int error) {
  switch (error) {
    case 0:
      return Status::Ok;
    case EAGAIN:
      return Status::WouldBlock;
    case ENOBUFS:
      return Status::NoBuffer;
    case ENETDOWN:
    case ENODEV:
    case ENXIO:
      return Status::Down;
    default:
      return Status::Error;
  }
}

std::vector<Filter> receive_filters(const can::Link& link, can::Role role) {
  can::Receiver rx{};
  std::vector<Filter> filters;
  if (can::receiver_init(rx, link, role, 1) != can::CodecError::Ok) return filters;
  // The mask includes the EFF and RTR flags, so only standard-id data frames match.
  for (std::uint8_t i = 0; i < rx.stream_count; ++i)
    filters.push_back({rx.streams[i].spec.id, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG});
  return filters;
}

bool to_kernel(const can::Frame& in, KernelFrame& out, const char** why) {
  out = KernelFrame{};
  const bool fd = (in.flags & can::kFlagFd) != 0;
  const bool extended = (in.flags & can::kFlagExtended) != 0;
  if (extended ? in.id > CAN_EFF_MASK : in.id > CAN_SFF_MASK) {
    *why = "identifier out of range";
    return false;
  }
  if (fd ? !valid_fd_length(in.len) : in.len > CAN_MAX_DLEN) {
    *why = fd ? "length not a CAN FD length" : "length above 8 on a classic frame";
    return false;
  }
  out.frame.can_id = in.id | (extended ? CAN_EFF_FLAG : 0);
  out.frame.len = in.len;
  if (fd && (in.flags & can::kFlagBrs)) out.frame.flags = CANFD_BRS;
  std::memcpy(out.frame.data, in.data, in.len);
  out.size = fd ? CANFD_MTU : CAN_MTU;
  return true;
}

bool from_kernel(const canfd_frame& in, std::size_t size, can::Frame& out, const char** why) {
  out = can::Frame{};
  if (size != CAN_MTU && size != CANFD_MTU) {
    *why = "read size is neither CAN_MTU nor CANFD_MTU";
    return false;
  }
  if (in.can_id & CAN_ERR_FLAG) {
    *why = "error frame";
    return false;
  }
  if (in.can_id & CAN_RTR_FLAG) {
    *why = "remote frame";
    return false;
  }
  const bool fd = size == CANFD_MTU;
  if (fd ? in.len > CANFD_MAX_DLEN : in.len > CAN_MAX_DLEN) {
    *why = "length above the format's maximum";
    return false;
  }
  const bool extended = (in.can_id & CAN_EFF_FLAG) != 0;
  out.id = in.can_id & (extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  out.len = in.len;
  out.flags = static_cast<std::uint8_t>((fd ? can::kFlagFd : 0) |
                                        (fd && (in.flags & CANFD_BRS) ? can::kFlagBrs : 0) |
                                        (extended ? can::kFlagExtended : 0));
  std::memcpy(out.data, in.data, in.len);
  return true;
}

ErrorInfo decode_error(const can_frame& f) {
  ErrorInfo e;
  const std::uint32_t cls = f.can_id & CAN_ERR_MASK;
  e.tx_timeout = (cls & CAN_ERR_TX_TIMEOUT) != 0;
  e.bus_off = (cls & CAN_ERR_BUSOFF) != 0;
  e.restarted = (cls & CAN_ERR_RESTARTED) != 0;
  if (cls & CAN_ERR_CRTL) {
    const std::uint8_t c = f.data[1];
    e.error_passive = (c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0;
    e.warning = (c & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0;
    e.error_active = (c & CAN_ERR_CRTL_ACTIVE) != 0;
    e.rx_overflow = (c & CAN_ERR_CRTL_RX_OVERFLOW) != 0;
    e.tx_overflow = (c & CAN_ERR_CRTL_TX_OVERFLOW) != 0;
  }
  if (cls & CAN_ERR_CNT) {
    e.has_counters = true;
    e.tx_errors = f.data[6];
    e.rx_errors = f.data[7];
  }
  return e;
}

std::size_t to_events(const ErrorInfo& e, can::NodeEvent (&out)[kMaxErrorEvents]) {
  std::size_t n = 0;
  // Losses first, then the state: a frame that says "restarted" after "bus-off" ends active.
  if (e.rx_overflow) out[n++] = can::NodeEvent::RxOverflow;
  if (e.tx_overflow || e.tx_timeout) out[n++] = can::NodeEvent::TxOverflow;
  if (e.bus_off) out[n++] = can::NodeEvent::BusOff;
  if (e.error_passive) out[n++] = can::NodeEvent::ErrorPassive;
  if (e.error_active || e.restarted) out[n++] = can::NodeEvent::ErrorActive;
  return n;
}

Socket::~Socket() {
  close();
}

Socket::Socket(Socket&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      options_(std::move(other.options_)),
      drops_(other.drops_) {}

Socket& Socket::operator=(Socket&& other) noexcept {
  if (this != &other) {
    close();
    fd_ = std::exchange(other.fd_, -1);
    options_ = std::move(other.options_);
    drops_ = other.drops_;
  }
  return *this;
}

void Socket::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

Result Socket::fail(const char* what, int error) const {
  Result r;
  r.status = classify_errno(error);
  if (r.status == Status::Ok || r.status == Status::WouldBlock) r.status = Status::Error;
  r.error = error;
  r.message = options_.interface + ": " + what + ": " + std::strerror(error);
  return r;
}

namespace {

// Interface index, MTU and flags through the socket (SIOCGIF*); 0 or an errno.
int query_interface(int fd, const std::string& name, int& index, int& mtu, bool& up) {
  ifreq req{};
  if (name.empty() || name.size() >= sizeof req.ifr_name) return ENODEV;
  std::memcpy(req.ifr_name, name.c_str(), name.size() + 1);
  if (ioctl(fd, SIOCGIFINDEX, &req) != 0) return errno;
  index = req.ifr_ifindex;
  if (ioctl(fd, SIOCGIFMTU, &req) != 0) return errno;
  mtu = req.ifr_mtu;
  if (ioctl(fd, SIOCGIFFLAGS, &req) != 0) return errno;
  up = (req.ifr_flags & IFF_UP) != 0;
  return 0;
}

}  // namespace

Result Socket::open(const Options& options) {
  close();
  options_ = options;
  drops_ = 0;
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0)
    return fail("socket(PF_CAN, SOCK_RAW, CAN_RAW) (no SocketCAN in this kernel?)", errno);
  int index = 0, mtu = 0;
  bool up = false;
  if (const int e = query_interface(fd_, options.interface, index, mtu, up); e != 0) {
    Result r = fail("no such CAN interface", e);
    close();
    return r;
  }
  if (options.fd && mtu != static_cast<int>(CANFD_MTU)) {
    Result r = fail("open", EPROTONOSUPPORT);
    r.message = options.interface + ": CAN FD asked for, but the interface's MTU is " +
                std::to_string(mtu) +
                " (classic CAN only): use the classic bus, or enable FD on the interface "
                "(`ip link set " +
                options.interface + " mtu 72`, or `type can ... fd on`)";
    r.status = Status::Error;
    close();
    return r;
  }
  const int one = 1;
  if (options.fd) {
    if (const int e = set_option(fd_, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &one, sizeof one); e != 0) {
      Result r = fail("setsockopt CAN_RAW_FD_FRAMES", e);
      close();
      return r;
    }
  }
  std::vector<can_filter> filters;
  for (const Filter& f : options.filters) filters.push_back({f.id, f.mask});
  if (!filters.empty()) {
    const auto size = static_cast<socklen_t>(filters.size() * sizeof(can_filter));
    if (const int e = set_option(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(), size); e != 0) {
      Result r = fail("setsockopt CAN_RAW_FILTER", e);
      close();
      return r;
    }
  }
  const can_err_mask_t mask = options.error_frames ? kErrorMask : 0;
  int e = set_option(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask);
  if (e == 0) e = set_option(fd_, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one);
  if (e != 0) {
    Result r = fail("setsockopt CAN_RAW_ERR_FILTER / SO_RXQ_OVFL", e);
    close();
    return r;
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = index;
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    Result r = fail("bind", errno);
    close();
    return r;
  }
  if (!up) {  // bound, but a down interface neither sends nor receives: the caller retries
    Result r = fail("interface is not up", ENETDOWN);
    close();
    return r;
  }
  return {};
}

Result Socket::reopen() {
  const Options options = options_;
  return open(options);
}

bool Socket::link_up() const {
  if (fd_ < 0) return false;
  int index = 0, mtu = 0;
  bool up = false;
  return query_interface(fd_, options_.interface, index, mtu, up) == 0 && up;
}

Result Socket::send(const can::Frame& frame) {
  if (fd_ < 0) return fail("send", EBADF);
  KernelFrame k{};
  const char* why = nullptr;
  if (!to_kernel(frame, k, &why)) {
    Result r = fail("send", EINVAL);
    char id[16];
    std::snprintf(id, sizeof id, "0x%03X", static_cast<unsigned>(frame.id));
    r.message = options_.interface + ": send: frame " + id + ": " + why;
    return r;
  }
  if (!options_.fd && k.size == CANFD_MTU) {
    Result r = fail("send", EINVAL);
    r.message = options_.interface + ": send: a CAN FD frame on a socket opened for classic CAN";
    return r;
  }
  const ssize_t n = ::write(fd_, &k.frame, k.size);
  if (n == static_cast<ssize_t>(k.size)) return {};
  const int error = n < 0 ? errno : EIO;
  Result r = fail("send", error);
  r.status = classify_errno(error);  // WouldBlock and NoBuffer as such: the caller drops the frame
  return r;
}

Result Socket::receive(Received& out) {
  out = Received{};
  if (fd_ < 0) return fail("receive", EBADF);
  canfd_frame frame{};
  iovec iov{&frame, sizeof frame};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(std::uint32_t))];
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  const ssize_t n = ::recvmsg(fd_, &msg, 0);
  if (n < 0) {
    const int error = errno;
    Result r = fail("receive", error);
    r.status = classify_errno(error);
    return r;
  }
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
      std::uint32_t total = 0;
      std::memcpy(&total, CMSG_DATA(c), sizeof total);
      out.dropped = total - drops_;  // the kernel's counter wraps; so does the difference
      drops_ = total;
    }
  }
  const auto size = static_cast<std::size_t>(n);
  if (size == CAN_MTU && (frame.can_id & CAN_ERR_FLAG)) {
    can_frame classic{};
    std::memcpy(&classic, &frame, CAN_MTU);
    out.error = decode_error(classic);
    out.kind = Received::Kind::Error;
    return {};
  }
  const char* why = nullptr;
  if (!from_kernel(frame, size, out.frame, &why)) {
    out.kind = Received::Kind::Nothing;  // a remote frame or a short read: not the protocol's
    return {};
  }
  out.kind = Received::Kind::Frame;
  return {};
}

}  // namespace btdmp::socketcan
