// Worst-case frame lengths and bus loads against figures computed by hand (docs/can.md).
#include <catch2/catch.hpp>

#include "btdmp/rt/can.hpp"

using namespace btdmp::rt::can;

// Classic 11-bit frames: 55 + 10 n bits worst case (Davis, Burns, Bril, Lukkien, "Controller
// Area Network (CAN) schedulability analysis: refuted, revisited and revised", 2007, eq. 15 with
// g = 34, including the 3-bit intermission).
static_assert(classic_frame_bits(0) == 55);
static_assert(classic_frame_bits(1) == 65);
static_assert(classic_frame_bits(4) == 95);
static_assert(classic_frame_bits(8) == 135);

// The configuration loads, at compile time (figures derived by hand in the test cases below).
static_assert(protocol_load_ppm(kClassicConfig) == 495'350);
static_assert(protocol_load_ppm(kFdConfig) == 377'750);

TEST_CASE("Classic frame bits are 55 + 10 n for every length") {
  for (std::uint32_t n = 0; n <= 8; ++n) CHECK(classic_frame_bits(n) == 55 + 10 * n);
}

TEST_CASE("FD frame bits by hand") {
  // Nominal: SOF..BRS 17 + 4 stuff + ACK 1 + delimiter 1 + EOF 7 + IFS 3 = 33 for every length.
  // Data, n = 8: ESI 1 + DLC 4 + 64 + stuff (floor(85 / 4) = 21 - 4 = 17) + count 4 + CRC-17
  // + 6 fixed + delimiter 1 = 114.
  CHECK(fd_frame_bits(8).nominal == 33);
  CHECK(fd_frame_bits(8).data == 114);
  // n = 16: 1 + 4 + 128 + (floor(149 / 4) = 37 - 4 = 33) + 4 + 17 + 6 + 1 = 194.
  CHECK(fd_frame_bits(16).data == 194);
  // n = 20: CRC-21 from here: 1 + 4 + 160 + (floor(181 / 4) = 45 - 4 = 41) + 4 + 21 + 7 + 1 = 239.
  CHECK(fd_frame_bits(20).data == 239);
  // n = 32: 1 + 4 + 256 + (floor(277 / 4) = 69 - 4 = 65) + 4 + 21 + 7 + 1 = 359.
  CHECK(fd_frame_bits(32).data == 359);
  // n = 64: 1 + 4 + 512 + (floor(533 / 4) = 133 - 4 = 129) + 4 + 21 + 7 + 1 = 679.
  CHECK(fd_frame_bits(64).data == 679);
  CHECK(fd_frame_bits(64).nominal == 33);
}

TEST_CASE("Frame times at 1 Mbit/s and 5 Mbit/s") {
  CHECK(frame_time_ns(8, false, false, 1'000'000, 0) == 135'000);
  CHECK(frame_time_ns(1, false, false, 500'000, 0) == 130'000);
  CHECK(frame_time_ns(32, true, true, 1'000'000, 5'000'000) == 33'000 + 71'800);
  CHECK(frame_time_ns(32, true, false, 1'000'000, 5'000'000) == 33'000 + 359'000);  // no BRS
  const LoadEntry one[] = {{8, false, false, 1000}};
  CHECK(bus_load_ppm(one, 1, 1'000'000, 0) == 135'000);  // 13.5 %
}

TEST_CASE("Protocol load on classic CAN at 500 Hz stays under 50 %") {
  // Per 2 ms cycle: SYNC 65 + feedback 2 x 135 + features (4 bytes) 95 + setpoint 4 x 135
  // = 970 bits = 970 us -> 485000 ppm; status 3 x 135 us + StatusBus (4 bytes) 95 us = 500 us
  // x 10 Hz = 5000; heartbeats 2 x 65 us x 10 Hz = 1300; EMCY x 2 + command 3 x 135 us x 10 Hz
  // = 4050. Total 495350.
  CHECK(protocol_load_ppm(kClassicConfig) == 495'350);
  CHECK(protocol_load_ppm(kClassicConfig) <= kMaxLoadPpm);
  // 500 Hz is the highest rate: (500000 - 10350) / 970 = 504.8 Hz, and 500 Hz (2 ms) is the
  // fastest whole divisor of the 1 kHz control rate below it.
  BusConfig c = kClassicConfig;
  c.cycle_hz = 504;
  CHECK(protocol_load_ppm(c) <= kMaxLoadPpm);
  c.cycle_hz = 505;
  CHECK(protocol_load_ppm(c) > kMaxLoadPpm);
  c.cycle_hz = 1000;
  CHECK(protocol_load_ppm(c) == 980'350);  // classic cannot carry 1 kHz
}

TEST_CASE("Protocol load on CAN FD at 1 kHz stays under 50 %") {
  // Per 1 ms: SYNC (classic) 65 us; feedback 20 bytes 33 + 47.8; features 16 bytes 33 + 38.8;
  // setpoint 32 bytes 33 + 71.8 -> 322.4 us -> 322400 ppm; status (classic frames) 3 x 135 us
  // + 95 us x 100 Hz = 50000; heartbeats 1300; sporadic 4050. Total 377750.
  CHECK(protocol_load_ppm(kFdConfig) == 377'750);
  CHECK(protocol_load_ppm(kFdConfig) <= kMaxLoadPpm);
}
