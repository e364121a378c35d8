// The codec against targets/can/btdmp.dbc: the DBC is parsed here (dbc.hpp) and every frame and
// signal is checked both ways, codec-encoded values decoded with the DBC's definitions and
// DBC-encoded values decoded with the codec. No layout number is copied between the two.
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include <catch2/catch.hpp>

#include "btdmp/rt/can.hpp"
#include "dbc.hpp"

using namespace btdmp::rt;
using namespace btdmp::rt::can;

namespace {

const dbc::Database& db() {
  static const dbc::Database d = dbc::parse(BTDMP_CAN_DBC);
  return d;
}

constexpr double kEps = std::numeric_limits<real>::epsilon();

// Everything the codec can decode, one frame at a time.
struct Decoded {
  SetpointMsg sp{};
  FeedbackMsg fb{};
  FeaturesMsg ft{};
  StatusMsg st{};
  CommandMsg cmd{};
  EmcyMsg emcy{};
  NmtState hb{};
  std::uint8_t sync = 0;
};

CodecError decode_any(const Link& link, Part part, const Frame& f, Decoded& d) {
  switch (part) {
    case Part::Sync:
      return decode_sync(f, d.sync);
    case Part::EmcyController:
    case Part::EmcyArm:
      return decode_emcy(link, f, d.emcy);
    case Part::HeartbeatController:
    case Part::HeartbeatArm:
      return decode_heartbeat(link, f, d.hb);
    case Part::Command:
      return decode_command(link, f, d.cmd);
    case Part::SetpointFd:
    case Part::SetpointPosition:
    case Part::SetpointOrientation:
    case Part::SetpointVelocity:
    case Part::SetpointAngularVelocity:
      return decode_setpoint(link, f, d.sp);
    case Part::FeedbackFd:
    case Part::FeedbackPosition:
    case Part::FeedbackOrientation:
      return decode_feedback(link, f, d.fb);
    case Part::FeaturesFd:
    case Part::FeaturesClassic:
      return decode_features(link, f, d.ft);
    default:
      return decode_status(link, f, d.st);
  }
}

using Getter = std::function<double(const Decoded&)>;
double wire_index(std::uint16_t v) {
  return v == kWireNone ? 4095 : v;
}

// Which codec field each DBC signal is (by name); quaternion signals are compared as rotations.
std::map<std::string, Getter> bindings(Part part) {
  std::map<std::string, Getter> b;
  const char* axis[] = {"X", "Y", "Z"};
  const bool sp = part == Part::SetpointFd || part == Part::SetpointPosition ||
                  part == Part::SetpointVelocity || part == Part::SetpointAngularVelocity;
  for (int i = 0; i < 3; ++i) {
    const std::string a = axis[i];
    if (sp) {
      b["Pos" + a] = [i](const Decoded& d) { return d.sp.position[i]; };
      b["Vel" + a] = [i](const Decoded& d) { return d.sp.velocity[i]; };
      b["AngVel" + a] = [i](const Decoded& d) { return d.sp.angular_velocity[i]; };
    } else {
      b["Pos" + a] = [i](const Decoded& d) { return d.fb.position[i]; };
    }
  }
  for (int i = 0; i < kFdFeatureValues; ++i)
    b["Value" + std::to_string(i)] = [i](const Decoded& d) { return d.ft.values[i]; };
  b["FeatureBits"] = [](const Decoded& d) { return d.ft.bits; };
  const bool status = part == Part::StatusMain || part == Part::StatusCounters ||
                      part == Part::StatusModel || part == Part::StatusBus;
  const bool emcy = part == Part::EmcyController || part == Part::EmcyArm;
  if (status) {
    b["State"] = [](const Decoded& d) { return static_cast<double>(d.st.state); };
    b["Fault"] = [](const Decoded& d) { return d.st.fault; };
    b["ModelHash"] = [](const Decoded& d) {
      return static_cast<double>(d.st.model_hash & kHashMask);
    };
    b["Cycle"] = [](const Decoded& d) { return d.st.cycle; };
    b["BusState"] = [](const Decoded& d) { return static_cast<double>(d.st.bus.state); };
    b["CountersValid"] = [](const Decoded& d) { return d.st.bus.counters_valid ? 1 : 0; };
    b["TEC"] = [](const Decoded& d) { return d.st.bus.tec; };
    b["REC"] = [](const Decoded& d) { return d.st.bus.rec; };
  } else if (emcy) {
    b["Fault"] = [](const Decoded& d) { return d.emcy.fault; };
    b["Cycle"] = [](const Decoded& d) { return d.emcy.cycle; };
  } else {
    b["State"] = [](const Decoded& d) { return static_cast<double>(d.hb); };
    b["ModelHash"] = [](const Decoded& d) {
      return static_cast<double>(d.cmd.model_hash & kHashMask);
    };
  }
  b["RootStatus"] = [](const Decoded& d) { return d.st.root_status; };
  b["Limited"] = [](const Decoded& d) { return d.st.limited; };
  b["ActiveNode"] = [](const Decoded& d) { return wire_index(d.st.active_node); };
  b["ActiveAction"] = [](const Decoded& d) { return wire_index(d.st.active_action); };
  b["ActiveDmp"] = [](const Decoded& d) { return wire_index(d.st.active_dmp); };
  b["DeadlineMisses"] = [](const Decoded& d) { return d.st.deadline_misses; };
  b["Command"] = [](const Decoded& d) { return static_cast<double>(d.cmd.command); };
  b["ErrorCode"] = [](const Decoded& d) { return d.emcy.code; };
  b["ErrorRegister"] = [](const Decoded& d) { return d.emcy.error_register; };
  if (part == Part::Sync) b["Counter"] = [](const Decoded& d) { return d.sync; };
  return b;
}

bool is_quaternion_signal(const std::string& n) {
  return n == "QW" || n == "QX" || n == "QY" || n == "QZ" || n == "QA" || n == "QB" || n == "QC" ||
         n == "QDropped";
}
bool is_e2e_signal(const dbc::Message& m, const std::string& n) {
  return m.data_id >= 0 && (n == "CRC" || n == "Counter");
}

const real* decoded_quaternion(Part part, const Decoded& d) {
  return part == Part::SetpointFd || part == Part::SetpointOrientation ? d.sp.quaternion
                                                                       : d.fb.quaternion;
}

// The quaternion a frame carries, read with the DBC's signals only: QW..QZ, or the smallest
// three as the DBC comment describes them.
bool dbc_quaternion(const dbc::Message& m, const Frame& f, double* q) {
  if (m.has("QW")) {
    const char* n[] = {"QW", "QX", "QY", "QZ"};
    for (int i = 0; i < 4; ++i) q[i] = dbc::physical(f.data, m.signal(n[i]));
  } else if (m.has("QDropped")) {
    const auto big = static_cast<int>(dbc::raw(f.data, m.signal("QDropped")));
    const char* n[] = {"QA", "QB", "QC"};
    double sum = 0;
    for (int i = 0, k = 0; i < 4; ++i) {
      if (i == big) continue;
      q[i] = dbc::physical(f.data, m.signal(n[k++]));
      sum += q[i] * q[i];
    }
    q[big] = std::sqrt(std::max(0.0, 1 - sum));
  } else {
    return false;
  }
  const double nrm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (int i = 0; i < 4; ++i) q[i] /= nrm;
  return true;
}

// Rotation angle between a and b as 2 atan2(|v|, |w|) of conj(a) * b, in double, with b
// normalised first (acos of the dot product loses all precision near 1, and in float builds b is
// only unit to 1e-7).
double angle(const double* a, const real* br) {
  double b[4] = {br[0], br[1], br[2], br[3]};
  const double n = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2] + b[3] * b[3]);
  for (double& c : b) c /= n;
  const double w = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
  const double x = a[0] * b[1] - a[1] * b[0] - a[2] * b[3] + a[3] * b[2];
  const double y = a[0] * b[2] + a[1] * b[3] - a[2] * b[0] - a[3] * b[1];
  const double z = a[0] * b[3] - a[1] * b[2] + a[2] * b[1] - a[3] * b[0];
  return 2 * std::atan2(std::sqrt(x * x + y * y + z * z), std::fabs(w));
}

