// The bxCAN error counters reach the wire: ESR's TEC and REC (bxcan_sim.hpp, counted as the
// fault confinement rules say) through bxcan::port_status and report_port_status (the code the
// firmware runs) into the controller node's StatusBus frame, decoded as the arm decodes it.
// Expected counters come from the confinement rules (+8 per transmit error, +1 per receive
// error, -1 per success), not from the driver.
#include <vector>

#include <catch2/catch.hpp>

#include "../../targets/cortex-m4/src/port_status.hpp"
#include "bxcan_sim.hpp"
#include "reference_model.hpp"

using namespace btdmp;
using namespace btdmp::rt::can;

namespace {

constexpr Link kLink{Bus::Classic, 1, 2};

struct Rig {
  constinit static inline rt::Controller<test::kReferenceCapacity> ctl{};
  ControllerNode node{};
  sim::BxCanSim io;
  fw::bxcan::Counters counters;
  fw::PortStatus last{};
  Receiver arm_rx{};
  Assembler status_parts{};
  StatusMsg building{};
  std::vector<StatusMsg> statuses;
  std::uint8_t sync = 0;
  std::uint64_t now_us = 0;

  Rig() {
    rt::Config c;
    c.period_us = 2000;
    REQUIRE(ctl.init(test::reference_model(true), c).ok());
    NodeConfig config;
    config.link = kLink;
    REQUIRE(node_init(node, ctl, config) == NodeError::Ok);
    REQUIRE(fw::bxcan::init(io, kLink));
    REQUIRE(receiver_init(arm_rx, kLink, Role::Arm, 3) == CodecError::Ok);
    assembler_init(status_parts, rt::can::status_parts(kLink));
  }

  // What the arm reads of the frames the node queued.
  void read(Outbox& out) {
    REQUIRE(out.dropped == 0);
    for (std::uint8_t i = 0; i < out.count; ++i) {
      Part part = Part::Count_;
      REQUIRE(rx_accepted(receive(arm_rx, out.frames[i], &part)));
      if (!(status_parts.want & part_bit(part))) continue;
      REQUIRE(decode_status(kLink, out.frames[i], building) == CodecError::Ok);
      if (assembler_add(status_parts, part, e2e_counter(part_spec(kLink, part), out.frames[i])))
        statuses.push_back(building);
    }
    out.count = 0;
  }

  // One pass of the firmware's loop: the port's status to the node, then a SYNC (a cycle; the
  // status message goes out every 10th).
  void loop() {
    Outbox out{};
    fw::report_port_status(node, fw::bxcan::port_status(io, counters), last, now_us, out);
    read(out);
    sync = static_cast<std::uint8_t>(sync % kSyncCounterMax + 1);
    Frame f{};
    REQUIRE(encode_sync(sync, f) == CodecError::Ok);
    now_us += 2000;
    node_receive(node, f, now_us, out);
    read(out);
  }
  StatusMsg status_after_cycles(int n) {
    statuses.clear();
    for (int k = 0; k < n; ++k) loop();
    REQUIRE_FALSE(statuses.empty());
    return statuses.back();
  }
};

}  // namespace

TEST_CASE("bxcan: ESR's TEC and REC reach the status frame, with the error state") {
  Rig r;
  StatusMsg s = r.status_after_cycles(10);
  CHECK(s.bus.state == BusState::ErrorActive);  // bxCAN reports a state from the start
  CHECK(s.bus.counters_valid);
  CHECK(s.bus.tec == 0);
  CHECK(s.bus.rec == 0);

  for (int i = 0; i < 5; ++i) r.io.transmit_error();  // TEC 40
  for (int i = 0; i < 7; ++i) r.io.receive_error();   // REC 7
  s = r.status_after_cycles(10);
  CHECK(s.bus.state == BusState::ErrorActive);
  CHECK(s.bus.tec == 40);
  CHECK(s.bus.rec == 7);

  for (int i = 0; i < 12; ++i) r.io.transmit_error();  // TEC 136 > 127: error passive
  s = r.status_after_cycles(10);
  CHECK(s.bus.state == BusState::ErrorPassive);
  CHECK(s.bus.tec == 136);
  CHECK(s.bus.rec == 7);
  CHECK(r.node.counters.error_passive == 1);
}

TEST_CASE("bxcan: bus-off is reported at once with its counters, and its recovery after") {
  Rig r;
  r.status_after_cycles(10);
  for (int i = 0; i < 7; ++i) r.io.receive_error();    // REC 7
  for (int i = 0; i < 32; ++i) r.io.transmit_error();  // TEC 256 > 255: bus-off
  // The pass that sees bus-off sends the status at once (the node raises BusOff).
  r.statuses.clear();
  Outbox out{};
  fw::report_port_status(r.node, fw::bxcan::port_status(r.io, r.counters), r.last, r.now_us, out);
  r.read(out);
  REQUIRE(r.statuses.size() == 1);
  CHECK(r.statuses[0].bus.state == BusState::BusOff);
  CHECK(r.statuses[0].bus.tec == 255);  // ESR.TEC is 8 bits: it reads 255 while bus-off
  CHECK(r.statuses[0].bus.rec == 7);
  CHECK(r.statuses[0].fault == static_cast<std::uint8_t>(NodeFault::BusOff));
  // ABOM: 128 sequences of 11 recessive bits, then error-active with both counters 0.
  r.io.recessive_sequences(128);
  const StatusMsg s = r.status_after_cycles(10);
  CHECK(s.bus.state == BusState::ErrorActive);
  CHECK(s.bus.tec == 0);
  CHECK(s.bus.rec == 0);
  CHECK(s.fault == static_cast<std::uint8_t>(NodeFault::BusOff));  // latched until ResetFault
}
