// The bounded exponential e^-r of the DMP (internal): the phase s = e^-(alpha t / tau) in closed
// form and every basis Gaussian use it, so it is inline.
#pragma once

#include <bit>

#include "dmp_internal.hpp"

namespace btdmp::rt::detail {

// e^-r on the bounded range the bases need (see §Bases / Exponential): r = k ln2/64 + f with |f| <=
// ln2/128, e^-r = 2^-(k/64) e^-f, 2^-(k/64) = 2^-(k>>6) * table[k & 63], e^-f by a short Taylor
// polynomial. Inline and branch-free; std::exp costs ~49 instructions a call, this ~25.

inline constexpr bool kFloat = sizeof(real) == sizeof(float);
// 2^(-j/64), j = 0..63, correctly rounded to double (mpmath, 200 bits).
inline constexpr real kExp2Table[64] = {
    real(0x1.0000000000000p+0), real(0x1.fa7c1819e90d8p-1), real(0x1.f50765b6e4540p-1),
    real(0x1.efa1bee615a27p-1), real(0x1.ea4afa2a490dap-1), real(0x1.e502ee78b3ff6p-1),
    real(0x1.dfc97337b9b5fp-1), real(0x1.da9e603db3285p-1), real(0x1.d5818dcfba487p-1),
    real(0x1.d072d4a07897cp-1), real(0x1.cb720dcef9069p-1), real(0x1.c67f12e57d14bp-1),
    real(0x1.c199bdd85529cp-1), real(0x1.bcc1e904bc1d2p-1), real(0x1.b7f76f2fb5e47p-1),
    real(0x1.b33a2b84f15fbp-1), real(0x1.ae89f995ad3adp-1), real(0x1.a9e6b5579fdbfp-1),
    real(0x1.a5503b23e255dp-1), real(0x1.a0c667b5de565p-1), real(0x1.9c49182a3f090p-1),
    real(0x1.97d829fde4e50p-1), real(0x1.93737b0cdc5e5p-1), real(0x1.8f1ae99157736p-1),
    real(0x1.8ace5422aa0dbp-1), real(0x1.868d99b4492edp-1), real(0x1.82589994cce13p-1),
    real(0x1.7e2f336cf4e62p-1), real(0x1.7a11473eb0187p-1), real(0x1.75feb564267c9p-1),
    real(0x1.71f75e8ec5f74p-1), real(0x1.6dfb23c651a2fp-1), real(0x1.6a09e667f3bcdp-1),
    real(0x1.6623882552225p-1), real(0x1.6247eb03a5585p-1), real(0x1.5e76f15ad2148p-1),
    real(0x1.5ab07dd485429p-1), real(0x1.56f4736b527dap-1), real(0x1.5342b569d4f82p-1),
    real(0x1.4f9b2769d2ca7p-1), real(0x1.4bfdad5362a27p-1), real(0x1.486a2b5c13cd0p-1),
    real(0x1.44e086061892dp-1), real(0x1.4160a21f72e2ap-1), real(0x1.3dea64c123422p-1),
    real(0x1.3a7db34e59ff7p-1), real(0x1.371a7373aa9cbp-1), real(0x1.33c08b26416ffp-1),
    real(0x1.306fe0a31b715p-1), real(0x1.2d285a6e4030bp-1), real(0x1.29e9df51fdee1p-1),
    real(0x1.26b4565e27cddp-1), real(0x1.2387a6e756238p-1), real(0x1.2063b88628cd6p-1),
    real(0x1.1d4873168b9aap-1), real(0x1.1a35beb6fcb75p-1), real(0x1.172b83c7d517bp-1),
    real(0x1.1429aaea92de0p-1), real(0x1.11301d0125b51p-1), real(0x1.0e3ec32d3d1a2p-1),
    real(0x1.0b5586cf9890fp-1), real(0x1.0874518759bc8p-1), real(0x1.059b0d3158574p-1),
    real(0x1.02c9a3e778061p-1),
};
inline constexpr real kInvStep = real(0x1.71547652b82fep+6);  // 64 / ln 2
// ln2/64 split so that k * kStepHi is exact for k < 4096 (Cody-Waite).
inline constexpr real kStepHi = kFloat ? real(0x1.62ep-7) : real(0x1.62e42fefa4000p-7);
inline constexpr real kStepLo = kFloat ? real(0x1.0bfbe8e7bcd5ep-21) : real(-0x1.8432a1b0e2634p-49);

// e^-r for 0 <= r <= kExpNegMax. Relative error: the Taylor truncation |f|^5/120 < 4e-14 (double;
// 1000 times below the basis cutoff), |f|^4/24 < 4e-11 (float), plus ~3 roundings.
inline constexpr real kExpNegMax = real(40);
static_assert(kExpNegMax * kInvStep < real(4000), "exp_neg's split needs k < 4096");
static_assert(kDmpBasisCutoff <= kExpNegMax, "the bases need exp_neg up to the cutoff");

inline constexpr int kMantissaBits = kFloat ? 23 : 52;
// Adding 1.5 * 2^mantissa rounds to an integer held in the low mantissa bits.
inline constexpr real kRoundMagic = kFloat ? real(0x1.8p23) : real(0x1.8p52);

inline real exp_neg(real r) {
  const real t = r * kInvStep + kRoundMagic;
  const real kr = t - kRoundMagic;  // k = round(r * 64 / ln2)
  const Bits k = std::bit_cast<Bits>(t);
  const real g = (kr * kStepHi - r) + kr * kStepLo;  // -f, |f| <= ln2/128
  real p = 0;                                        // e^g
  if constexpr (kFloat) {
    p = kOne + g * (kOne + g * (kHalf + g * real(1.0 / 6)));
  } else {
    p = kOne + g * (kOne + g * (kHalf + g * (real(1.0 / 6) + g * real(1.0 / 24))));
  }
  // 2^-(k/64) = table[k & 63] * 2^-(k >> 6): subtract from the table entry's exponent field.
  const Bits scaled = std::bit_cast<Bits>(kExp2Table[k & 63u]) - ((k >> 6) << kMantissaBits);
  return p * std::bit_cast<real>(scaled);
}

}  // namespace btdmp::rt::detail
