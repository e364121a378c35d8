// Tracker-noise smoothing of a demonstration before its DMPs are fitted (docs/learning.md,
// "Smoothing"): a quadratic Savitzky-Golay filter whose half window is chosen per recording by
// Stein's unbiased risk estimate, from the noise the learner estimates (estimate_noise_floor),
// so that a clean recording is left (nearly) as it is and a noisy one is smoothed as much as its
// motion allows.
#pragma once

#include <cstddef>
#include <vector>

#include "btdmp/learn/demo.hpp"

namespace btdmp::learn {

struct SmoothOptions {
  bool enabled = true;
  // Largest half window considered, in samples (the window is 2 h + 1 samples).
  int max_half_window = 200;
  // The search stops after this many half windows in a row without a lower risk.
  int patience = 8;
};

// Each column (positions; quaternion components, sign-continuous, renormalised after) replaced
// by its local quadratic least-squares fit over samples i-k..i+k, k = min(h, i, n-1-i): the
// window shrinks symmetrically at the ends, so the first and last samples stay as recorded.
// h = 0 returns the series unchanged. Sample times are taken as uniform (the learner resamples
// non-uniform ones first).
PoseSeries smooth_pose(const PoseSeries& series, int half_window);

struct SmoothChoice {
  int half_window = 0;  // 0 = not smoothed
  // Stein's unbiased risk estimate of the mean squared error per sample (in the DTW point space
  // of pose_points, metres squared) for each h tried, from h = 0.
  std::vector<double> risk;
};

// The half window of least estimated risk. Per column c with noise sigma_c (from third
// differences, estimate_noise_floor) and the linear smoother S_h, SURE(h) = |y - S_h y|^2 +
// 2 sigma_c^2 trace(S_h) - n sigma_c^2, summed over the columns with the DTW's weights
// (orientation_weight per radian), is an unbiased estimate of |S_h y - y_true|^2 for white
// noise. h = 0 (no smoothing) has risk n sum sigma_c^2.
SmoothChoice choose_smoothing(const PoseSeries& series, double orientation_weight,
                              const SmoothOptions& options = {});

}  // namespace btdmp::learn
