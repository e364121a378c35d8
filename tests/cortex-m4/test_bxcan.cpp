// The bxCAN driver (targets/cortex-m4/src/bxcan.hpp) against a register block that behaves as
// RM0390 says (bxcan_sim.hpp): what it programs, which frames it lets in, mailbox priority,
// FIFO overrun and bus-off recovery. Expected values come from the reference manual's register
// layouts and the protocol's id table, not from the driver.
#include <set>

#include <catch2/catch.hpp>

#include "bxcan_sim.hpp"

using namespace btdmp::fw;
using btdmp::rt::can::Frame;
using btdmp::rt::can::Link;

namespace {

constexpr Link kLink{btdmp::rt::can::Bus::Classic, 1, 2};

Frame frame(std::uint32_t id, std::uint8_t len = 1) {
  Frame f{};
  f.id = id;
  f.len = len;
  for (int i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(id + i);
  return f;
}

}  // namespace

TEST_CASE("bxcan: init programs 1 Mbit/s at 42 MHz, ABOM, id priority, and leaves init mode") {
  sim::BxCanSim io;
  REQUIRE(bxcan::init(io, kLink));
  // BRP 3, BS1 11, BS2 2, SJW 1 -> BTR fields minus one: 0x001A0002 (RM0390 30.9.5 CAN_BTR).
  CHECK(io.reg(bxcan::BTR) == 0x001A0002u);
  CHECK((io.reg(bxcan::MCR) & bxcan::kMcrAbom) != 0);
  CHECK((io.reg(bxcan::MCR) & bxcan::kMcrTxfp) == 0);
  CHECK_FALSE(io.in_init());
  CHECK((io.reg(bxcan::FMR) & bxcan::kFmrFinit) == 0);
}

TEST_CASE("bxcan: init refuses a CAN FD link (bxCAN is classic only)") {
  sim::BxCanSim io;
  CHECK_FALSE(bxcan::init(io, Link{btdmp::rt::can::Bus::Fd, 1, 2}));
}

TEST_CASE("bxcan: the filters pass exactly the controller's receive set, over all 2048 ids") {
  sim::BxCanSim io;
  REQUIRE(bxcan::init(io, kLink));
  // docs/can.md, Identifiers, with controller 1 and arm 2: SYNC 0x080, command 0x180 + 1,
  // feedback 0x340 + 2 and 0x380 + 2, features 0x400 + 2, arm heartbeat 0x702, arm EMCY 0x082.
  const std::set<std::uint32_t> want = {0x080, 0x181, 0x342, 0x382, 0x402, 0x702, 0x082};
  const std::set<std::uint32_t> fifo0 = {0x080, 0x181};
  for (std::uint32_t id = 0; id < 0x800; ++id) {
    const int fifo = io.deliver(frame(id));
    INFO("id " << id);
    if (!want.count(id)) {
      CHECK(fifo == -1);
      continue;
    }
    CHECK(fifo == (fifo0.count(id) ? 0 : 1));
    Frame got{};
    bxcan::Counters c;
    REQUIRE(bxcan::receive(io, got, c));
    CHECK(got.id == id);
    CHECK(got.len == 1);
    CHECK(got.data[0] == static_cast<std::uint8_t>(id));
  }
}

TEST_CASE("bxcan: the simulated block's mask mode passes the ids the mask selects") {
  // Mask mode (RM0390 30.7.4), set up by hand: id 0x300-0x30F (mask on the top 7 of 11 bits).
  sim::BxCanSim io;
  io.write(bxcan::FMR, bxcan::kFmrFinit);
  io.write(bxcan::FS1R, 1);
  io.write(bxcan::FM1R, 0);
  io.write(bxcan::F0R1, 0x300u << 21);
  io.write(static_cast<bxcan::Reg>(bxcan::F0R1 + 4), 0x7F0u << 21);
  io.write(bxcan::FA1R, 1);
  io.write(bxcan::FMR, 0);
  io.write(bxcan::MCR, 0);
  int passed = 0;
  for (std::uint32_t id = 0; id < 0x800; ++id) {
    const bool in = io.deliver(frame(id)) == 0;
    CHECK(in == (id >= 0x300 && id <= 0x30F));
    if (in) {
      io.write(bxcan::RF0R, bxcan::kRfRfom);
      ++passed;
    }
  }
  CHECK(passed == 16);
}

TEST_CASE("bxcan: three mailboxes, a fourth frame refused, the lowest id sent first") {
  sim::BxCanSim io;
  REQUIRE(bxcan::init(io, kLink));
  CHECK(bxcan::send(io, frame(0x441, 8)));
  CHECK(bxcan::send(io, frame(0x201, 8)));
  CHECK(bxcan::send(io, frame(0x181, 8)));  // the e-stop-capable command id
  CHECK_FALSE(bxcan::send(io, frame(0x080)));
  const std::uint32_t order[] = {0x181, 0x201, 0x441};
  for (std::uint32_t id : order) {
    const auto f = io.transmit();
    REQUIRE(f);
    CHECK(f->id == id);
    CHECK(f->len == 8);
    for (int i = 0; i < 8; ++i) CHECK(f->data[i] == static_cast<std::uint8_t>(id + i));
  }
  CHECK_FALSE(io.transmit());
  CHECK(bxcan::send(io, frame(0x080)));  // mailboxes free again
  Frame fd = frame(0x1C1, 8);
  fd.flags = btdmp::rt::can::kFlagFd;
  CHECK_FALSE(bxcan::send(io, fd));
}

TEST_CASE("bxcan: a full FIFO overruns (FOVR), the driver counts it and drains three frames") {
  sim::BxCanSim io;
  REQUIRE(bxcan::init(io, kLink));
  // Four frames to FIFO 1 before the driver reads: RFLM = 0, so the fourth overwrites the third.
  io.deliver(frame(0x342));
  io.deliver(frame(0x382));
  io.deliver(frame(0x402));
  CHECK((io.read(bxcan::RF1R) & bxcan::kRfFull) != 0);
  io.deliver(frame(0x702));
  bxcan::Counters c;
  Frame f{};
  const std::uint32_t want[] = {0x342, 0x382, 0x702};
  for (std::uint32_t id : want) {
    REQUIRE(bxcan::receive(io, f, c));
    CHECK(f.id == id);
  }
  CHECK_FALSE(bxcan::receive(io, f, c));
  CHECK(c.fifo_overruns == 1);
  CHECK((io.read(bxcan::RF1R) & bxcan::kRfFovr) == 0);  // cleared by the driver
}

TEST_CASE(
    "bxcan: error-passive above 127, bus-off above 255, automatic recovery after 128 x 11 bits") {
  sim::BxCanSim io;
  REQUIRE(bxcan::init(io, kLink));
  for (int i = 0; i < 16; ++i) io.transmit_error();  // TEC 128
  bxcan::Status s = bxcan::status(io);
  CHECK(s.tec == 128);
  CHECK(s.error_passive);
  CHECK_FALSE(s.bus_off);
  for (int i = 0; i < 16; ++i) io.transmit_error();  // TEC 256
  s = bxcan::status(io);
  CHECK(s.bus_off);
  CHECK(bxcan::send(io, frame(0x441)));
  CHECK_FALSE(io.transmit());  // nothing leaves while bus-off
  io.recessive_sequences(127);
  CHECK(bxcan::status(io).bus_off);
  io.recessive_sequences(1);
  s = bxcan::status(io);
  CHECK_FALSE(s.bus_off);
  CHECK(s.tec == 0);
  CHECK_FALSE(s.error_passive);
  const auto f = io.transmit();  // the queued frame goes out after recovery
  REQUIRE(f);
  CHECK(f->id == 0x441);
}

TEST_CASE("bxcan: receive errors count in REC and make the node error-passive") {
  sim::BxCanSim io;
  REQUIRE(bxcan::init(io, kLink));
  for (int i = 0; i < 128; ++i) io.receive_error();
  const bxcan::Status s = bxcan::status(io);
  CHECK(s.rec == 128);
  CHECK(s.error_passive);
  CHECK_FALSE(s.bus_off);
}
