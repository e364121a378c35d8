// CAN frame layouts and fixed-point scalings (docs/can.md, "Signals and scalings"). Every
// signal is a little-endian bit field; the tables below are the codec's side of
// targets/can/btdmp.dbc.
#include <cmath>

#include "btdmp/rt/can.hpp"

namespace btdmp::rt::can {

namespace {

// A signed or unsigned little-endian field and its factor (physical = raw * factor).
struct Field {
  std::uint16_t start;
  std::uint8_t bits;
  bool is_signed;
};

// Scalings (docs/can.md, "Signals and scalings"). Position: FD 1 um in 24 bits (+-8.39 m);
// classic 16 um in 17 bits (+-1.048 m, covers the default +-1 m box; error <= 8 um).
// Quaternion: FD each component / 32767; classic "smallest three": the largest component is
// dropped (sent as its index, made positive) and the others, all within +-1/sqrt(2), are
// sent / (32767 sqrt 2).
constexpr real kPosFd = real(1e-6);
constexpr real kPosClassic = real(1.6e-5);
constexpr real kQuatFd = real(1.0 / 32767);
constexpr real kQuatClassic = real(0.70710678118654752 / 32767);
constexpr real kVelocity = real(1e-4);         // m/s, +-3.27 m/s
constexpr real kAngularVelocity = real(1e-3);  // rad/s, +-32.7 rad/s
constexpr real kFeatureValue = real(1e-3);     // numeric features, +-32.767

bool is_finite(real v) {
  return std::isfinite(v);
}

// Scaled fields are at most 24 bits, so their raw values and the conversions are int32, which
// the M4F's FPU converts in hardware (int64 <-> float would call soft-float helpers).
std::int32_t min_raw(const Field& f) {
  return f.is_signed ? -(std::int32_t{1} << (f.bits - 1)) : 0;
}
std::int32_t max_raw(const Field& f) {
  return f.is_signed ? (std::int32_t{1} << (f.bits - 1)) - 1 : (std::int32_t{1} << f.bits) - 1;
}

// Rounds v / factor to the nearest raw value; OutOfRange rather than saturate.
CodecError put_scaled(std::uint8_t* data, const Field& f, real factor, real v) {
  if (!is_finite(v)) return CodecError::NotFinite;
  const real scaled = v / factor;
  const real lo = static_cast<real>(min_raw(f)) - real(0.5);
  const real hi = static_cast<real>(max_raw(f)) + real(0.5);
  if (!(scaled >= lo && scaled < hi)) return CodecError::OutOfRange;
  const auto raw = static_cast<std::int32_t>(std::floor(scaled + real(0.5)));
  put_bits(data, f.start, f.bits, static_cast<std::uint64_t>(raw));
  return CodecError::Ok;
}

std::int64_t get_raw(const std::uint8_t* data, const Field& f) {
  const std::uint64_t raw = get_bits(data, f.start, f.bits);
  if (f.is_signed && (raw >> (f.bits - 1)) & 1u)
    return static_cast<std::int64_t>(raw) - (std::int64_t{1} << f.bits);
  return static_cast<std::int64_t>(raw);
}

real get_scaled(const std::uint8_t* data, const Field& f, real factor) {
  return static_cast<real>(static_cast<std::int32_t>(get_raw(data, f))) * factor;
}

CodecError put_vector(std::uint8_t* data, std::uint16_t start, std::uint8_t bits, real factor,
                      const real* v) {
  for (std::uint8_t i = 0; i < 3; ++i) {
    const Field f{static_cast<std::uint16_t>(start + i * bits), bits, true};
    const CodecError e = put_scaled(data, f, factor, v[i]);
    if (e != CodecError::Ok) return e;
  }
  return CodecError::Ok;
}

void get_vector(const std::uint8_t* data, std::uint16_t start, std::uint8_t bits, real factor,
                real* v) {
  for (std::uint8_t i = 0; i < 3; ++i)
    v[i] =
        get_scaled(data, Field{static_cast<std::uint16_t>(start + i * bits), bits, true}, factor);
}

// A quaternion the codec accepts: finite, norm within 1e-3 of 1; returned normalised.
CodecError unit_quaternion(const real* q, real* out) {
  for (int i = 0; i < 4; ++i)
    if (!is_finite(q[i])) return CodecError::NotFinite;
  const real n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (std::fabs(n - 1) > real(1e-3)) return CodecError::NotUnit;
  for (int i = 0; i < 4; ++i) out[i] = q[i] / n;
  return CodecError::Ok;
}

CodecError normalise_decoded(real* q) {
  const real n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(n > real(0.5))) return CodecError::NotUnit;  // no sender produces this; avoid 0 / 0
  for (int i = 0; i < 4; ++i) q[i] /= n;
  return CodecError::Ok;
}

CodecError put_quaternion_fd(std::uint8_t* data, std::uint16_t start, const real* q) {
  real u[4];
  const CodecError e = unit_quaternion(q, u);
  if (e != CodecError::Ok) return e;
  for (std::uint8_t i = 0; i < 4; ++i) {
    const Field f{static_cast<std::uint16_t>(start + 16 * i), 16, true};
    const CodecError fe = put_scaled(data, f, kQuatFd, u[i]);
    if (fe != CodecError::Ok) return fe;
  }
  return CodecError::Ok;
}

CodecError get_quaternion_fd(const std::uint8_t* data, std::uint16_t start, real* q) {
  for (std::uint8_t i = 0; i < 4; ++i)
    q[i] = get_scaled(data, Field{static_cast<std::uint16_t>(start + 16 * i), 16, true}, kQuatFd);
  return normalise_decoded(q);
}

// Classic orientation: 2-bit index of the dropped component at bit 12, then three 16-bit
// components at bits 14, 30, 46 (the others in w x y z order).
CodecError put_quaternion_classic(std::uint8_t* data, const real* q) {
  real u[4];
  const CodecError e = unit_quaternion(q, u);
  if (e != CodecError::Ok) return e;
  std::uint8_t big = 0;
  for (std::uint8_t i = 1; i < 4; ++i)
    if (std::fabs(u[i]) > std::fabs(u[big])) big = i;
  const real sign = u[big] < 0 ? real(-1) : real(1);  // q and -q are the same rotation
  put_bits(data, 12, 2, big);
  std::uint16_t start = 14;
  for (std::uint8_t i = 0; i < 4; ++i) {
    if (i == big) continue;
    // |u_i| <= 1/sqrt(2) exactly; rounding may push the raw value one past 32767.
    real scaled = sign * u[i] / static_cast<real>(kQuatClassic);
    scaled = scaled > real(32767) ? real(32767) : scaled < real(-32767) ? real(-32767) : scaled;
    put_bits(data, start, 16,
             static_cast<std::uint64_t>(static_cast<std::int32_t>(std::floor(scaled + real(0.5)))));
    start = static_cast<std::uint16_t>(start + 16);
  }
  return CodecError::Ok;
}

CodecError get_quaternion_classic(const std::uint8_t* data, real* q) {
  const auto big = static_cast<std::uint8_t>(get_bits(data, 12, 2));
  std::uint16_t start = 14;
  real sum = 0;
  for (std::uint8_t i = 0; i < 4; ++i) {
    if (i == big) continue;
    q[i] = get_scaled(data, Field{start, 16, true}, kQuatClassic);
    sum += q[i] * q[i];
    start = static_cast<std::uint16_t>(start + 16);
  }
  if (sum > real(1.01)) return CodecError::NotUnit;
  q[big] = sum < 1 ? std::sqrt(1 - sum) : real(0);
  return normalise_decoded(q);
}

}  // namespace

