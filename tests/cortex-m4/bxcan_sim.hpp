// A bxCAN register block that behaves as RM0390 chapter 30 describes, for the driver's host
// tests: init/normal mode handshake, filter banks in 32-bit list and mask mode with the FIFO
// assignment, three TX mailboxes sent by identifier priority (TXFP = 0) or request order
// (TXFP = 1), two 3-deep RX FIFOs with FULL, FOVR and RFLM, and the error counters with
// error-passive, bus-off and the automatic recovery (ABOM: 128 x 11 recessive bits).
// 16-bit filter scale is not modelled (the driver uses none).
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <optional>

#include "../../targets/cortex-m4/src/bxcan.hpp"

namespace sim {

using namespace btdmp::fw::bxcan;
using btdmp::rt::can::Frame;

class BxCanSim {
 public:
  std::uint32_t read(Reg r) {
    switch (r) {
      case MSR:
        return msr_;
      case TSR: {
        std::uint32_t v = tsr_flags_;
        for (int m = 0; m < 3; ++m)
          if (!box_[m].pending) v |= kTsrTme0 << m;
        return v;
      }
      case RF0R:
      case RF1R: {
        const Fifo& f = fifo_[r == RF0R ? 0 : 1];
        return static_cast<std::uint32_t>(f.frames.size()) | (f.frames.size() == 3 ? kRfFull : 0) |
               (f.overrun ? kRfFovr : 0);
      }
      case ESR:
        return std::uint32_t{rec_} << 24 | std::uint32_t{tec_ > 255 ? 255u : tec_} << 16 |
               (bus_off_ ? kEsrBoff : 0) | (tec_ > 127 || rec_ > 127 ? kEsrEpvf : 0) |
               (tec_ >= 96 || rec_ >= 96 ? kEsrEwgf : 0);
      default:
        break;
    }
    if (r >= RI0R && r < RI0R + 0x20) {  // the FIFO's output mailbox: its oldest frame
      const Fifo& f = fifo_[(r - RI0R) / 0x10];
      if (f.frames.empty()) return 0;
      const Frame& fr = f.frames.front();
      switch ((r - RI0R) % 0x10) {
        case 0:
          return fr.id << 21;
        case 4:
          return fr.len;
        case 8:
          return word(fr, 0);
        default:
          return word(fr, 4);
      }
    }
    return regs_[r];
  }

  void write(Reg r, std::uint32_t v) {
    if (r == MCR) {
      // INRQ: init mode (INAK) at once, as after 11 recessive bits; leaving it likewise. SLEEP
      // without INRQ: sleep (SLAK). Leaving init while bus-off without ABOM starts the recovery.
      if (v & kMcrInrq)
        msr_ = kMsrInak;
      else if (v & kMcrSleep)
        msr_ = kMsrSlak;
      else
        msr_ = 0;
      regs_[r] = v;
      return;
    }
    if (r == RF0R || r == RF1R) {
      Fifo& f = fifo_[r == RF0R ? 0 : 1];
      if (v & kRfFovr) f.overrun = false;
      if ((v & kRfRfom) && !f.frames.empty()) f.frames.pop_front();
      return;
    }
    if (r >= TI0R && r < TI0R + 0x30 && (r - TI0R) % 0x10 == 0 && (v & kTirTxrq)) {
      const int m = static_cast<int>((r - TI0R) / 0x10);
      if (box_[m].pending) return;  // TXRQ on a full mailbox: ignored (software error)
      box_[m] = Box{true, order_++};
    }
    if (r >= F0R1 && r < F0R1 + 8 * kFilterBanks && !(regs_[FMR] & kFmrFinit)) {
      const std::uint32_t bank = (r - F0R1) / 8;
      if (regs_[FA1R] & (1u << bank)) return;  // writable only in FINIT or while inactive
    }
    regs_[r] = v;
  }

