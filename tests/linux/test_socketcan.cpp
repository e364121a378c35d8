// btdmp::socketcan without AF_CAN: the frame conversions, error-frame decoding (error frames built
// by hand from linux/can/error.h) and the kernel filters built from the protocol's receive set.
#include <linux/can/error.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cerrno>
#include <cstring>

#include "btdmp/socketcan/socketcan.hpp"

namespace can = btdmp::rt::can;
namespace sc = btdmp::socketcan;

namespace {

can::Frame make_frame(std::uint32_t id, std::uint8_t len, std::uint8_t flags) {
  can::Frame f{};
  f.id = id;
  f.len = len;
  f.flags = flags;
  for (std::uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(0xA0 + i);
  return f;
}

can_frame error_frame(std::uint32_t classes) {
  can_frame f{};
  f.can_id = CAN_ERR_FLAG | classes;
  f.len = CAN_ERR_DLC;
  return f;
}

}  // namespace

TEST_CASE("a classic frame becomes a can_frame of CAN_MTU bytes and back", "[socketcan]") {
  const can::Frame in = make_frame(0x341, 8, 0);
  sc::KernelFrame k{};
  const char* why = nullptr;
  REQUIRE(sc::to_kernel(in, k, &why));
  CHECK(k.size == 16);  // sizeof(struct can_frame): id 4, len 1, pad 3, data 8
  CHECK(k.frame.can_id == 0x341u);
  CHECK(k.frame.len == 8);
  CHECK(k.frame.flags == 0);
  CHECK(k.frame.data[0] == 0xA0);
  CHECK(k.frame.data[7] == 0xA7);

  // The layout write() sends: a can_frame overlays the first 16 bytes of the canfd_frame.
  can_frame classic{};
  std::memcpy(&classic, &k.frame, k.size);
  CHECK(classic.can_id == 0x341u);
  CHECK(classic.len == 8);
  CHECK(classic.data[3] == 0xA3);

  can::Frame back{};
  REQUIRE(sc::from_kernel(k.frame, k.size, back, &why));
  CHECK(back.id == in.id);
  CHECK(back.len == in.len);
  CHECK(back.flags == 0);
  CHECK(std::equal(back.data, back.data + 8, in.data));
}

TEST_CASE("an FD frame keeps its length and BRS; FD without BRS stays without", "[socketcan]") {
  const can::Frame in = make_frame(0x1C1, 32, can::kFlagFd | can::kFlagBrs);
  sc::KernelFrame k{};
  const char* why = nullptr;
  REQUIRE(sc::to_kernel(in, k, &why));
  CHECK(k.size == 72);  // sizeof(struct canfd_frame)
  CHECK(k.frame.len == 32);
  CHECK(k.frame.flags == CANFD_BRS);
  can::Frame back{};
  REQUIRE(sc::from_kernel(k.frame, k.size, back, &why));
  CHECK(back.flags == (can::kFlagFd | can::kFlagBrs));
  CHECK(back.len == 32);
  CHECK(std::equal(back.data, back.data + 32, in.data));

  const can::Frame plain = make_frame(0x301, 20, can::kFlagFd);
  REQUIRE(sc::to_kernel(plain, k, &why));
  CHECK(k.frame.flags == 0);
  REQUIRE(sc::from_kernel(k.frame, k.size, back, &why));
  CHECK(back.flags == can::kFlagFd);

  // The kernel marks received FD frames with CANFD_FDF (and ESI from the sender): not ours.
  k.frame.flags = CANFD_FDF | CANFD_ESI | CANFD_BRS;
  REQUIRE(sc::from_kernel(k.frame, k.size, back, &why));
  CHECK(back.flags == (can::kFlagFd | can::kFlagBrs));
}

TEST_CASE("lengths and ids the format cannot carry are refused with a reason", "[socketcan]") {
  sc::KernelFrame k{};
  const char* why = nullptr;
  CHECK_FALSE(sc::to_kernel(make_frame(0x100, 9, 0), k, &why));
  CHECK(std::string(why).find("classic") != std::string::npos);
  for (std::uint8_t len : {9, 10, 11, 13, 33, 63}) {
    why = nullptr;
    CHECK_FALSE(sc::to_kernel(make_frame(0x100, len, can::kFlagFd), k, &why));
    CHECK(why != nullptr);
  }
  for (std::uint8_t len : {0, 1, 8, 12, 16, 20, 24, 32, 48, 64})
    CHECK(sc::to_kernel(make_frame(0x100, len, can::kFlagFd), k, &why));
  CHECK_FALSE(sc::to_kernel(make_frame(0x800, 1, 0), k, &why));  // 12 bits: not a standard id
  CHECK(sc::to_kernel(make_frame(0x1ABCDEF, 1, can::kFlagExtended), k, &why));
  CHECK(k.frame.can_id == (0x1ABCDEFu | CAN_EFF_FLAG));
}

TEST_CASE("reads that are not protocol frames are refused", "[socketcan]") {
  canfd_frame f{};
  can::Frame out{};
  const char* why = nullptr;
  f.can_id = 0x080 | CAN_RTR_FLAG;
  CHECK_FALSE(sc::from_kernel(f, CAN_MTU, out, &why));
  CHECK(std::string(why) == "remote frame");
  f.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  CHECK_FALSE(sc::from_kernel(f, CAN_MTU, out, &why));
  CHECK(std::string(why) == "error frame");
  f.can_id = 0x080;
  CHECK_FALSE(sc::from_kernel(f, 12, out, &why));  // a short read
  f.len = 9;
  CHECK_FALSE(sc::from_kernel(f, CAN_MTU, out, &why));
  f.can_id = 0x1234567 | CAN_EFF_FLAG;
  f.len = 1;
  REQUIRE(sc::from_kernel(f, CAN_MTU, out, &why));
  CHECK(out.id == 0x1234567u);
  CHECK(out.flags == can::kFlagExtended);
}

TEST_CASE("error frames decode into the node events the controller acts on", "[socketcan]") {
  can::NodeEvent events[sc::kMaxErrorEvents];

  SECTION("bus-off") {
    const sc::ErrorInfo e = sc::decode_error(error_frame(CAN_ERR_BUSOFF));
    CHECK(e.bus_off);
    REQUIRE(sc::to_events(e, events) == 1);
    CHECK(events[0] == can::NodeEvent::BusOff);
  }
  SECTION("error passive on rx or tx, with the error counters") {
    for (std::uint8_t bits : {CAN_ERR_CRTL_RX_PASSIVE, CAN_ERR_CRTL_TX_PASSIVE}) {
      can_frame f = error_frame(CAN_ERR_CRTL | CAN_ERR_CNT);
      f.data[1] = bits;
      f.data[6] = 130;
      f.data[7] = 7;
      const sc::ErrorInfo e = sc::decode_error(f);
      CHECK(e.error_passive);
      CHECK_FALSE(e.bus_off);
      CHECK(e.has_counters);
      CHECK(e.tx_errors == 130);
      CHECK(e.rx_errors == 7);
      REQUIRE(sc::to_events(e, events) == 1);
      CHECK(events[0] == can::NodeEvent::ErrorPassive);
    }
  }
  SECTION("a warning alone is no event") {
    can_frame f = error_frame(CAN_ERR_CRTL);
    f.data[1] = CAN_ERR_CRTL_TX_WARNING;
    const sc::ErrorInfo e = sc::decode_error(f);
    CHECK(e.warning);
    CHECK(sc::to_events(e, events) == 0);
  }
  SECTION("back to error active, and restarted after bus-off") {
    can_frame f = error_frame(CAN_ERR_CRTL);
    f.data[1] = CAN_ERR_CRTL_ACTIVE;
    REQUIRE(sc::to_events(sc::decode_error(f), events) == 1);
    CHECK(events[0] == can::NodeEvent::ErrorActive);
    const sc::ErrorInfo r = sc::decode_error(error_frame(CAN_ERR_RESTARTED));
    CHECK(r.restarted);
    REQUIRE(sc::to_events(r, events) == 1);
    CHECK(events[0] == can::NodeEvent::ErrorActive);
  }
  SECTION("controller overflows and tx timeout are losses") {
    can_frame f = error_frame(CAN_ERR_CRTL | CAN_ERR_TX_TIMEOUT);
    f.data[1] = CAN_ERR_CRTL_RX_OVERFLOW;
    const sc::ErrorInfo e = sc::decode_error(f);
    CHECK(e.rx_overflow);
    CHECK(e.tx_timeout);
    REQUIRE(sc::to_events(e, events) == 2);
    CHECK(events[0] == can::NodeEvent::RxOverflow);
    CHECK(events[1] == can::NodeEvent::TxOverflow);
  }
  SECTION("bus-off then restarted in one frame ends error active") {
    REQUIRE(sc::to_events(sc::decode_error(error_frame(CAN_ERR_BUSOFF | CAN_ERR_RESTARTED)),
                          events) == 2);
    CHECK(events[0] == can::NodeEvent::BusOff);
    CHECK(events[1] == can::NodeEvent::ErrorActive);
  }
  SECTION("controller bits are read only with the CRTL class") {
    can_frame f = error_frame(CAN_ERR_PROT);
    f.data[1] = CAN_ERR_CRTL_RX_PASSIVE;  // data[1] is not the controller byte here
    CHECK(sc::to_events(sc::decode_error(f), events) == 0);
  }
  SECTION("the subscribed classes are the ones decoded, bus errors excluded") {
    CHECK((sc::kErrorMask & CAN_ERR_BUSERROR) == 0);
    CHECK((sc::kErrorMask & CAN_ERR_BUSOFF) != 0);
    CHECK((sc::kErrorMask & CAN_ERR_CRTL) != 0);
    CHECK((sc::kErrorMask & CAN_ERR_RESTARTED) != 0);
    CHECK((sc::kErrorMask & CAN_ERR_TX_TIMEOUT) != 0);
  }
}

TEST_CASE("the filters pass exactly the ids the controller's receive set holds", "[socketcan]") {
  for (const can::Bus bus : {can::Bus::Fd, can::Bus::Classic}) {
    const can::Link link{bus, 1, 2};
    const std::vector<sc::Filter> filters = sc::receive_filters(link, can::Role::Controller);
    const auto passes = [&](std::uint32_t can_id) {
      return std::any_of(filters.begin(), filters.end(),
                         [&](const sc::Filter& f) { return (can_id & f.mask) == (f.id & f.mask); });
    };
    can::Receiver rx{};
    REQUIRE(can::receiver_init(rx, link, can::Role::Controller, 3) == can::CodecError::Ok);
    // Every id 0..0x7FF: passes iff the receiver has a stream for it; never as RTR or extended.
    for (std::uint32_t id = 0; id <= CAN_SFF_MASK; ++id) {
      bool wanted = false;
      for (std::uint8_t i = 0; i < rx.stream_count; ++i) wanted |= rx.streams[i].spec.id == id;
      INFO("id " << id);
      CHECK(passes(id) == wanted);
      CHECK_FALSE(passes(id | CAN_RTR_FLAG));
      CHECK_FALSE(passes(id | CAN_EFF_FLAG));
    }
    // Spot checks by hand from docs/can.md: SYNC 0x080, command 0x181, arm heartbeat 0x702 and
    // EMCY 0x082 in, our own setpoint (0x1C1 / 0x201) and status 0x441 out.
    CHECK(passes(0x080));
    CHECK(passes(0x181));
    CHECK(passes(0x702));
    CHECK(passes(0x082));
    CHECK(passes(bus == can::Bus::Fd ? 0x302 : 0x342));
    CHECK_FALSE(passes(0x1C1));
    CHECK_FALSE(passes(0x201));
    CHECK_FALSE(passes(0x441));
    CHECK_FALSE(passes(0x701));
  }
}

TEST_CASE("errno values map to the statuses the controller branches on", "[socketcan]") {
  CHECK(sc::classify_errno(0) == sc::Status::Ok);
  CHECK(sc::classify_errno(EAGAIN) == sc::Status::WouldBlock);
  CHECK(sc::classify_errno(ENOBUFS) == sc::Status::NoBuffer);
  CHECK(sc::classify_errno(ENETDOWN) == sc::Status::Down);
  CHECK(sc::classify_errno(ENODEV) == sc::Status::Down);
  CHECK(sc::classify_errno(EINVAL) == sc::Status::Error);
}

TEST_CASE("opening fails with one message naming the interface", "[socketcan]") {
  // Without AF_CAN (this host) socket() fails; with it, the interface does not exist. Either way
  // the message names the interface and the errno text, and nothing is left open.
  sc::Socket s;
  const sc::Result r = s.open({"nosuchcan7", true, {}, true});
  CHECK_FALSE(r.ok());
  CHECK(r.message.rfind("nosuchcan7: ", 0) == 0);
  CHECK(r.message.find(std::strerror(r.error)) != std::string::npos);
  CHECK_FALSE(s.is_open());
  sc::Received got{};
  CHECK(s.receive(got).status == sc::Status::Error);
  CHECK(s.send(make_frame(0x80, 1, 0)).status == sc::Status::Error);
}