const char* to_string(CodecError error) {
  switch (error) {
    case CodecError::Ok:
      return "ok";
    case CodecError::NotFinite:
      return "value not finite";
    case CodecError::OutOfRange:
      return "value out of the signal's range";
    case CodecError::NotUnit:
      return "quaternion not unit";
    case CodecError::BadLink:
      return "node ids not distinct in 1..63";
    case CodecError::WrongPart:
      return "frame is not a part of this message";
  }
  return "unknown";
}

bool link_valid(const Link& link) {
  return link.controller >= 1 && link.controller <= kMaxNode && link.arm >= 1 &&
         link.arm <= kMaxNode && link.controller != link.arm;
}

Part part_for_id(const Link& link, std::uint32_t id) {
  for (std::size_t i = 0; i < kPartCount; ++i) {
    const auto p = static_cast<Part>(i);
    if (part_spec(link, p).id == id) return p;
  }
  return Part::Count_;
}

// A byte-aligned chunk at a time (at most 8 bits), rather than bit by bit: fields are 2..48 bits.
std::uint64_t get_bits(const std::uint8_t* data, std::uint16_t start, std::uint8_t length) {
  std::uint64_t raw = 0;
  unsigned done = 0;
  while (done < length) {
    const unsigned bit = start + done;
    const unsigned offset = bit % 8;
    const unsigned take = 8 - offset < length - done ? 8 - offset : length - done;
    const unsigned chunk = (data[bit / 8] >> offset) & ((1u << take) - 1);
    raw |= std::uint64_t{chunk} << done;
    done += take;
  }
  return raw;
}

