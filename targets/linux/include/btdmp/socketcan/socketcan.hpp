// SocketCAN for the Linux targets (docs/can.md, "The Linux controller"): a non-blocking CAN_RAW
// socket on one interface, CAN FD frames enabled, kernel id filters, error frames subscribed and
// the kernel's receive-drop counter read with every frame. Frames are the protocol's
// rt::can::Frame; error frames come back decoded as rt::can::NodeEvent. Errors are return values
// whose message names the interface and the errno text; nothing throws.
//
// The conversions (frame <-> struct canfd_frame, error-frame decoding, filters from the protocol's
// receive set) are plain functions so that they are tested on a host without AF_CAN.
#pragma once

#include <linux/can.h>
#include <linux/can/error.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "btdmp/rt/can.hpp"
#include "btdmp/rt/can_node.hpp"

namespace btdmp::socketcan {

// What an I/O call came to.
enum class Status : std::uint8_t {
  Ok,
  WouldBlock,  // EAGAIN: nothing to read / the socket's send buffer is full
  NoBuffer,    // ENOBUFS: the interface's tx queue is full; the frame was not sent
  Down,        // ENETDOWN / ENODEV / ENXIO: the interface is down or gone; reopen() later
  Error,       // anything else (message says what)
};

const char* to_string(Status status);

struct Result {
  Status status = Status::Ok;
  int error = 0;        // errno when status is not Ok
  std::string message;  // "can0: send: No buffer space available"; empty when Ok
  bool ok() const { return status == Status::Ok; }
};

// A kernel filter: a frame passes when (frame.can_id & mask) == (id & mask).
struct Filter {
  std::uint32_t id;
  std::uint32_t mask;
  bool operator==(const Filter&) const = default;
};

// One exact-match filter per frame id the role receives (rt::can::receiver_init's set), for
// standard-id data frames only: extended and remote frames never pass.
std::vector<Filter> receive_filters(const rt::can::Link& link, rt::can::Role role);

// The error classes subscribed with CAN_RAW_ERR_FILTER: tx timeout, controller problems (error
// passive / active, overflows), bus-off and restarted. Bus errors (which may flood) and the other
// classes are left out.
inline constexpr std::uint32_t kErrorMask =
    CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_BUSOFF | CAN_ERR_RESTARTED;

// ---------------------------------------------------------------------------------------------
// Conversions

// A protocol frame as the kernel takes it: a classic can_frame (CAN_MTU bytes) or a canfd_frame
// (CANFD_MTU). False, with `why` set, for a length the format cannot carry.
struct KernelFrame {
  canfd_frame frame;
  std::size_t size;  // CAN_MTU or CANFD_MTU: what write() sends
};
bool to_kernel(const rt::can::Frame& in, KernelFrame& out, const char** why);

// A frame read from the socket (`size` = what read() returned) as a protocol frame. False, with
// `why` set, for a remote frame, an error frame or a size that is neither MTU.
bool from_kernel(const canfd_frame& in, std::size_t size, rt::can::Frame& out, const char** why);

// An error frame (can_id & CAN_ERR_FLAG) decoded.
struct ErrorInfo {
  bool tx_timeout = false;
  bool bus_off = false;
  bool restarted = false;      // the controller left bus-off
  bool error_passive = false;  // rx or tx error counter reached 128
  bool error_active = false;   // back to error active
  bool warning = false;        // rx or tx error counter reached 96
  bool rx_overflow = false;    // the controller's receive buffer overflowed
  bool tx_overflow = false;
  std::uint8_t tx_errors = 0;  // CAN_ERR_CNT: the error counters, when the driver reports them
  std::uint8_t rx_errors = 0;
  bool has_counters = false;
};
ErrorInfo decode_error(const can_frame& frame);

// The node events an error frame means, in the order the node should see them; returns the
// count. A tx timeout is a frame that was not sent: TxOverflow. Restarted is ErrorActive.
inline constexpr std::size_t kMaxErrorEvents = 6;
std::size_t to_events(const ErrorInfo& info, rt::can::NodeEvent (&out)[kMaxErrorEvents]);

// ---------------------------------------------------------------------------------------------
// The socket

struct Options {
  std::string interface;        // e.g. "can0", "vcan0"
  bool fd = true;               // enable CAN FD frames (the interface must have MTU 72)
  std::vector<Filter> filters;  // empty: receive every frame
  bool error_frames = true;     // subscribe kErrorMask
};

// What receive() got: a frame, a decoded error frame, or nothing; plus the frames the kernel
// dropped for this socket since the previous receive() (SO_RXQ_OVFL), whatever kind it is.
struct Received {
  enum class Kind : std::uint8_t { Frame, Error, Nothing } kind = Kind::Nothing;
  rt::can::Frame frame{};
  ErrorInfo error{};
  std::uint32_t dropped = 0;
};

class Socket {
 public:
  Socket() = default;
  ~Socket();
  Socket(Socket&& other) noexcept;
  Socket& operator=(Socket&& other) noexcept;
  Socket(const Socket&) = delete;
  Socket& operator=(const Socket&) = delete;

  // Opens, configures and binds. Status::Down when the interface exists but is not up, or does
  // not exist (ENODEV), so that a caller can retry; Status::Error for the rest (no AF_CAN, an FD
  // request on a classic interface, a failed setsockopt).
  Result open(const Options& options);
  // Closes and opens again with the same options (after the interface went down and up).
  Result reopen();
  void close();
  bool is_open() const { return fd_ >= 0; }
  int fd() const { return fd_; }  // for poll(): POLLIN, and POLLERR when the interface goes down
  const Options& options() const { return options_; }

  // Non-blocking. A frame that the format cannot carry is Status::Error (nothing sent).
  Result send(const rt::can::Frame& frame);
  // Non-blocking: Kind::Nothing with Status::WouldBlock when no frame is queued; Status::Down
  // when the interface went down (ENETDOWN), then keep polling link_up() / reopen().
  Result receive(Received& out);
  // Whether the interface is up (SIOCGIFFLAGS IFF_UP); false also when it is gone.
  bool link_up() const;

 private:
  Result fail(const char* what, int error) const;
  int fd_ = -1;
  Options options_{};
  std::uint32_t drops_ = 0;  // the last SO_RXQ_OVFL value seen
};

// The status an errno means for send/receive (EAGAIN -> WouldBlock, ENOBUFS -> NoBuffer,
// ENETDOWN/ENODEV/ENXIO -> Down, else Error).
Status classify_errno(int error);

}  // namespace btdmp::socketcan