  // The bus takes the highest-priority pending mailbox (lowest id; TXFP: oldest request) and
  // acknowledges it: TME set again, RQCP and TXOK for that mailbox. Nothing while bus-off or in
  // init mode.
  std::optional<Frame> transmit() {
    if (bus_off_ || (msr_ & kMsrInak)) return std::nullopt;
    int best = -1;
    for (int m = 0; m < 3; ++m) {
      if (!box_[m].pending) continue;
      if (best < 0) {
        best = m;
        continue;
      }
      const bool fifo = regs_[MCR] & kMcrTxfp;
      const bool better = fifo ? box_[m].order < box_[best].order
                               : (regs_[TI0R + 0x10 * m] >> 21) < (regs_[TI0R + 0x10 * best] >> 21);
      if (better) best = m;
    }
    if (best < 0) return std::nullopt;
    box_[best].pending = false;
    tsr_flags_ |= 0x3u << (8 * best);  // RQCPx, TXOKx
    if (tec_ > 0) --tec_;              // a successful transmission
    const std::uint32_t b = TI0R + 0x10 * best;
    Frame f{};
    f.id = regs_[b] >> 21;
    f.len = static_cast<std::uint8_t>(regs_[b + 4] & 0xF);
    for (int i = 0; i < f.len; ++i)
      f.data[i] = static_cast<std::uint8_t>(
          (i < 4 ? regs_[b + 8] >> (8 * i) : regs_[b + 12] >> (8 * (i - 4))));
    return f;
  }

  // A frame on the bus: through the filters into a FIFO. Returns the FIFO, or -1 when no
  // active filter matches (dropped). A fourth frame sets FOVR and is lost (RFLM = 1) or
  // overwrites the newest (RFLM = 0).
  int deliver(const Frame& f) {
    if (msr_ & kMsrInak || bus_off_) return -1;
    if (rec_ > 0) --rec_;
    if (regs_[FMR] & kFmrFinit) return -1;  // filters being set up: reception stopped
    const int bank = match(f.id);
    if (bank < 0) return -1;
    const int fi = (regs_[FFA1R] >> bank) & 1u;
    Fifo& q = fifo_[fi];
    if (q.frames.size() == 3) {
      q.overrun = true;
      if (regs_[MCR] & kMcrRflm) return fi;
      q.frames.back() = f;
      return fi;
    }
    q.frames.push_back(f);
    return fi;
  }

  // Errors as the fault confinement rules count them: a transmit error +8, a receive error +1;
  // TEC above 255 is bus-off.
  void transmit_error() {
    if (bus_off_) return;
    tec_ += 8;
    if (tec_ > 255) bus_off_ = true;
  }
  void receive_error() {
    if (rec_ < 255) ++rec_;
  }

  // Sequences of 11 recessive bits seen while bus-off: after 128 the node is error-active with
  // both counters 0 — automatically with ABOM, else only once software has left init mode after
  // requesting it (modelled as: ABOM clear, no recovery).
  void recessive_sequences(int n) {
    if (!bus_off_) return;
    seq_ += n;
    if (seq_ >= 128 && (regs_[MCR] & kMcrAbom)) {
      bus_off_ = false;
      tec_ = rec_ = 0;
      seq_ = 0;
    }
  }

  std::uint32_t reg(Reg r) const {
    auto it = regs_.find(r);
    return it == regs_.end() ? 0 : it->second;
  }
  bool in_init() const { return msr_ & kMsrInak; }

 private:
  struct Box {
    bool pending = false;
    std::uint64_t order = 0;
  };
  struct Fifo {
    std::deque<Frame> frames;
    bool overrun = false;
  };

  static std::uint32_t word(const Frame& f, int from) {
    std::uint32_t w = 0;
    for (int i = 0; i < 4 && from + i < f.len; ++i) w |= std::uint32_t{f.data[from + i]} << (8 * i);
    return w;
  }

  // RM0390 30.7.4: 32-bit list mode compares the whole identifier register with FbR1 and FbR2;
  // mask mode compares the bits set in FbR2 with FbR1. Lowest bank number wins (all 32-bit).
  int match(std::uint32_t id) {
    const std::uint32_t rir = id << 21;
    for (int b = 0; b < kFilterBanks; ++b) {
      if (!(regs_[FA1R] & (1u << b)) || !(regs_[FS1R] & (1u << b))) continue;
      const std::uint32_t r1 = regs_[F0R1 + 8 * b], r2 = regs_[F0R1 + 8 * b + 4];
      const bool list = regs_[FM1R] & (1u << b);
      if (list ? (rir == r1 || rir == r2) : ((rir ^ r1) & r2) == 0) return b;
    }
    return -1;
  }

  std::map<std::uint32_t, std::uint32_t> regs_;
  std::uint32_t msr_ = kMsrSlak;  // after reset: sleep mode
  std::uint32_t tsr_flags_ = 0;
  Box box_[3];
  std::uint64_t order_ = 0;
  Fifo fifo_[2];
  unsigned tec_ = 0, rec_ = 0;
  bool bus_off_ = false;
  int seq_ = 0;
};

}  // namespace sim
