// The CAN protocol between the controller and the arm (docs/can.md): frame layouts, fixed-point
// scalings, AUTOSAR-style end-to-end protection, a receiver-side checker and the worst-case bus
// load. Pure functions over fixed-size frames: no OS, no heap, no exceptions, so that the Linux
// daemon and the Cortex-M4F firmware share it. targets/can/btdmp.dbc describes the same frames;
// tests/can checks the two against each other.
#pragma once

#include <cstddef>
#include <cstdint>

#include "btdmp/rt/real.hpp"

namespace btdmp::rt::can {

// ---------------------------------------------------------------------------------------------
// Frames

enum FrameFlags : std::uint8_t {
  kFlagFd = 1 << 0,        // CAN FD frame (FDF); otherwise classic CAN 2.0
  kFlagBrs = 1 << 1,       // FD bit-rate switch
  kFlagExtended = 1 << 2,  // 29-bit identifier; the protocol uses none
};

// One frame as a driver hands it over: 11-bit id, payload length in bytes (classic 0-8; FD 0-8,
// 12, 16, 20, 24, 32, 48, 64) and the payload.
struct Frame {
  std::uint32_t id;
  std::uint8_t len;
  std::uint8_t flags;
  std::uint8_t data[64];
};

enum class Bus : std::uint8_t {
  Classic,  // CAN 2.0 at 1 Mbit/s: the cyclic messages split into 8-byte frames, CRC-8 E2E
  Fd,       // CAN FD, 1 Mbit/s arbitration, 5 Mbit/s data: one frame per message, CRC-16 E2E
};

// CANopen node ids of the two ends; ids are 1..63 because the frame ids are base + node with
// bases 0x40 apart (docs/can.md, "Identifiers").
struct Link {
  Bus bus = Bus::Fd;
  std::uint8_t controller = 1;
  std::uint8_t arm = 2;
};

inline constexpr std::uint8_t kMaxNode = 63;
bool link_valid(const Link& link);

// Every frame the protocol puts on the bus. Classic and FD layouts of a message are different
// frames with different ids, so that one DBC describes both buses.
enum class Part : std::uint8_t {
  Sync,                 // 0x080, CANopen SYNC with a counter 1..240 (bus master or arm)
  EmcyController,       // 0x080 + controller, CANopen EMCY
  EmcyArm,              // 0x080 + arm
  HeartbeatController,  // 0x700 + controller, CANopen heartbeat (NMT state)
  HeartbeatArm,         // 0x700 + arm
  Command,              // to the controller: start / stop / e-stop / reset fault
  SetpointFd,           // controller -> arm, the whole setpoint
  SetpointPosition,     // classic: the setpoint in four frames
  SetpointOrientation,
  SetpointVelocity,
  SetpointAngularVelocity,
  FeedbackFd,        // arm -> controller, the measured pose
  FeedbackPosition,  // classic: the measured pose in two frames
  FeedbackOrientation,
  FeaturesFd,  // arm -> controller, condition features
  FeaturesClassic,
  StatusMain,  // controller -> all, on both buses (classic frames)
  StatusCounters,
  StatusModel,
  StatusBus,  // the CAN controller's error state and counters, with the status
  Count_,
};
inline constexpr std::size_t kPartCount = static_cast<std::size_t>(Part::Count_);
inline constexpr std::uint32_t part_bit(Part p) {
  return 1u << static_cast<unsigned>(p);
}

enum class Profile : std::uint8_t {
  None,   // CANopen frames (SYNC, EMCY, heartbeat): format fixed by CiA 301
  Crc8,   // classic: byte 0 CRC-8 SAE J1850, bits 8-11 alive counter 0..15
  Crc16,  // FD: bytes 0-1 CRC-16/CCITT-FALSE (little endian), byte 2 alive counter 0..255
};

struct PartSpec {
  Part part;
  std::uint16_t id;
  std::uint8_t len;
  bool fd;
  Profile profile;
  std::uint16_t data_id;  // E2E data id: the CAN id | kProtocolVersion << 11 (not transmitted)
  const char* name;       // the DBC message name
};

inline constexpr std::uint16_t kProtocolVersion = 1;

namespace detail {

struct PartBase {
  std::uint16_t base;
  bool add_controller;  // id = base + controller node
  bool add_arm;         // id = base + arm node
  std::uint8_t len;
  bool fd;
  Profile profile;
  const char* name;
};

// Indexed by Part. Bases are 0x40 apart so that base + node (1..63) never collides; the cyclic
// frames sit in the CANopen PDO range 0x180-0x4FF, the command first so that an e-stop wins
// arbitration over every cyclic frame but SYNC. In the header so that the bus load is constexpr.
inline constexpr PartBase kPartBases[kPartCount] = {
    {0x080, false, false, 1, false, Profile::None, "Sync"},
    {0x080, true, false, 8, false, Profile::None, "EmcyController"},
    {0x080, false, true, 8, false, Profile::None, "EmcyArm"},
    {0x700, true, false, 1, false, Profile::None, "HeartbeatController"},
    {0x700, false, true, 1, false, Profile::None, "HeartbeatArm"},
    {0x180, true, false, 8, false, Profile::Crc8, "Command"},
    {0x1C0, true, false, 32, true, Profile::Crc16, "SetpointFd"},
    {0x200, true, false, 8, false, Profile::Crc8, "SetpointPosition"},
    {0x240, true, false, 8, false, Profile::Crc8, "SetpointOrientation"},
    {0x280, true, false, 8, false, Profile::Crc8, "SetpointVelocity"},
    {0x2C0, true, false, 8, false, Profile::Crc8, "SetpointAngularVelocity"},
    {0x300, false, true, 20, true, Profile::Crc16, "FeedbackFd"},
    {0x340, false, true, 8, false, Profile::Crc8, "FeedbackPosition"},
    {0x380, false, true, 8, false, Profile::Crc8, "FeedbackOrientation"},
    {0x3C0, false, true, 16, true, Profile::Crc16, "FeaturesFd"},
    {0x400, false, true, 4, false, Profile::Crc8, "FeaturesClassic"},
    {0x440, true, false, 8, false, Profile::Crc8, "StatusMain"},
    {0x480, true, false, 8, false, Profile::Crc8, "StatusCounters"},
    {0x4C0, true, false, 8, false, Profile::Crc8, "StatusModel"},
    {0x500, true, false, 4, false, Profile::Crc8, "StatusBus"},
};

static_assert(kPartBases[kPartCount - 1].name != nullptr, "kPartBases lacks an entry per Part");

}  // namespace detail

constexpr PartSpec part_spec(const Link& link, Part part) {
  const detail::PartBase& b = detail::kPartBases[static_cast<std::size_t>(part)];
  const auto id = static_cast<std::uint16_t>(b.base + (b.add_controller ? link.controller : 0) +
                                             (b.add_arm ? link.arm : 0));
  const std::uint16_t data_id =
      b.profile == Profile::None ? 0 : static_cast<std::uint16_t>(id | kProtocolVersion << 11);
  return PartSpec{part, id, b.len, b.fd, b.profile, data_id, b.name};
}
// The part whose id (and nothing else) matches, or Part::Count_.
Part part_for_id(const Link& link, std::uint32_t id);

// ---------------------------------------------------------------------------------------------
// Messages (what the frames carry, in SI units)

inline constexpr std::uint8_t kWirePosDims = 3;  // position dimensions on the wire; unused = 0

struct SetpointMsg {
  real position[kWirePosDims];  // m
  real quaternion[4];           // w x y z, unit
  real velocity[kWirePosDims];  // m/s, feed-forward
  real angular_velocity[3];     // rad/s, feed-forward
};

struct FeedbackMsg {
  real position[kWirePosDims];
  real quaternion[4];
};

// Boolean features as bits (bit i = feature i true) and numeric features as values.
inline constexpr std::uint8_t kFdFeatureBits = 32;
inline constexpr std::uint8_t kFdFeatureValues = 4;
inline constexpr std::uint8_t kClassicFeatureBits = 20;
struct FeaturesMsg {
  std::uint32_t bits;
  real values[kFdFeatureValues];  // FD only; classic carries none
};

enum class RunState : std::uint8_t { Stopped = 0, Running = 1, Hold = 2, Fault = 3, EStop = 4 };

inline constexpr std::uint16_t kWireNone = 0xFFFF;     // no active node / action / DMP
inline constexpr std::uint16_t kWireIndexMax = 0xFFE;  // 12-bit fields; 0xFFF encodes kWireNone
inline constexpr std::uint64_t kHashMask = 0xFFFF'FFFF'FFFFull;  // the wire carries 48 hash bits

// The controller's CAN error state (ISO 11898-1 fault confinement) and its error counters, as
// its driver reports them: bxCAN ESR on the STM32, SocketCAN error frames (CAN_ERR_CNT) on
// Linux. Where the driver reports no state (SLCAN over a UART, a loopback) the state is
// NotReported; where it reports no counters, counters_valid is false and TEC and REC are 0.
enum class BusState : std::uint8_t {
  ErrorActive = 0,
  ErrorPassive = 1,
  BusOff = 2,
  NotReported = 3
};
struct BusCounters {
  BusState state = BusState::NotReported;
  bool counters_valid = false;
  std::uint8_t tec = 0;  // transmit error counter, saturating at 255 (bus-off is TEC > 255)
  std::uint8_t rec = 0;  // receive error counter, saturating at 255
};

struct StatusMsg {
  RunState state;
  std::uint8_t root_status;   // rt::Status of the last tick (0..3)
  std::uint8_t fault;         // rt::Fault or a target fault code
  std::uint8_t limited;       // rt::LimitFlags of the cycle
  std::uint16_t active_node;  // kWireNone when holding
  std::uint16_t active_action;
  std::uint16_t active_dmp;
  std::uint32_t cycle;
  std::uint8_t deadline_misses;  // saturating at 255
  std::uint64_t model_hash;      // low 48 bits of Model::hash
  BusCounters bus;               // StatusBus
};

enum class CommandCode : std::uint8_t { Start = 1, Stop = 2, EStop = 3, ResetFault = 4 };
struct CommandMsg {
  CommandCode command;
  std::uint64_t model_hash;  // Start only: refused unless equal to the model's low 48 bits
};
inline bool model_hash_matches(std::uint64_t wire, std::uint64_t model_hash) {
  return (wire & kHashMask) == (model_hash & kHashMask);
}

// CiA 301 emergency message: error code, error register, then five manufacturer bytes (here the
// fault code and the cycle counter).
struct EmcyMsg {
  std::uint16_t code;  // e.g. 0x0000 reset, 0x8130 heartbeat, 0x8200 protocol, 0xFF00 device
  std::uint8_t error_register;
  std::uint8_t fault;
  std::uint32_t cycle;
};

enum class NmtState : std::uint8_t {
  BootUp = 0x00,
  Stopped = 0x04,
  Operational = 0x05,
  PreOperational = 0x7F,
};

// ---------------------------------------------------------------------------------------------
// Encoding and decoding

enum class CodecError : std::uint8_t {
  Ok = 0,
  NotFinite,   // NaN or Inf in a value
  OutOfRange,  // a value beyond what its signal can carry (no silent saturation of a command)
  NotUnit,     // a quaternion whose norm differs from 1 by more than 1e-3
  BadLink,     // node ids outside 1..63 or equal
  WrongPart,   // the frame does not carry this message
};

const char* to_string(CodecError error);

// Alive counters of the frames a node sends; encoding a part uses and advances its counter.
struct TxState {
  std::uint8_t counter[kPartCount];
};

// The frames of one message; up to four on classic CAN.
struct FrameSet {
  Frame frames[4];
  std::uint8_t count;
};

CodecError encode_setpoint(const Link& link, const SetpointMsg& msg, TxState& tx, FrameSet& out);
CodecError encode_feedback(const Link& link, const FeedbackMsg& msg, TxState& tx, FrameSet& out);
CodecError encode_features(const Link& link, const FeaturesMsg& msg, TxState& tx, FrameSet& out);
CodecError encode_status(const Link& link, const StatusMsg& msg, TxState& tx, FrameSet& out);
CodecError encode_command(const Link& link, const CommandMsg& msg, TxState& tx, Frame& out);
// SYNC counter 1..240 (CiA 301 overflow value 240).
inline constexpr std::uint8_t kSyncCounterMax = 240;
CodecError encode_sync(std::uint8_t counter, Frame& out);
CodecError encode_emcy(const Link& link, Part which, const EmcyMsg& msg, Frame& out);
CodecError encode_heartbeat(const Link& link, Part which, NmtState state, Frame& out);

// Decoders read one frame of a message into the fields that frame carries (the other fields are
// left alone, so the parts of a classic message accumulate into one struct). They check that the
// frame is the part they expect (id, length, format), not its E2E fields: that is the
// Receiver's job, and it runs first.
CodecError decode_setpoint(const Link& link, const Frame& frame, SetpointMsg& msg);
CodecError decode_feedback(const Link& link, const Frame& frame, FeedbackMsg& msg);
CodecError decode_features(const Link& link, const Frame& frame, FeaturesMsg& msg);
CodecError decode_status(const Link& link, const Frame& frame, StatusMsg& msg);
CodecError decode_command(const Link& link, const Frame& frame, CommandMsg& msg);
CodecError decode_sync(const Frame& frame, std::uint8_t& counter);
CodecError decode_emcy(const Link& link, const Frame& frame, EmcyMsg& msg);
CodecError decode_heartbeat(const Link& link, const Frame& frame, NmtState& state);

// Bit mask (1 << part) of the frames that make up a message on the link's bus.
constexpr std::uint32_t setpoint_parts(const Link& link) {
  return link.bus == Bus::Fd
             ? part_bit(Part::SetpointFd)
             : part_bit(Part::SetpointPosition) | part_bit(Part::SetpointOrientation) |
                   part_bit(Part::SetpointVelocity) | part_bit(Part::SetpointAngularVelocity);
}
constexpr std::uint32_t feedback_parts(const Link& link) {
  return link.bus == Bus::Fd
             ? part_bit(Part::FeedbackFd)
             : part_bit(Part::FeedbackPosition) | part_bit(Part::FeedbackOrientation);
}
constexpr std::uint32_t features_parts(const Link& link) {
  return part_bit(link.bus == Bus::Fd ? Part::FeaturesFd : Part::FeaturesClassic);
}
constexpr std::uint32_t status_parts(const Link&) {
  return part_bit(Part::StatusMain) | part_bit(Part::StatusCounters) | part_bit(Part::StatusModel) |
         part_bit(Part::StatusBus);
}

// Collects the parts of one classic message (setpoint, feedback, status): complete when every
// part has arrived with the same alive counter, i.e. from the same send (the encoder advances
// the parts' counters together). A part with another counter starts a new message, so a lost
// frame never mixes two cycles' halves.
struct Assembler {
  std::uint32_t want;  // part_bit mask of the message's parts
  std::uint32_t have;
  std::uint8_t counter;
};
void assembler_init(Assembler& a, std::uint32_t parts);
// Feeds an accepted frame of the message; true when this frame completes it (then `have` resets).
bool assembler_add(Assembler& a, Part part, std::uint8_t counter);

// Raw little-endian bit fields (DBC byte order @1, start bit = least significant bit).
std::uint64_t get_bits(const std::uint8_t* data, std::uint16_t start, std::uint8_t length);
void put_bits(std::uint8_t* data, std::uint16_t start, std::uint8_t length, std::uint64_t raw);

// ---------------------------------------------------------------------------------------------
// End-to-end protection

// CRC-8 SAE J1850 (poly 0x1D, init 0xFF, xorout 0xFF): check value 0x4B for "123456789".
std::uint8_t crc8_sae_j1850(const std::uint8_t* data, std::size_t length);
// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, xorout 0): check value 0x29B1.
std::uint16_t crc16_ccitt_false(const std::uint8_t* data, std::size_t length);

// The CRC a part's profile puts in the frame (over the payload after the CRC field and the data
// id, docs/can.md), and whether the frame's CRC field holds it.
std::uint16_t e2e_crc(const PartSpec& spec, const Frame& frame);
// Writes the alive counter and the CRC into a frame whose payload is filled in.
void e2e_protect(const PartSpec& spec, std::uint8_t counter, Frame& frame);
std::uint8_t e2e_counter(const PartSpec& spec, const Frame& frame);
std::uint16_t counter_modulus(Profile profile);  // 16, 256; SYNC counts 1..240

enum class RxResult : std::uint8_t {
  Ok = 0,
  OkSomeLost,     // counter advanced by 2..max_delta: accepted, the gap is counted
  Repeated,       // same counter as the last accepted frame: rejected
  WrongSequence,  // counter advanced by more than max_delta (or went back): rejected, resync
  BadCrc,
  WrongLength,   // length or classic/FD format differs from the part's
  UnexpectedId,  // no part of this node's receive set has the id (or it is extended)
  Count_,
};
inline constexpr std::size_t kRxResultCount = static_cast<std::size_t>(RxResult::Count_);
const char* to_string(RxResult result);

inline bool rx_accepted(RxResult r) {
  return r == RxResult::Ok || r == RxResult::OkSomeLost;
}

enum class Role : std::uint8_t { Controller, Arm };  // whose receive set a Receiver checks

struct RxStream {
  PartSpec spec;
  bool seen;          // a frame has been accepted (the first sets the counter reference)
  std::uint8_t last;  // counter of the last accepted frame
};

struct Receiver {
  RxStream streams[kPartCount];
  std::uint8_t stream_count;
  std::uint8_t max_delta;                // largest accepted counter step (1 = no frame may be lost)
  std::uint32_t counts[kRxResultCount];  // frames per result
  std::uint32_t lost;                    // frames missing in OkSomeLost gaps
};

// The frames a node receives: the controller takes SYNC, feedback, features, commands and the
// arm's heartbeat and EMCY; the arm takes SYNC, setpoint, status and the controller's heartbeat
// and EMCY. max_delta in 1..(modulus / 2).
CodecError receiver_init(Receiver& rx, const Link& link, Role role, std::uint8_t max_delta);
// Checks one frame (id, length, CRC, counter), counts the result and, when accepted, sets *part.
RxResult receive(Receiver& rx, const Frame& frame, Part* part);
// Forget the counter references (after a bus-off or a reset) so the next frame of each part
// is accepted as a new start.
void receiver_resync(Receiver& rx);

// ---------------------------------------------------------------------------------------------
// Worst-case bus load (docs/can.md, "Bus load")

// Classic CAN 2.0A data frame with n data bytes: 47 fixed bits (SOF, 11-bit id, RTR, IDE, r0,
// DLC, 15-bit CRC, delimiters, ACK, 7-bit EOF, 3-bit intermission) + 8n, plus the worst case of
// stuff bits over the 34 + 8n bits from SOF to the end of the CRC: floor((34 + 8n - 1) / 4).
constexpr std::uint32_t classic_frame_bits(std::uint32_t n) {
  return 47 + 8 * n + (34 + 8 * n - 1) / 4;
}

// CAN FD base-format frame, n data bytes, worst case: bits at the nominal rate (arbitration
// phase SOF..BRS with its at most 4 stuff bits, then ACK, delimiter, EOF, intermission) and at
// the data rate (ESI, DLC, data, the remaining dynamic stuff bits of the 22 + 8n stuffed bits,
// stuff count, CRC-17 (n <= 16) or CRC-21, their fixed stuff bits, CRC delimiter).
struct FdBits {
  std::uint32_t nominal;
  std::uint32_t data;
};
constexpr FdBits fd_frame_bits(std::uint32_t n) {
  const std::uint32_t arbitration = 17;  // SOF, 11-bit id, RRS, IDE, FDF, res, BRS
  const std::uint32_t arbitration_stuff = (arbitration - 1) / 4;
  const std::uint32_t total_stuff = (22 + 8 * n - 1) / 4;
  const std::uint32_t crc = n <= 16 ? 17 : 21;
  const std::uint32_t fixed_stuff = n <= 16 ? 6 : 7;  // one before the stuff count, then every 4
  return FdBits{arbitration + arbitration_stuff + 1 + 1 + 7 + 3,
                1 + 4 + 8 * n + (total_stuff - arbitration_stuff) + 4 + crc + fixed_stuff + 1};
}

// Worst-case time of one frame in nanoseconds (rounded up).
constexpr std::uint64_t frame_time_ns(std::uint32_t n, bool fd, bool brs, std::uint32_t nominal_bps,
                                      std::uint32_t data_bps) {
  const auto ceil_div = [](std::uint64_t a, std::uint64_t b) { return (a + b - 1) / b; };
  if (!fd) return ceil_div(std::uint64_t{classic_frame_bits(n)} * 1'000'000'000u, nominal_bps);
  const FdBits b = fd_frame_bits(n);
  if (!brs) return ceil_div(std::uint64_t{b.nominal + b.data} * 1'000'000'000u, nominal_bps);
  return ceil_div(std::uint64_t{b.nominal} * 1'000'000'000u, nominal_bps) +
         ceil_div(std::uint64_t{b.data} * 1'000'000'000u, data_bps);
}

// One stream of frames on the bus: its length, format and how many per second.
struct LoadEntry {
  std::uint8_t len;
  bool fd;
  bool brs;
  std::uint32_t per_second;
};

// Bus load in parts per million of the bus time.
constexpr std::uint64_t bus_load_ppm(const LoadEntry* entries, std::size_t count,
                                     std::uint32_t nominal_bps, std::uint32_t data_bps) {
  std::uint64_t ns_per_second = 0;
  for (std::size_t i = 0; i < count; ++i)
    ns_per_second +=
        frame_time_ns(entries[i].len, entries[i].fd, entries[i].brs, nominal_bps, data_bps) *
        entries[i].per_second;
  return (ns_per_second + 999) / 1000;  // ns per s -> ppm, rounded up
}

// A protocol configuration: the bus, its bit rates and the rates of the message streams.
struct BusConfig {
  Bus bus;
  std::uint32_t nominal_bps;
  std::uint32_t data_bps;      // FD data phase; ignored on classic
  std::uint32_t cycle_hz;      // SYNC, feedback, features and setpoint
  std::uint32_t status_hz;     // the three status frames
  std::uint32_t heartbeat_hz;  // each node's heartbeat
  std::uint32_t sporadic_hz;   // allowance for EMCY and command frames (each)
};

inline constexpr BusConfig kFdConfig{Bus::Fd, 1'000'000, 5'000'000, 1000, 100, 10, 10};
inline constexpr BusConfig kClassicConfig{Bus::Classic, 1'000'000, 1'000'000, 500, 10, 10, 10};
inline constexpr std::uint64_t kMaxLoadPpm = 500'000;  // the 50% load limit

// Worst-case load of a configuration: every frame of every stream, plus the sporadic allowance.
constexpr std::uint64_t protocol_load_ppm(const BusConfig& config) {
  const Link link{config.bus, 1, 2};
  LoadEntry e[kPartCount + 1] = {};
  std::size_t n = 0;
  const auto add = [&](Part p, std::uint32_t hz) {
    const PartSpec s = part_spec(link, p);
    e[n++] = LoadEntry{s.len, s.fd, s.fd, hz};
  };
  add(Part::Sync, config.cycle_hz);
  const std::uint32_t cyclic = setpoint_parts(link) | feedback_parts(link) | features_parts(link);
  for (std::size_t i = 0; i < kPartCount; ++i) {
    const auto p = static_cast<Part>(i);
    if (cyclic & part_bit(p)) add(p, config.cycle_hz);
    if (status_parts(link) & part_bit(p)) add(p, config.status_hz);
  }
  add(Part::HeartbeatController, config.heartbeat_hz);
  add(Part::HeartbeatArm, config.heartbeat_hz);
  add(Part::EmcyController, config.sporadic_hz);
  add(Part::EmcyArm, config.sporadic_hz);
  add(Part::Command, config.sporadic_hz);
  return bus_load_ppm(e, n, config.nominal_bps, config.data_bps);
}

// The shipped configurations hold the 50 % limit by construction: a layout change that breaks
// it does not compile.
static_assert(protocol_load_ppm(kFdConfig) <= kMaxLoadPpm, "CAN FD configuration above 50 %");
static_assert(protocol_load_ppm(kClassicConfig) <= kMaxLoadPpm, "classic configuration above 50 %");

}  // namespace btdmp::rt::can