// The E2E fields as the DBC describes them: CRC over E2EDataID and the bytes after the CRC.
std::uint16_t dbc_crc(const dbc::Message& m, const Frame& f) {
  const dbc::Signal& crc = m.signal("CRC");
  const std::uint8_t id[2] = {static_cast<std::uint8_t>(m.data_id & 0xFF),
                              static_cast<std::uint8_t>(m.data_id >> 8)};
  std::vector<std::uint8_t> buf;
  const int skip = crc.length / 8;
  if (crc.length == 8) buf.assign(id, id + 2);
  buf.insert(buf.end(), f.data + skip, f.data + f.len);
  if (crc.length == 16) {
    buf.insert(buf.end(), id, id + 2);
    return crc16_ccitt_false(buf.data(), buf.size());
  }
  return crc8_sae_j1850(buf.data(), buf.size());
}

Role receiver_of(Part p) {
  switch (p) {
    case Part::Command:
    case Part::HeartbeatArm:
    case Part::EmcyArm:
    case Part::FeedbackFd:
    case Part::FeedbackPosition:
    case Part::FeedbackOrientation:
    case Part::FeaturesFd:
    case Part::FeaturesClassic:
      return Role::Controller;
    default:
      return Role::Arm;
  }
}

Link link_for(Part p) {
  const bool fd = p == Part::SetpointFd || p == Part::FeedbackFd || p == Part::FeaturesFd;
  return Link{fd ? Bus::Fd : Bus::Classic, 1, 2};
}

