// SLCAN lines checked against lines written out by hand from the Lawicel format, round trips
// over every length and format, and the decoder's recovery from malformed or overlong lines.
#include <cstring>
#include <random>
#include <string>

#include <catch2/catch.hpp>

#include "btdmp/rt/slcan.hpp"

using namespace btdmp::rt;
using namespace btdmp::rt::can;

namespace {

Frame frame_of(std::uint32_t id, std::uint8_t flags, std::initializer_list<std::uint8_t> bytes) {
  Frame f{};
  f.id = id;
  f.flags = flags;
  for (std::uint8_t b : bytes) f.data[f.len++] = b;
  return f;
}

std::string encoded(const Frame& f) {
  char line[slcan::kMaxLine];
  const std::size_t n = slcan::encode(f, line, sizeof line);
  return std::string(line, n);
}

// Feeds a string; returns the results in order as letters (F frame, E error) and the frames.
struct Fed {
  std::string results;
  std::vector<Frame> frames;
};
Fed feed_all(slcan::Decoder& d, const std::string& text) {
  Fed fed;
  for (char c : text) {
    Frame f{};
    const slcan::Result r = slcan::feed(d, c, f);
    if (r == slcan::Result::Frame) {
      fed.results += 'F';
      fed.frames.push_back(f);
    } else if (r == slcan::Result::Error) {
      fed.results += 'E';
    }
  }
  return fed;
}

bool same_frame(const Frame& a, const Frame& b) {
  return a.id == b.id && a.len == b.len && a.flags == b.flags &&
         std::memcmp(a.data, b.data, a.len) == 0;
}

}  // namespace

TEST_CASE("slcan: classic and FD frames encode as the Lawicel lines written out by hand") {
  CHECK(encoded(frame_of(0x080, 0, {0x01})) == "t080101\r");
  CHECK(encoded(frame_of(0x7FF, 0, {})) == "t7FF0\r");
  CHECK(encoded(frame_of(0x181, 0, {0xDE, 0xAD, 0xBE, 0xEF, 0x00, 0x01, 0xA5, 0x5A})) ==
        "t1818DEADBEEF0001A55A\r");
  // FD: 12 bytes is DLC 9, 64 bytes DLC F; 'd' without and 'b' with bit-rate switch.
  CHECK(encoded(frame_of(0x1C1, kFlagFd, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12})) ==
        "d1C190102030405060708090A0B0C\r");
  Frame big = frame_of(0x302, kFlagFd | kFlagBrs, {});
  big.len = 64;
  for (int i = 0; i < 64; ++i) big.data[i] = static_cast<std::uint8_t>(i);
  std::string want = "b302F";
  for (int i = 0; i < 64; ++i) {
    const char hex[] = "0123456789ABCDEF";
    want += hex[i >> 4];
    want += hex[i & 15];
  }
  CHECK(encoded(big) == want + "\r");
  CHECK(want.size() + 1 == slcan::kMaxLine);
}

TEST_CASE("slcan: the encoder refuses what a line cannot carry") {
  CHECK(encoded(frame_of(0x800, 0, {})).empty());               // beyond 11 bits
  CHECK(encoded(frame_of(0x100, kFlagExtended, {1})).empty());  // 29-bit
  Frame f = frame_of(0x100, 0, {});
  f.len = 9;  // no classic DLC
  CHECK(encoded(f).empty());
  f.flags = kFlagFd;
  f.len = 13;  // no FD DLC either
  CHECK(encoded(f).empty());
  f.len = 12;
  char line[8];
  CHECK(slcan::encode(f, line, sizeof line) == 0);  // 30 characters do not fit in 8
  char exact[30];
  CHECK(slcan::encode(f, exact, sizeof exact) == 30);
}

TEST_CASE("slcan: every length and format round-trips through the decoder") {
  const std::uint8_t classic[] = {0, 1, 2, 3, 4, 5, 6, 7, 8};
  const std::uint8_t fd[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  std::mt19937 rng(7);
  slcan::Decoder d;
  int frames = 0;
  auto check = [&](std::uint8_t len, std::uint8_t flags) {
    Frame f{};
    f.id = rng() & 0x7FF;
    f.len = len;
    f.flags = flags;
    for (int i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(rng());
    const std::string line = encoded(f);
    REQUIRE(line.size() == 6 + 2u * len);
    const Fed fed = feed_all(d, line);
    REQUIRE(fed.results == "F");
    CHECK(same_frame(fed.frames[0], f));
    ++frames;
  };
  for (int rep = 0; rep < 50; ++rep) {
    for (std::uint8_t len : classic) check(len, 0);
    for (std::uint8_t len : fd) check(len, kFlagFd);
    for (std::uint8_t len : fd) check(len, kFlagFd | kFlagBrs);
  }
  CHECK(frames == 50 * (9 + 16 + 16));
  CHECK(d.errors == 0);
}

TEST_CASE("slcan: lower-case hex, CR LF endings and adapter acknowledgements decode") {
  slcan::Decoder d;
  const Fed fed = feed_all(d, "\rt1a02beef\r\nz\rZ\r\r");
  REQUIRE(fed.results == "F");
  CHECK(same_frame(fed.frames[0], frame_of(0x1A0, 0, {0xBE, 0xEF})));
  CHECK(d.errors == 0);
}

TEST_CASE("slcan: malformed lines are errors and decoding resumes with the next line") {
  slcan::Decoder d;
  // Each bad line, then a good frame after it.
  const char* bad[] = {
      "t08\r",        // too short for id and DLC
      "t0801\r",      // DLC 1 without its byte
      "t08010102\r",  // one byte too many
      "t0G010\r",     // not a hex id
      "t08019Z\r",    // not a hex byte
      "t0809"
      "0102030405060708"
      "09\r",           // classic DLC 9
      "T0000008010\r",  // extended id: the protocol has none
      "r0800\r",        // remote frame
      "x\r",            // unknown type
      "t0800\a",        // an adapter's error reply ends the line as an error
  };
  for (const char* line : bad) {
    INFO(line);
    const Fed fed = feed_all(d, std::string(line) + "t0801AA\r");
    REQUIRE(fed.results == "EF");
    CHECK(same_frame(fed.frames[0], frame_of(0x080, 0, {0xAA})));
  }
  CHECK(d.errors == sizeof bad / sizeof bad[0]);
}

TEST_CASE("slcan: a line longer than the longest frame is one error, then decoding resumes") {
  slcan::Decoder d;
  const std::string overlong = "b302F" + std::string(129, '0') + "\r";  // one digit too many
  const Fed fed = feed_all(d, overlong + std::string(1000, 'A') + "\r" + "t7FF0\r");
  CHECK(fed.results == "EEF");
  CHECK(d.errors == 2);
  REQUIRE(fed.frames.size() == 1);
  CHECK(same_frame(fed.frames[0], frame_of(0x7FF, 0, {})));
}