void put_bits(std::uint8_t* data, std::uint16_t start, std::uint8_t length, std::uint64_t raw) {
  unsigned done = 0;
  while (done < length) {
    const unsigned bit = start + done;
    const unsigned offset = bit % 8;
    const unsigned take = 8 - offset < length - done ? 8 - offset : length - done;
    const unsigned ones = (1u << take) - 1;
    const auto chunk = static_cast<unsigned>((raw >> done) & ones);
    std::uint8_t& byte = data[bit / 8];
    byte = static_cast<std::uint8_t>((byte & ~(ones << offset)) | chunk << offset);
    done += take;
  }
}

namespace {

// Starts an all-zero frame for a part (the E2E fields are written last by finish()).
Frame start_frame(const PartSpec& spec) {
  Frame f{};
  f.id = spec.id;
  f.len = spec.len;
  f.flags = spec.fd ? static_cast<std::uint8_t>(kFlagFd | kFlagBrs) : 0;
  return f;
}

void finish(const PartSpec& spec, TxState& tx, Frame& f) {
  std::uint8_t& c = tx.counter[static_cast<std::size_t>(spec.part)];
  e2e_protect(spec, c, f);
  c = static_cast<std::uint8_t>((c + 1u) % counter_modulus(spec.profile));
}

// The frame is the part `want` of the link: id, length and format as specified.
bool is_part(const Link& link, const Frame& frame, Part want) {
  const PartSpec s = part_spec(link, want);
  return frame.id == s.id && frame.len == s.len && ((frame.flags & kFlagFd) != 0) == s.fd &&
         (frame.flags & kFlagExtended) == 0;
}

Part which_part(const Link& link, const Frame& frame, const Part* candidates, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (is_part(link, frame, candidates[i])) return candidates[i];
  return Part::Count_;
}

// Signal positions (bit offsets) shared by several frames.
constexpr std::uint16_t kFdPayload = 24;       // after CRC-16 and the 8-bit counter
constexpr std::uint16_t kFdQuat = 96;          // after three 24-bit positions
constexpr std::uint16_t kClassicPayload = 12;  // after CRC-8 and the 4-bit counter

CodecError encode_pose_fd(std::uint8_t* d, const real* position, const real* quaternion) {
  const CodecError e = put_vector(d, kFdPayload, 24, kPosFd, position);
  return e != CodecError::Ok ? e : put_quaternion_fd(d, kFdQuat, quaternion);
}

CodecError decode_pose_fd(const std::uint8_t* d, real* position, real* quaternion) {
  get_vector(d, kFdPayload, 24, kPosFd, position);
  return get_quaternion_fd(d, kFdQuat, quaternion);
}

// Encodes the frames in `parts` with `fill` writing each payload, then protects each.
template <typename Fill>
CodecError encode_parts(const Link& link, const Part* parts, std::uint8_t n, TxState& tx,
                        FrameSet& out, Fill fill) {
  out.count = 0;
  if (!link_valid(link)) return CodecError::BadLink;
  for (std::uint8_t i = 0; i < n; ++i) {
    const PartSpec spec = part_spec(link, parts[i]);
    out.frames[i] = start_frame(spec);
    const CodecError e = fill(parts[i], out.frames[i].data);
    if (e != CodecError::Ok) return e;
  }
  // Counters advance only once the whole message encoded: a refused message leaves no gap.
  for (std::uint8_t i = 0; i < n; ++i) finish(part_spec(link, parts[i]), tx, out.frames[i]);
  out.count = n;
  return CodecError::Ok;
}

constexpr Part kSetpointFd[] = {Part::SetpointFd};
constexpr Part kSetpointClassic[] = {Part::SetpointPosition, Part::SetpointOrientation,
                                     Part::SetpointVelocity, Part::SetpointAngularVelocity};
constexpr Part kFeedbackFd[] = {Part::FeedbackFd};
constexpr Part kFeedbackClassic[] = {Part::FeedbackPosition, Part::FeedbackOrientation};
constexpr Part kFeaturesFd[] = {Part::FeaturesFd};
constexpr Part kFeaturesClassic[] = {Part::FeaturesClassic};
constexpr Part kStatus[] = {Part::StatusMain, Part::StatusCounters, Part::StatusModel,
                            Part::StatusBus};

CodecError fill_setpoint(const SetpointMsg& m, Part part, std::uint8_t* d) {
  switch (part) {
    case Part::SetpointFd: {
      CodecError e = encode_pose_fd(d, m.position, m.quaternion);
      if (e == CodecError::Ok) e = put_vector(d, 160, 16, kVelocity, m.velocity);
      if (e == CodecError::Ok) e = put_vector(d, 208, 16, kAngularVelocity, m.angular_velocity);
      return e;
    }
    case Part::SetpointPosition:
      return put_vector(d, kClassicPayload, 17, kPosClassic, m.position);
    case Part::SetpointOrientation:
      return put_quaternion_classic(d, m.quaternion);
    case Part::SetpointVelocity:
      return put_vector(d, 16, 16, kVelocity, m.velocity);
    case Part::SetpointAngularVelocity:
      return put_vector(d, 16, 16, kAngularVelocity, m.angular_velocity);
    default:
      return CodecError::WrongPart;
  }
}

CodecError fill_feedback(const FeedbackMsg& m, Part part, std::uint8_t* d) {
  switch (part) {
    case Part::FeedbackFd:
      return encode_pose_fd(d, m.position, m.quaternion);
    case Part::FeedbackPosition:
      return put_vector(d, kClassicPayload, 17, kPosClassic, m.position);
    case Part::FeedbackOrientation:
      return put_quaternion_classic(d, m.quaternion);
    default:
      return CodecError::WrongPart;
  }
}

CodecError fill_features(const FeaturesMsg& m, Part part, std::uint8_t* d) {
  if (part == Part::FeaturesClassic) {
    if (m.bits >> kClassicFeatureBits) return CodecError::OutOfRange;
    for (real v : m.values)
      if (v != 0) return CodecError::OutOfRange;  // classic frames carry no numeric feature
    put_bits(d, kClassicPayload, kClassicFeatureBits, m.bits);
    return CodecError::Ok;
  }
  put_bits(d, kFdPayload, kFdFeatureBits, m.bits);
  for (std::uint8_t i = 0; i < kFdFeatureValues; ++i) {
    const Field f{static_cast<std::uint16_t>(56 + 16 * i), 16, true};
    const CodecError e = put_scaled(d, f, kFeatureValue, m.values[i]);
    if (e != CodecError::Ok) return e;
  }
  return CodecError::Ok;
}

// 12-bit index fields: 0xFFF stands for kWireNone.
bool put_index(std::uint8_t* d, std::uint16_t start, std::uint16_t v) {
  if (v != kWireNone && v > kWireIndexMax) return false;
  put_bits(d, start, 12, v == kWireNone ? 0xFFF : v);
  return true;
}

std::uint16_t get_index(const std::uint8_t* d, std::uint16_t start) {
  const auto v = static_cast<std::uint16_t>(get_bits(d, start, 12));
  return v == 0xFFF ? kWireNone : v;
}

CodecError fill_status(const StatusMsg& m, Part part, std::uint8_t* d) {
  switch (part) {
    case Part::StatusMain:
      if (static_cast<std::uint8_t>(m.state) > 15 || m.root_status > 3)
        return CodecError::OutOfRange;
      put_bits(d, 12, 4, static_cast<std::uint8_t>(m.state));
      put_bits(d, 16, 8, m.fault);
      put_bits(d, 24, 2, m.root_status);
      if (!put_index(d, 28, m.active_node) || !put_index(d, 40, m.active_action) ||
          !put_index(d, 52, m.active_dmp))
        return CodecError::OutOfRange;
      return CodecError::Ok;
    case Part::StatusCounters:
      put_bits(d, 16, 32, m.cycle);
      put_bits(d, 48, 8, m.limited);
      put_bits(d, 56, 8, m.deadline_misses);
      return CodecError::Ok;
    case Part::StatusModel:
      put_bits(d, 16, 48, m.model_hash & kHashMask);
      return CodecError::Ok;
    case Part::StatusBus:
      if (static_cast<std::uint8_t>(m.bus.state) > 3) return CodecError::OutOfRange;
      put_bits(d, 12, 2, static_cast<std::uint8_t>(m.bus.state));
      put_bits(d, 14, 1, m.bus.counters_valid ? 1 : 0);
      put_bits(d, 16, 8, m.bus.tec);
      put_bits(d, 24, 8, m.bus.rec);
      return CodecError::Ok;
    default:
      return CodecError::WrongPart;
  }
}

}  // namespace

