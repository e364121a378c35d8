// CAN end-to-end protection: the two CRCs, the E2E header of each profile, and the receiver-side
// checker that sorts every incoming frame into accepted or rejected-by-kind.
#include "btdmp/rt/can.hpp"

namespace btdmp::rt::can {

namespace {

// Table-driven, one lookup per byte instead of eight shift steps; the tables are built at
// compile time and live in flash (256 + 512 bytes). With byte-wise field access in the codec this
// took one FD cycle (arm encodes feedback and features, controller checks and decodes them and
// encodes the setpoint) from 15.0k to 5.3k x86-64 instructions under callgrind.
struct Crc8Table {
  std::uint8_t v[256];
};
struct Crc16Table {
  std::uint16_t v[256];
};

constexpr Crc8Table make_crc8_table() {
  Crc8Table t{};
  for (unsigned i = 0; i < 256; ++i) {
    unsigned crc = i;
    for (int b = 0; b < 8; ++b) crc = (crc & 0x80) ? ((crc << 1) ^ 0x1D) & 0xFF : (crc << 1) & 0xFF;
    t.v[i] = static_cast<std::uint8_t>(crc);
  }
  return t;
}

constexpr Crc16Table make_crc16_table() {
  Crc16Table t{};
  for (unsigned i = 0; i < 256; ++i) {
    unsigned crc = i << 8;
    for (int b = 0; b < 8; ++b)
      crc = (crc & 0x8000) ? ((crc << 1) ^ 0x1021) & 0xFFFF : (crc << 1) & 0xFFFF;
    t.v[i] = static_cast<std::uint16_t>(crc);
  }
  return t;
}

constexpr Crc8Table kCrc8 = make_crc8_table();
constexpr Crc16Table kCrc16 = make_crc16_table();

std::uint8_t crc8_update(std::uint8_t crc, const std::uint8_t* data, std::size_t length) {
  for (std::size_t i = 0; i < length; ++i) crc = kCrc8.v[crc ^ data[i]];
  return crc;
}

std::uint16_t crc16_update(std::uint16_t crc, const std::uint8_t* data, std::size_t length) {
  for (std::size_t i = 0; i < length; ++i)
    crc = static_cast<std::uint16_t>((crc << 8) ^ kCrc16.v[((crc >> 8) ^ data[i]) & 0xFF]);
  return crc;
}

std::uint8_t header_bytes(Profile profile) {
  return profile == Profile::Crc8 ? 1 : profile == Profile::Crc16 ? 2 : 0;
}

}  // namespace

std::uint8_t crc8_sae_j1850(const std::uint8_t* data, std::size_t length) {
  return static_cast<std::uint8_t>(crc8_update(0xFF, data, length) ^ 0xFF);
}

std::uint16_t crc16_ccitt_false(const std::uint8_t* data, std::size_t length) {
  return crc16_update(0xFFFF, data, length);
}

std::uint16_t counter_modulus(Profile profile) {
  return profile == Profile::Crc8 ? 16 : profile == Profile::Crc16 ? 256 : kSyncCounterMax;
}

// Profile Crc8 follows AUTOSAR E2E profile 1 (data id both bytes, then the payload after the
// CRC byte); profile Crc16 follows profile 5 (the payload after the CRC, then the data id).
std::uint16_t e2e_crc(const PartSpec& spec, const Frame& frame) {
  const std::uint8_t id[2] = {static_cast<std::uint8_t>(spec.data_id & 0xFF),
                              static_cast<std::uint8_t>(spec.data_id >> 8)};
  const std::uint8_t skip = header_bytes(spec.profile);
  const std::size_t rest = frame.len > skip ? frame.len - skip : 0;
  if (spec.profile == Profile::Crc8) {
    std::uint8_t crc = crc8_update(0xFF, id, 2);
    crc = crc8_update(crc, frame.data + skip, rest);
    return static_cast<std::uint8_t>(crc ^ 0xFF);
  }
  if (spec.profile == Profile::Crc16) {
    std::uint16_t crc = crc16_update(0xFFFF, frame.data + skip, rest);
    return crc16_update(crc, id, 2);
  }
  return 0;
}

std::uint8_t e2e_counter(const PartSpec& spec, const Frame& frame) {
  if (spec.profile == Profile::Crc8) return frame.data[1] & 0x0F;
  if (spec.profile == Profile::Crc16) return frame.data[2];
  return frame.data[0];  // SYNC: the CANopen counter
}

void e2e_protect(const PartSpec& spec, std::uint8_t counter, Frame& frame) {
  if (spec.profile == Profile::Crc8) {
    frame.data[1] = static_cast<std::uint8_t>((frame.data[1] & 0xF0) | (counter & 0x0F));
    frame.data[0] = static_cast<std::uint8_t>(e2e_crc(spec, frame));
  } else if (spec.profile == Profile::Crc16) {
    frame.data[2] = counter;
    const std::uint16_t crc = e2e_crc(spec, frame);
    frame.data[0] = static_cast<std::uint8_t>(crc & 0xFF);
    frame.data[1] = static_cast<std::uint8_t>(crc >> 8);
  }
}

const char* to_string(RxResult result) {
  switch (result) {
    case RxResult::Ok:
      return "ok";
    case RxResult::OkSomeLost:
      return "ok-some-lost";
    case RxResult::Repeated:
      return "repeated-counter";
    case RxResult::WrongSequence:
      return "wrong-sequence";
    case RxResult::BadCrc:
      return "bad-crc";
    case RxResult::WrongLength:
      return "wrong-length";
    case RxResult::UnexpectedId:
      return "unexpected-id";
    case RxResult::Count_:
      break;
  }
  return "unknown";
}

namespace {

constexpr Part kControllerRx[] = {Part::Sync, Part::HeartbeatArm, Part::EmcyArm, Part::Command};
constexpr Part kControllerRxFd[] = {Part::FeedbackFd, Part::FeaturesFd};
constexpr Part kControllerRxClassic[] = {Part::FeedbackPosition, Part::FeedbackOrientation,
                                         Part::FeaturesClassic};
constexpr Part kArmRx[] = {Part::Sync,       Part::HeartbeatController, Part::EmcyController,
                           Part::StatusMain, Part::StatusCounters,      Part::StatusModel,
                           Part::StatusBus};
constexpr Part kArmRxFd[] = {Part::SetpointFd};
constexpr Part kArmRxClassic[] = {Part::SetpointPosition, Part::SetpointOrientation,
                                  Part::SetpointVelocity, Part::SetpointAngularVelocity};

template <std::size_t N>
void add_streams(Receiver& rx, const Link& link, const Part (&parts)[N]) {
  for (Part p : parts) rx.streams[rx.stream_count++] = RxStream{part_spec(link, p), false, 0};
}

// Sorts a counter step into accepted / lost / repeated / out of sequence. SYNC counts 1..240.
RxResult check_counter(RxStream& s, std::uint8_t counter, std::uint8_t max_delta,
                       std::uint32_t& lost) {
  const std::uint16_t modulus = counter_modulus(s.spec.profile);
  if (s.spec.profile == Profile::None) {
    if (counter < 1 || counter > kSyncCounterMax) return RxResult::WrongSequence;
    counter = static_cast<std::uint8_t>(counter - 1);
  }
  if (!s.seen) {
    s.seen = true;
    s.last = counter;
    return RxResult::Ok;
  }
  const std::uint16_t delta = static_cast<std::uint16_t>((counter + modulus - s.last) % modulus);
  if (delta == 0) return RxResult::Repeated;
  // Out of sequence: rejected, and the counter becomes the new reference so that the stream
  // recovers with the next frame that follows it (AUTOSAR resynchronises the same way).
  s.last = counter;
  if (delta > max_delta) return RxResult::WrongSequence;
  lost += delta - 1u;
  return delta == 1 ? RxResult::Ok : RxResult::OkSomeLost;
}

RxResult classify(Receiver& rx, const Frame& frame, RxStream** stream) {
  if (frame.flags & kFlagExtended) return RxResult::UnexpectedId;
  RxStream* s = nullptr;
  for (std::uint8_t i = 0; i < rx.stream_count; ++i)
    if (rx.streams[i].spec.id == frame.id) s = &rx.streams[i];
  if (s == nullptr) return RxResult::UnexpectedId;
  *stream = s;
  const bool fd = (frame.flags & kFlagFd) != 0;
  if (frame.len != s->spec.len || fd != s->spec.fd) return RxResult::WrongLength;
  if (s->spec.profile != Profile::None) {
    const std::uint16_t crc = s->spec.profile == Profile::Crc8
                                  ? frame.data[0]
                                  : static_cast<std::uint16_t>(frame.data[0] | frame.data[1] << 8);
    if (crc != e2e_crc(s->spec, frame)) return RxResult::BadCrc;
  } else if (s->spec.part != Part::Sync) {
    return RxResult::Ok;  // heartbeat and EMCY carry no counter
  }
  return check_counter(*s, e2e_counter(s->spec, frame), rx.max_delta, rx.lost);
}

}  // namespace

CodecError receiver_init(Receiver& rx, const Link& link, Role role, std::uint8_t max_delta) {
  rx = Receiver{};
  if (!link_valid(link)) return CodecError::BadLink;
  // Half the smallest counter range minus one: larger steps must mean "went back".
  if (max_delta < 1 || max_delta > 7) return CodecError::OutOfRange;
  rx.max_delta = max_delta;
  const bool fd = link.bus == Bus::Fd;
  if (role == Role::Controller) {
    add_streams(rx, link, kControllerRx);
    if (fd)
      add_streams(rx, link, kControllerRxFd);
    else
      add_streams(rx, link, kControllerRxClassic);
  } else {
    add_streams(rx, link, kArmRx);
    if (fd)
      add_streams(rx, link, kArmRxFd);
    else
      add_streams(rx, link, kArmRxClassic);
  }
  return CodecError::Ok;
}

RxResult receive(Receiver& rx, const Frame& frame, Part* part) {
  RxStream* stream = nullptr;
  const RxResult result = classify(rx, frame, &stream);
  ++rx.counts[static_cast<std::size_t>(result)];
  if (rx_accepted(result) && part != nullptr) *part = stream->spec.part;
  return result;
}

void receiver_resync(Receiver& rx) {
  for (std::uint8_t i = 0; i < rx.stream_count; ++i) rx.streams[i].seen = false;
}

void assembler_init(Assembler& a, std::uint32_t parts) {
  a = Assembler{parts, 0, 0};
}

bool assembler_add(Assembler& a, Part part, std::uint8_t counter) {
  const std::uint32_t bit = part_bit(part);
  if ((a.want & bit) == 0) return false;
  if (a.have == 0 || counter != a.counter || (a.have & bit) != 0) {
    a.have = 0;  // a fresh send: drop what an earlier, incomplete one left
    a.counter = counter;
  }
  a.have |= bit;
  if (a.have != a.want) return false;
  a.have = 0;
  return true;
}

}  // namespace btdmp::rt::can