// Random codec messages, valid for the link.
struct Sample {
  SetpointMsg sp{};
  FeedbackMsg fb{};
  FeaturesMsg ft{};
  StatusMsg st{};
  CommandMsg cmd{};
  EmcyMsg emcy{};
};

Sample random_sample(std::mt19937& rng, Bus bus) {
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> g(0, 1);
  Sample s;
  double q[4] = {g(rng), g(rng), g(rng), g(rng)};
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  const double reach = bus == Bus::Fd ? 8 : 1.04;
  for (int i = 0; i < 4; ++i) s.sp.quaternion[i] = s.fb.quaternion[i] = static_cast<real>(q[i] / n);
  for (int i = 0; i < 3; ++i) {
    s.sp.position[i] = static_cast<real>(reach * u(rng));
    s.fb.position[i] = static_cast<real>(reach * u(rng));
    s.sp.velocity[i] = static_cast<real>(3.2 * u(rng));
    s.sp.angular_velocity[i] = static_cast<real>(32 * u(rng));
  }
  s.ft.bits = static_cast<std::uint32_t>(rng()) >> (bus == Bus::Fd ? 0 : 12);
  if (bus == Bus::Fd)
    for (real& v : s.ft.values) v = static_cast<real>(32 * u(rng));
  s.st = StatusMsg{static_cast<RunState>(rng() % 5),
                   static_cast<std::uint8_t>(rng() % 4),
                   static_cast<std::uint8_t>(rng()),
                   static_cast<std::uint8_t>(rng()),
                   static_cast<std::uint16_t>(rng() % 4095),
                   kWireNone,
                   static_cast<std::uint16_t>(rng() % 4095),
                   static_cast<std::uint32_t>(rng()),
                   static_cast<std::uint8_t>(rng()),
                   (std::uint64_t{rng()} << 32 | rng()),
                   BusCounters{static_cast<BusState>(rng() % 4), rng() % 2 == 0,
                               static_cast<std::uint8_t>(rng()), static_cast<std::uint8_t>(rng())}};
  s.cmd = CommandMsg{static_cast<CommandCode>(1 + rng() % 4), std::uint64_t{rng()} << 16 | rng()};
  s.emcy = EmcyMsg{static_cast<std::uint16_t>(rng()), static_cast<std::uint8_t>(rng()),
                   static_cast<std::uint8_t>(rng()), static_cast<std::uint32_t>(rng())};
  return s;
}