CodecError encode_setpoint(const Link& link, const SetpointMsg& msg, TxState& tx, FrameSet& out) {
  const bool fd = link.bus == Bus::Fd;
  return encode_parts(link, fd ? kSetpointFd : kSetpointClassic, fd ? 1 : 4, tx, out,
                      [&](Part p, std::uint8_t* d) { return fill_setpoint(msg, p, d); });
}

CodecError encode_feedback(const Link& link, const FeedbackMsg& msg, TxState& tx, FrameSet& out) {
  const bool fd = link.bus == Bus::Fd;
  return encode_parts(link, fd ? kFeedbackFd : kFeedbackClassic, fd ? 1 : 2, tx, out,
                      [&](Part p, std::uint8_t* d) { return fill_feedback(msg, p, d); });
}

CodecError encode_features(const Link& link, const FeaturesMsg& msg, TxState& tx, FrameSet& out) {
  return encode_parts(link, link.bus == Bus::Fd ? kFeaturesFd : kFeaturesClassic, 1, tx, out,
                      [&](Part p, std::uint8_t* d) { return fill_features(msg, p, d); });
}

CodecError encode_status(const Link& link, const StatusMsg& msg, TxState& tx, FrameSet& out) {
  return encode_parts(link, kStatus, 4, tx, out,
                      [&](Part p, std::uint8_t* d) { return fill_status(msg, p, d); });
}

