// How the arm's frames reach the controller: SocketCAN, SLCAN over a Unix stream socket (QEMU's
// serial chardev), or an in-process loopback that runs the real controller node (loopback.hpp).
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include "btdmp/rt/can.hpp"

namespace btdmp::armsim {

// An I/O failure of a transport (cannot open, connection closed); what() names it.
class TransportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Transport {
 public:
  virtual ~Transport() = default;
  // Queues one frame for the bus; throws TransportError when the transport has failed.
  virtual void send(const rt::can::Frame& frame) = 0;
  // The next frame from the bus, waiting at most timeout_ms (0 = only what is there); false
  // when none came in time.
  virtual bool receive(rt::can::Frame& frame, int timeout_ms) = 0;
  // The interface name a candump log gives its frames.
  virtual std::string name() const = 0;
};

// A CAN_RAW socket on `iface` (vcan0, can0) with the arm's receive filters, CAN FD enabled on an
// FD link.
std::unique_ptr<Transport> open_socketcan(const std::string& iface, const rt::can::Link& link);
// SLCAN lines (rt/slcan.hpp) over a connected Unix stream socket at `path`.
std::unique_ptr<Transport> open_slcan(const std::string& path);

}  // namespace btdmp::armsim