// Every frame of a sample, encoded by the codec.
std::vector<Frame> encode_all(const Link& link, const Sample& s, TxState& tx, std::uint8_t sync) {
  std::vector<Frame> out;
  FrameSet set{};
  auto add = [&](CodecError e) {
    REQUIRE(e == CodecError::Ok);
    out.insert(out.end(), set.frames, set.frames + set.count);
  };
  add(encode_setpoint(link, s.sp, tx, set));
  add(encode_feedback(link, s.fb, tx, set));
  add(encode_features(link, s.ft, tx, set));
  add(encode_status(link, s.st, tx, set));
  Frame f{};
  REQUIRE(encode_command(link, s.cmd, tx, f) == CodecError::Ok);
  out.push_back(f);
  REQUIRE(encode_sync(sync, f) == CodecError::Ok);
  out.push_back(f);
  for (Part p : {Part::EmcyController, Part::EmcyArm}) {
    REQUIRE(encode_emcy(link, p, s.emcy, f) == CodecError::Ok);
    out.push_back(f);
  }
  for (Part p : {Part::HeartbeatController, Part::HeartbeatArm}) {
    REQUIRE(encode_heartbeat(link, p, NmtState::Operational, f) == CodecError::Ok);
    out.push_back(f);
  }
  return out;
}

}  // namespace

TEST_CASE("The DBC lists exactly the codec's frames, with their ids, lengths, formats and E2E") {
  const Link link{};
  REQUIRE(db().messages.size() == kPartCount);
  for (std::size_t i = 0; i < kPartCount; ++i) {
    const PartSpec spec = part_spec(link, static_cast<Part>(i));
    INFO(spec.name);
    REQUIRE(db().messages.count(spec.id) == 1);
    const dbc::Message& m = db().messages.at(spec.id);
    CHECK(m.name == spec.name);
    CHECK(m.len == spec.len);
    CHECK(m.fd == spec.fd);
    if (spec.profile == Profile::None) {
      CHECK(m.data_id == -1);
      continue;
    }
    CHECK(m.data_id == spec.data_id);
    const dbc::Signal& crc = m.signal("CRC");
    const dbc::Signal& counter = m.signal("Counter");
    CHECK(crc.start == 0);
    CHECK(crc.length == (spec.profile == Profile::Crc8 ? 8 : 16));
    CHECK(counter.start == crc.length);
    CHECK((1 << counter.length) == counter_modulus(spec.profile));
  }
}

TEST_CASE("DBC signals fit their frames and do not overlap") {
  for (const auto& [id, m] : db().messages) {
    std::vector<int> owner(m.len * 8, -1);
    for (std::size_t k = 0; k < m.signals.size(); ++k) {
      const dbc::Signal& s = m.signals[k];
      INFO(m.name << "." << s.name);
      REQUIRE(s.start + s.length <= m.len * 8);
      for (int b = s.start; b < s.start + s.length; ++b) {
        CHECK(owner[b] == -1);
        owner[b] = static_cast<int>(k);
      }
      CHECK(s.min <= s.max);
    }
  }
}