CodecError encode_command(const Link& link, const CommandMsg& msg, TxState& tx, Frame& out) {
  if (!link_valid(link)) return CodecError::BadLink;
  const auto code = static_cast<std::uint8_t>(msg.command);
  if (code < 1 || code > 4) return CodecError::OutOfRange;
  const PartSpec spec = part_spec(link, Part::Command);
  out = start_frame(spec);
  put_bits(out.data, 12, 4, code);
  put_bits(out.data, 16, 48, msg.model_hash & kHashMask);
  finish(spec, tx, out);
  return CodecError::Ok;
}

CodecError encode_sync(std::uint8_t counter, Frame& out) {
  if (counter < 1 || counter > kSyncCounterMax) return CodecError::OutOfRange;
  out = start_frame(part_spec(Link{}, Part::Sync));
  out.data[0] = counter;
  return CodecError::Ok;
}

CodecError encode_emcy(const Link& link, Part which, const EmcyMsg& msg, Frame& out) {
  if (!link_valid(link)) return CodecError::BadLink;
  if (which != Part::EmcyController && which != Part::EmcyArm) return CodecError::WrongPart;
  out = start_frame(part_spec(link, which));
  put_bits(out.data, 0, 16, msg.code);
  put_bits(out.data, 16, 8, msg.error_register);
  put_bits(out.data, 24, 8, msg.fault);
  put_bits(out.data, 32, 32, msg.cycle);
  return CodecError::Ok;
}

