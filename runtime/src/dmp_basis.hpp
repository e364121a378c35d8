// The DMP's basis window and weighted basis sum (internal; see docs/dmp.md, §Bases: truncation
// and the window). Inline: dmp_step runs them every control cycle.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "dmp_exp.hpp"

namespace btdmp::rt::detail {

// In reach: the phase is above the centre or within h (s - c)^2 <= kDmpBasisCutoff of it.
inline bool reached(real s, real c, real h) {
  const real d = s - c;
  return s <= c || h * d * d <= kDmpBasisCutoff;
}

// Left for good: the phase is below the centre and out of reach (s only decreases).
inline bool left_behind(real s, real c, real h) {
  const real d = c - s;
  return s < c && h * d * d > kDmpBasisCutoff;
}

// Bases enter in index order iff their upper reach c_i + sqrt(B / h_i) is non-increasing.
inline bool reach_monotone(const real* c, const real* h, std::uint16_t n) {
  real prev = c[0] + std::sqrt(kDmpBasisCutoff / h[0]);
  for (std::uint16_t i = 1; i < n; ++i) {
    const real upper = c[i] + std::sqrt(kDmpBasisCutoff / h[i]);
    if (upper > prev) {
      return false;
    }
    prev = upper;
  }
  return true;
}

// Moves [basis_lo, basis_hi) with the phase. Keeps at least one basis so the average is defined.
inline void update_window(DmpState& st, real s) {
  const std::uint16_t n = st.spec->n_basis;
  std::uint16_t hi = st.basis_hi;
  while (hi < n && reached(s, st.centres[hi], st.widths[hi])) {
    ++hi;
  }
  if (hi == 0) {
    hi = 1;
  }
  std::uint16_t lo = st.basis_lo;
  while (lo + 1 < hi && left_behind(s, st.centres[lo], st.widths[lo])) {
    ++lo;
  }
  st.basis_lo = lo;
  st.basis_hi = hi;
}

inline real basis_q(real s, real c, real h) {
  const real d = s - c;
  return h * d * d;
}

// psi~_j = exp(q_min - q_j) of the squared distances q in buf[0..count) (zero beyond the cutoff)
// and dims[d].acc = sum_j w_d[j] psi~_j for six dimensions (a 3-D position and the orientation,
// the common pose), in one pass over a window of one chunk: each psi~ is used while in a register
// and the loop overhead paid once (accumulate 685 -> 638 instructions on the learned scoop model,
// callgrind). Returns sum_j psi~_j. Every sum adds in the same order as the general loop
// (relative_gaussians, then dots): the results are the same bit for bit. The sums are an array
// and psi~ is selected, not branched around: g++ then adds the six in pairs (SSE2); always
// inline, as g++ otherwise calls it out of line (more instructions, not fewer).
[[gnu::always_inline]] inline real gaussian_dots6(DmpDim* dims, const real* w, std::uint32_t stride,
                                                  const real* q, std::uint32_t count, real q_min) {
  const real* w1 = w + stride;
  const real* w2 = w1 + stride;
  const real* w3 = w2 + stride;
  const real* w4 = w3 + stride;
  const real* w5 = w4 + stride;
  real sum = 0;
  real a[6] = {0, 0, 0, 0, 0, 0};
  for (std::uint32_t j = 0; j < count; ++j) {
    const real rel = q[j] - q_min;
    const real e = exp_neg(rel < kDmpBasisCutoff ? rel : kDmpBasisCutoff);
    const real p = rel <= kDmpBasisCutoff ? e : real(0);
    sum += p;
    a[0] += w[j] * p;
    a[1] += w1[j] * p;
    a[2] += w2[j] * p;
    a[3] += w3[j] * p;
    a[4] += w4[j] * p;
    a[5] += w5[j] * p;
  }
  for (int d = 0; d < 6; ++d) dims[d].acc = a[d];
  return sum;
}

// dims[d].acc += sum_j w_d[j] psi[j] for every dimension; three dimensions share each psi load.
inline void dots(DmpDim* dims, std::uint8_t dim_count, const real* w, std::uint32_t stride,
                 const real* psi, std::uint32_t count) {
  std::uint8_t d = 0;
  for (; d + 3 <= dim_count; d = static_cast<std::uint8_t>(d + 3), w += std::size_t{3} * stride) {
    const real* w1 = w + stride;
    const real* w2 = w1 + stride;
    real a0 = 0;
    real a1 = 0;
    real a2 = 0;
    for (std::uint32_t j = 0; j < count; ++j) {
      const real p = psi[j];
      a0 += w[j] * p;
      a1 += w1[j] * p;
      a2 += w2[j] * p;
    }
    dims[d].acc += a0;
    dims[d + 1].acc += a1;
    dims[d + 2].acc += a2;
  }
  for (; d < dim_count; ++d, w += stride) {
    real a = 0;
    for (std::uint32_t j = 0; j < count; ++j) {
      a += w[j] * psi[j];
    }
    dims[d].acc += a;
  }
}

// Replaces the squared distances q in buf[0..count) by psi~ = exp(q_min - q), zero beyond the
// cutoff; returns their sum.
inline real relative_gaussians(real* buf, std::uint32_t count, real q_min) {
  real sum = 0;
  for (std::uint32_t j = 0; j < count; ++j) {
    const real rel = buf[j] - q_min;
    const real e = exp_neg(rel < kDmpBasisCutoff ? rel : kDmpBasisCutoff);
    buf[j] = rel <= kDmpBasisCutoff ? e : real(0);
    sum += buf[j];
  }
  return sum;
}

// Sets dims[d].acc = sum_i w_di psi~_i over the window and returns 1 / sum_i psi~_i, where
// psi~_i = exp(q_min - q_i), q_i = h_i (s - c_i)^2: each Gaussian relative to the largest one in
// reach, so the ratio never underflows and the sum is >= 1. Bases with q_i - q_min > cutoff count
// as zero. A window longer than one chunk (wide layouts, see dmp_window_bound) is handled chunk by
// chunk, recomputing q beyond the first chunk. Six dimensions in one chunk take gaussian_dots6;
// every other case shares one chunk loop that adds to zeroed sums (0 + a is a), so the M4 holds two
// copies of the exponentials and dot products, not three (flash).
inline real accumulate(DmpState& st, real s) {
  constexpr std::uint32_t kChunk = 32;
  const std::uint32_t lo = st.basis_lo;
  const std::uint32_t count = static_cast<std::uint32_t>(st.basis_hi) - lo;
  const real* c = st.centres + lo;
  const real* h = st.widths + lo;
  const real* w = st.weights + lo;
  const std::uint32_t n = st.spec->n_basis;
  real buf[kChunk];
  real q_min = basis_q(s, c[0], h[0]);
  const std::uint32_t first_chunk = count < kChunk ? count : kChunk;
  for (std::uint32_t j = 0; j < first_chunk; ++j) {
    buf[j] = basis_q(s, c[j], h[j]);
    // Ties pick equal values (q is never NaN or -0): written so that x86's minsd works in place.
    q_min = q_min < buf[j] ? q_min : buf[j];
  }
  for (std::uint32_t j = kChunk; j < count; ++j) {
    const real q = basis_q(s, c[j], h[j]);
    q_min = q_min < q ? q_min : q;
  }
  if (count <= kChunk && st.dim_count == 6) {
    return kOne / gaussian_dots6(st.dims, w, n, buf, count, q_min);
  }
  for (std::uint8_t d = 0; d < st.dim_count; ++d) {
    st.dims[d].acc = 0;
  }
  real sum = 0;
  for (std::uint32_t first = 0; first < count; first += kChunk) {
    const std::uint32_t m = count - first < kChunk ? count - first : kChunk;
    for (std::uint32_t j = 0; first > 0 && j < m; ++j) {
      buf[j] = basis_q(s, c[first + j], h[first + j]);
    }
    sum += relative_gaussians(buf, m, q_min);
    dots(st.dims, st.dim_count, w + first, n, buf, m);
  }
  return kOne / sum;
}

// Input samples u = f(s) - (g - y0) s of every dimension at phase s (after accumulate).
inline real input(const DmpDim& dim, real s, real inv_sum) {
  return s * (dim.acc * inv_sum + dim.start_offset);
}

}  // namespace btdmp::rt::detail