TEST_CASE("Codec-encoded frames decode with the DBC to the values encoded") {
  std::mt19937 rng(21);
  for (Bus bus : {Bus::Fd, Bus::Classic}) {
    const Link link{bus, 1, 2};
    TxState tx{};
    for (int t = 0; t < 300; ++t) {
      const Sample s = random_sample(rng, bus);
      const std::uint8_t sync = static_cast<std::uint8_t>(1 + t % 240);
      Decoded want{s.sp, s.fb, s.ft, s.st, s.cmd, s.emcy, NmtState::Operational, sync};
      for (const Frame& f : encode_all(link, s, tx, sync)) {
        const dbc::Message& m = db().messages.at(f.id);
        const Part part = part_for_id(link, f.id);
        INFO(m.name);
        CHECK(f.len == m.len);
        const auto b = bindings(part);
        for (const dbc::Signal& sig : m.signals) {
          INFO(sig.name);
          if (is_quaternion_signal(sig.name)) continue;
          if (is_e2e_signal(m, sig.name)) continue;
          REQUIRE(b.count(sig.name) == 1);
          const double expected = b.at(sig.name)(want);
          const double got = dbc::physical(f.data, sig);
          CHECK(std::fabs(got - expected) <= sig.factor / 2 + 4 * kEps * std::fabs(expected));
        }
        double q[4];
        if (dbc_quaternion(m, f, q)) CHECK(angle(q, decoded_quaternion(part, want)) <= 1e-4);
        if (m.data_id >= 0) {
          CHECK(dbc::raw(f.data, m.signal("CRC")) == dbc_crc(m, f));
          const unsigned modulus = 1u << m.signal("Counter").length;
          CHECK(dbc::raw(f.data, m.signal("Counter")) == static_cast<unsigned>(t) % modulus);
        }
      }
    }
  }
}

namespace {

// A frame built from the DBC alone: random physical values within each signal's range (a random
// unit quaternion for the orientation signals), then the counter and the CRC.
Frame dbc_frame(std::mt19937& rng, const dbc::Message& m, unsigned counter, double* q) {
  Frame f{};
  f.id = m.id;
  f.len = static_cast<std::uint8_t>(m.len);
  f.flags = m.fd ? kFlagFd | kFlagBrs : 0;
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> g(0, 1);
  for (int i = 0; i < 4; ++i) q[i] = g(rng);
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (int i = 0; i < 4; ++i) q[i] /= n;
  for (const dbc::Signal& s : m.signals) {
    if (is_quaternion_signal(s.name) || is_e2e_signal(m, s.name)) continue;
    double v = s.min + (s.max - s.min) * u(rng);
    if (s.factor == 1) v = std::floor(v + 0.5);  // an integer signal: any raw value in range
    dbc::set_physical(f.data, s, v);
  }
  if (m.has("QW")) {
    const char* names[] = {"QW", "QX", "QY", "QZ"};
    for (int i = 0; i < 4; ++i) dbc::set_physical(f.data, m.signal(names[i]), q[i]);
  } else if (m.has("QDropped")) {  // smallest three, per the DBC comment
    int big = 0;
    for (int i = 1; i < 4; ++i)
      if (std::fabs(q[i]) > std::fabs(q[big])) big = i;
    if (q[big] < 0)
      for (int i = 0; i < 4; ++i) q[i] = -q[i];
    dbc::set_raw(f.data, m.signal("QDropped"), static_cast<std::uint64_t>(big));
    const char* names[] = {"QA", "QB", "QC"};
    for (int i = 0, k = 0; i < 4; ++i)
      if (i != big) dbc::set_physical(f.data, m.signal(names[k++]), q[i]);
  }
  if (m.data_id >= 0) {
    dbc::set_raw(f.data, m.signal("Counter"), counter);
    dbc::set_raw(f.data, m.signal("CRC"), dbc_crc(m, f));
  } else if (m.name == "Sync") {
    f.data[0] = static_cast<std::uint8_t>(1 + counter % 240);
  }
  return f;
}

}  // namespace

