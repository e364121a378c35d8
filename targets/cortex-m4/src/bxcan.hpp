// STM32F4 bxCAN at register level (RM0390 chapter 30), no vendor HAL. Templated on the register
// access so that the same code runs on the target (Mmio: volatile loads and stores at 0x40006400)
// and on the host against a simulated register block (tests/cortex-m4/bxcan_sim.hpp).
// bxCAN is classic CAN 2.0: the link must be Bus::Classic.
#pragma once

#include <cstdint>

#include "btdmp/rt/can.hpp"
#include "can_port.hpp"

namespace btdmp::fw::bxcan {

// Register offsets (RM0390 30.9.5).
enum Reg : std::uint32_t {
  MCR = 0x000,
  MSR = 0x004,
  TSR = 0x008,
  RF0R = 0x00C,
  RF1R = 0x010,
  IER = 0x014,
  ESR = 0x018,
  BTR = 0x01C,
  TI0R = 0x180,  // TX mailbox m: TIxR 0x180 + 0x10 m, then TDTxR, TDLxR, TDHxR
  RI0R = 0x1B0,  // RX FIFO f: RIxR 0x1B0 + 0x10 f, then RDTxR, RDLxR, RDHxR
  FMR = 0x200,
  FM1R = 0x204,
  FS1R = 0x20C,
  FFA1R = 0x214,
  FA1R = 0x21C,
  F0R1 = 0x240,  // filter bank b: FbR1 0x240 + 8 b, FbR2 + 4
};
inline constexpr std::uint32_t kMcrInrq = 1u << 0;
inline constexpr std::uint32_t kMcrSleep = 1u << 1;
inline constexpr std::uint32_t kMcrTxfp = 1u << 2;
inline constexpr std::uint32_t kMcrRflm = 1u << 3;
inline constexpr std::uint32_t kMcrNart = 1u << 4;
inline constexpr std::uint32_t kMcrAbom = 1u << 6;
inline constexpr std::uint32_t kMsrInak = 1u << 0;
inline constexpr std::uint32_t kMsrSlak = 1u << 1;
inline constexpr std::uint32_t kTsrTme0 = 1u << 26;
inline constexpr std::uint32_t kRfFmp = 3u;
inline constexpr std::uint32_t kRfFull = 1u << 3;
inline constexpr std::uint32_t kRfFovr = 1u << 4;
inline constexpr std::uint32_t kRfRfom = 1u << 5;
inline constexpr std::uint32_t kEsrEwgf = 1u << 0;
inline constexpr std::uint32_t kEsrEpvf = 1u << 1;
inline constexpr std::uint32_t kEsrBoff = 1u << 2;
inline constexpr std::uint32_t kTirTxrq = 1u << 0;
inline constexpr std::uint32_t kFmrFinit = 1u << 0;
constexpr int kFilterBanks = 28;

// 1 Mbit/s from the 42 MHz APB1 clock: prescaler 3 gives 14 MHz, 14 time quanta per bit:
// sync 1 + BS1 11 + BS2 2, sample point at 12/14 = 85.7 % (CiA 301 recommends 87.5 % at
// 1 Mbit/s; 14 quanta cannot make it exactly), SJW 1.
struct Timing {
  std::uint32_t prescaler = 3, bs1 = 11, bs2 = 2, sjw = 1;
};
constexpr std::uint32_t btr_of(const Timing& t) {
  return (t.sjw - 1) << 24 | (t.bs2 - 1) << 20 | (t.bs1 - 1) << 16 | (t.prescaler - 1);
}
static_assert(btr_of(Timing{}) == 0x001A0002);
static_assert(42'000'000 / (3 * (1 + 11 + 2)) == 1'000'000, "1 Mbit/s at 42 MHz");

// The frames the controller receives (rt::can::receiver_init, Role::Controller), classic bus.
// SYNC and the command go to FIFO 0 (read first), the cyclic and CANopen frames to FIFO 1.
struct FilterId {
  std::uint16_t id;
  std::uint8_t fifo;
};
constexpr int kReceiveIds = 7;
inline void receive_set(const rt::can::Link& link, FilterId (&out)[kReceiveIds]) {
  using rt::can::Part;
  const Part parts[kReceiveIds] = {Part::Sync,
                                   Part::Command,
                                   Part::FeedbackPosition,
                                   Part::FeedbackOrientation,
                                   Part::FeaturesClassic,
                                   Part::HeartbeatArm,
                                   Part::EmcyArm};
  for (int i = 0; i < kReceiveIds; ++i)
    out[i] =
        FilterId{rt::can::part_spec(link, parts[i]).id, static_cast<std::uint8_t>(i < 2 ? 0 : 1)};
}

struct Counters {
  std::uint32_t fifo_overruns = 0;
};

// Bounded wait for a status bit (11 recessive bits at 1 Mbit/s are 11 us; the bound is far
// beyond that, so reaching it means the peripheral is not clocked or the bus stuck dominant).
template <class Io>
bool wait_bits(Io& io, Reg reg, std::uint32_t mask, std::uint32_t want) {
  for (std::uint32_t i = 0; i < 1'000'000; ++i)
    if ((io.read(reg) & mask) == want) return true;
  return false;
}

// Init mode, bit timing, automatic bus-off recovery, TX priority by identifier (TXFP = 0: an
// e-stop command wins over cyclic frames queued before it), automatic retransmission, FIFO
// overrun keeps the older frames (RFLM = 0 overwrites the last one: the newest is kept), the
// receive set as 32-bit list filters, normal mode.
template <class Io>
bool init(Io& io, const rt::can::Link& link, const Timing& timing = Timing{}) {
  if (link.bus != rt::can::Bus::Classic) return false;
  io.write(MCR, (io.read(MCR) & ~kMcrSleep) | kMcrInrq);
  if (!wait_bits(io, MSR, kMsrInak | kMsrSlak, kMsrInak)) return false;
  io.write(MCR, kMcrInrq | kMcrAbom);
  io.write(BTR, btr_of(timing));
  FilterId ids[kReceiveIds];
  receive_set(link, ids);
  io.write(FMR, io.read(FMR) | kFmrFinit);
  std::uint32_t list = 0, scale = 0, fifo1 = 0, active = 0;
  for (int b = 0; b < (kReceiveIds + 1) / 2; ++b) {
    // Two ids per bank: FbR1 and FbR2, each STID in bits 31:21 (IDE = RTR = 0).
    const FilterId& a = ids[2 * b];
    const FilterId& c = 2 * b + 1 < kReceiveIds ? ids[2 * b + 1] : a;
    io.write(static_cast<Reg>(F0R1 + 8 * b), std::uint32_t{a.id} << 21);
    io.write(static_cast<Reg>(F0R1 + 8 * b + 4), std::uint32_t{c.id} << 21);
    list |= 1u << b;
    scale |= 1u << b;
    if (a.fifo == 1) fifo1 |= 1u << b;
    active |= 1u << b;
  }
  io.write(FM1R, list);
  io.write(FS1R, scale);
  io.write(FFA1R, fifo1);
  io.write(FA1R, active);
  io.write(FMR, io.read(FMR) & ~kFmrFinit);
  io.write(MCR, kMcrAbom);  // leave init: synchronises on 11 recessive bits
  return wait_bits(io, MSR, kMsrInak, 0);
}

// Paired ids share a bank, so both must go to the same FIFO: the pairs are (SYNC, Command),
// (FeedbackPosition, FeedbackOrientation), (FeaturesClassic, HeartbeatArm), (EmcyArm, EmcyArm).

// Queues a frame in an empty mailbox; false when all three are pending.
template <class Io>
bool send(Io& io, const rt::can::Frame& f) {
  if (f.len > 8 || (f.flags & (rt::can::kFlagFd | rt::can::kFlagExtended)) || f.id > 0x7FF)
    return false;
  const std::uint32_t tsr = io.read(TSR);
  int box = -1;
  for (int m = 0; m < 3 && box < 0; ++m)
    if (tsr & (kTsrTme0 << m)) box = m;
  if (box < 0) return false;
  const auto base = static_cast<std::uint32_t>(TI0R + 0x10 * box);
  std::uint32_t lo = 0, hi = 0;
  for (int i = 0; i < f.len; ++i) {
    if (i < 4)
      lo |= std::uint32_t{f.data[i]} << (8 * i);
    else
      hi |= std::uint32_t{f.data[i]} << (8 * (i - 4));
  }
  io.write(static_cast<Reg>(base + 4), f.len);
  io.write(static_cast<Reg>(base + 8), lo);
  io.write(static_cast<Reg>(base + 12), hi);
  io.write(static_cast<Reg>(base), f.id << 21 | kTirTxrq);
  return true;
}

// The next frame from FIFO 0, else FIFO 1; counts and clears FIFO overruns.
template <class Io>
bool receive(Io& io, rt::can::Frame& f, Counters& counters) {
  for (int fifo = 0; fifo < 2; ++fifo) {
    const Reg rf = fifo == 0 ? RF0R : RF1R;
    const std::uint32_t r = io.read(rf);
    if (r & kRfFovr) {
      ++counters.fifo_overruns;
      io.write(rf, kRfFovr);  // rc_w1
    }
    if ((r & kRfFmp) == 0) continue;
    const auto base = static_cast<std::uint32_t>(RI0R + 0x10 * fifo);
    const std::uint32_t rir = io.read(static_cast<Reg>(base));
    const std::uint32_t rdtr = io.read(static_cast<Reg>(base + 4));
    const std::uint32_t lo = io.read(static_cast<Reg>(base + 8));
    const std::uint32_t hi = io.read(static_cast<Reg>(base + 12));
    io.write(rf, kRfRfom);  // release the output mailbox
    f = rt::can::Frame{};
    f.id = rir >> 21;
    if (rir & (1u << 2)) f.flags = rt::can::kFlagExtended;  // IDE: the filters pass none
    f.len = static_cast<std::uint8_t>(rdtr & 0xF) > 8 ? 8 : static_cast<std::uint8_t>(rdtr & 0xF);
    for (int i = 0; i < f.len; ++i)
      f.data[i] = static_cast<std::uint8_t>((i < 4 ? lo >> (8 * i) : hi >> (8 * (i - 4))) & 0xFF);
    return true;
  }
  return false;
}

struct Status {
  std::uint8_t tec, rec;
  bool error_passive, bus_off;
};
template <class Io>
Status status(Io& io) {
  const std::uint32_t esr = io.read(ESR);
  return Status{static_cast<std::uint8_t>(esr >> 16), static_cast<std::uint8_t>(esr >> 24),
                (esr & kEsrEpvf) != 0, (esr & kEsrBoff) != 0};
}

// The port's status (can_port.hpp): ESR's counters and state, and the FIFO overruns counted.
template <class Io>
PortStatus port_status(Io& io, const Counters& counters) {
  const Status s = status(io);
  PortStatus p;
  p.has_error_counters = true;
  p.tec = s.tec;
  p.rec = s.rec;
  p.error_passive = s.error_passive;
  p.bus_off = s.bus_off;
  p.rx_overruns = counters.fifo_overruns;
  return p;
}

}  // namespace btdmp::fw::bxcan