CodecError encode_heartbeat(const Link& link, Part which, NmtState state, Frame& out) {
  if (!link_valid(link)) return CodecError::BadLink;
  if (which != Part::HeartbeatController && which != Part::HeartbeatArm)
    return CodecError::WrongPart;
  out = start_frame(part_spec(link, which));
  out.data[0] = static_cast<std::uint8_t>(state);
  return CodecError::Ok;
}

CodecError decode_setpoint(const Link& link, const Frame& frame, SetpointMsg& msg) {
  const std::uint8_t* d = frame.data;
  switch (which_part(link, frame, kSetpointClassic, 4)) {
    case Part::SetpointPosition:
      get_vector(d, kClassicPayload, 17, kPosClassic, msg.position);
      return CodecError::Ok;
    case Part::SetpointOrientation:
      return get_quaternion_classic(d, msg.quaternion);
    case Part::SetpointVelocity:
      get_vector(d, 16, 16, kVelocity, msg.velocity);
      return CodecError::Ok;
    case Part::SetpointAngularVelocity:
      get_vector(d, 16, 16, kAngularVelocity, msg.angular_velocity);
      return CodecError::Ok;
    default:
      break;
  }
  if (!is_part(link, frame, Part::SetpointFd)) return CodecError::WrongPart;
  get_vector(d, 160, 16, kVelocity, msg.velocity);
  get_vector(d, 208, 16, kAngularVelocity, msg.angular_velocity);
  return decode_pose_fd(d, msg.position, msg.quaternion);
}

CodecError decode_feedback(const Link& link, const Frame& frame, FeedbackMsg& msg) {
  if (is_part(link, frame, Part::FeedbackFd))
    return decode_pose_fd(frame.data, msg.position, msg.quaternion);
  if (is_part(link, frame, Part::FeedbackPosition)) {
    get_vector(frame.data, kClassicPayload, 17, kPosClassic, msg.position);
    return CodecError::Ok;
  }
  if (is_part(link, frame, Part::FeedbackOrientation))
    return get_quaternion_classic(frame.data, msg.quaternion);
  return CodecError::WrongPart;
}