TEST_CASE("DBC-encoded frames pass the E2E check and decode with the codec to the DBC's values") {
  std::mt19937 rng(34);
  for (std::size_t i = 0; i < kPartCount; ++i) {
    const Part part = static_cast<Part>(i);
    const Link link = link_for(part);
    const dbc::Message& m = db().messages.at(part_spec(link, part).id);
    INFO(m.name);
    Receiver rx{};
    REQUIRE(receiver_init(rx, link, receiver_of(part), 1) == CodecError::Ok);
    const auto b = bindings(part);
    for (unsigned t = 0; t < 400; ++t) {
      double q[4];
      const Frame f = dbc_frame(rng, m, t, q);
      Part got = Part::Count_;
      REQUIRE(receive(rx, f, &got) == RxResult::Ok);
      CHECK(got == part);
      Decoded d{};
      REQUIRE(decode_any(link, part, f, d) == CodecError::Ok);
      for (const dbc::Signal& sig : m.signals) {
        INFO(sig.name);
        if (is_quaternion_signal(sig.name) || is_e2e_signal(m, sig.name)) continue;
        const double want = dbc::physical(f.data, sig);
        CHECK(std::fabs(b.at(sig.name)(d) - want) <= 4 * kEps * std::max(1.0, std::fabs(want)));
      }
      if (m.has("QW") || m.has("QDropped")) CHECK(angle(q, decoded_quaternion(part, d)) <= 1e-4);
    }
  }
}

TEST_CASE("The codec's ranges are the DBC's: its maximum encodes, one step beyond is refused") {
  // Each scaled signal of the setpoint and the features, by the codec field it fills.
  struct Probe {
    const char* message;
    const char* signal;
    std::function<void(SetpointMsg&, FeaturesMsg&, real)> set;
  };
  const std::vector<Probe> probes = {
      {"SetpointFd", "PosY", [](SetpointMsg& s, FeaturesMsg&, real v) { s.position[1] = v; }},
      {"SetpointFd", "VelZ", [](SetpointMsg& s, FeaturesMsg&, real v) { s.velocity[2] = v; }},
      {"SetpointFd", "AngVelX",
       [](SetpointMsg& s, FeaturesMsg&, real v) { s.angular_velocity[0] = v; }},
      {"SetpointPosition", "PosX", [](SetpointMsg& s, FeaturesMsg&, real v) { s.position[0] = v; }},
      {"SetpointVelocity", "VelY", [](SetpointMsg& s, FeaturesMsg&, real v) { s.velocity[1] = v; }},
      {"SetpointAngularVelocity", "AngVelZ",
       [](SetpointMsg& s, FeaturesMsg&, real v) { s.angular_velocity[2] = v; }},
      {"FeaturesFd", "Value2", [](SetpointMsg&, FeaturesMsg& f, real v) { f.values[2] = v; }},
  };
  for (const Probe& p : probes) {
    const dbc::Message& m = db().by_name(p.message);
    const dbc::Signal& s = m.signal(p.signal);
    INFO(p.message << "." << p.signal);
    const Link link{m.fd ? Bus::Fd : Bus::Classic, 1, 2};
    auto encode = [&](double v) {
      SetpointMsg sp{};
      sp.quaternion[0] = 1;
      FeaturesMsg ft{};
      p.set(sp, ft, static_cast<real>(v));
      TxState tx{};
      FrameSet set{};
      return std::string(p.message).rfind("Features", 0) == 0 ? encode_features(link, ft, tx, set)
                                                              : encode_setpoint(link, sp, tx, set);
    };
    CHECK(encode(s.max) == CodecError::Ok);
    CHECK(encode(s.min) == CodecError::Ok);
    CHECK(encode(s.max + s.factor) == CodecError::OutOfRange);
    CHECK(encode(s.min - s.factor) == CodecError::OutOfRange);
  }
}

TEST_CASE("The DBC reader rejects a malformed signal line, naming the line") {
  const std::string path =
      (std::filesystem::temp_directory_path() /
       ("btdmp_can_bad_" + std::to_string(::getpid()) + ".dbc"))
          .string();  // per process: the float and double suites may run at once
  {
    std::ofstream out(path);
    out << "BO_ 385 Command: 8 Master\n SG_ CRC : 0|8@1+ (1,0) [0|255] \"\" Controller\n"
           " SG_ Counter : 8|x@1+ (1,0) [0|15] \"\" Controller\n";
  }
  CHECK_THROWS_WITH(dbc::parse(path), Catch::Contains(".dbc:3: malformed SG_"));
  std::filesystem::remove(path);
}