CodecError decode_features(const Link& link, const Frame& frame, FeaturesMsg& msg) {
  if (is_part(link, frame, Part::FeaturesClassic)) {
    msg.bits = static_cast<std::uint32_t>(get_bits(frame.data, kClassicPayload, 20));
    for (real& v : msg.values) v = 0;
    return CodecError::Ok;
  }
  if (!is_part(link, frame, Part::FeaturesFd)) return CodecError::WrongPart;
  msg.bits = static_cast<std::uint32_t>(get_bits(frame.data, kFdPayload, 32));
  for (std::uint8_t i = 0; i < kFdFeatureValues; ++i)
    msg.values[i] = get_scaled(frame.data, Field{static_cast<std::uint16_t>(56 + 16 * i), 16, true},
                               kFeatureValue);
  return CodecError::Ok;
}

CodecError decode_status(const Link& link, const Frame& frame, StatusMsg& msg) {
  const std::uint8_t* d = frame.data;
  switch (which_part(link, frame, kStatus, 4)) {
    case Part::StatusMain:
      msg.state = static_cast<RunState>(get_bits(d, 12, 4));
      msg.fault = static_cast<std::uint8_t>(get_bits(d, 16, 8));
      msg.root_status = static_cast<std::uint8_t>(get_bits(d, 24, 2));
      msg.active_node = get_index(d, 28);
      msg.active_action = get_index(d, 40);
      msg.active_dmp = get_index(d, 52);
      return CodecError::Ok;
    case Part::StatusCounters:
      msg.cycle = static_cast<std::uint32_t>(get_bits(d, 16, 32));
      msg.limited = static_cast<std::uint8_t>(get_bits(d, 48, 8));
      msg.deadline_misses = static_cast<std::uint8_t>(get_bits(d, 56, 8));
      return CodecError::Ok;
    case Part::StatusModel:
      msg.model_hash = get_bits(d, 16, 48);
      return CodecError::Ok;
    case Part::StatusBus:
      msg.bus.state = static_cast<BusState>(get_bits(d, 12, 2));
      msg.bus.counters_valid = get_bits(d, 14, 1) != 0;
      msg.bus.tec = static_cast<std::uint8_t>(get_bits(d, 16, 8));
      msg.bus.rec = static_cast<std::uint8_t>(get_bits(d, 24, 8));
      return CodecError::Ok;
    default:
      return CodecError::WrongPart;
  }
}

CodecError decode_command(const Link& link, const Frame& frame, CommandMsg& msg) {
  if (!is_part(link, frame, Part::Command)) return CodecError::WrongPart;
  const auto code = static_cast<std::uint8_t>(get_bits(frame.data, 12, 4));
  if (code < 1 || code > 4) return CodecError::OutOfRange;
  msg.command = static_cast<CommandCode>(code);
  msg.model_hash = get_bits(frame.data, 16, 48);
  return CodecError::Ok;
}

CodecError decode_sync(const Frame& frame, std::uint8_t& counter) {
  if (!is_part(Link{}, frame, Part::Sync)) return CodecError::WrongPart;
  if (frame.data[0] < 1 || frame.data[0] > kSyncCounterMax) return CodecError::OutOfRange;
  counter = frame.data[0];
  return CodecError::Ok;
}

CodecError decode_emcy(const Link& link, const Frame& frame, EmcyMsg& msg) {
  if (!is_part(link, frame, Part::EmcyController) && !is_part(link, frame, Part::EmcyArm))
    return CodecError::WrongPart;
  msg.code = static_cast<std::uint16_t>(get_bits(frame.data, 0, 16));
  msg.error_register = frame.data[2];
  msg.fault = frame.data[3];
  msg.cycle = static_cast<std::uint32_t>(get_bits(frame.data, 32, 32));
  return CodecError::Ok;
}

CodecError decode_heartbeat(const Link& link, const Frame& frame, NmtState& state) {
  if (!is_part(link, frame, Part::HeartbeatController) && !is_part(link, frame, Part::HeartbeatArm))
    return CodecError::WrongPart;
  state = static_cast<NmtState>(frame.data[0]);
  return CodecError::Ok;
}

}  // namespace btdmp::rt::can
