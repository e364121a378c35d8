// Dynamic time warping between two point sequences (Euclidean point cost): exact DTW with an
// optional Sakoe-Chiba band and early abandoning, and FastDTW (Salvador & Chan 2007) with radius r.
// The score the learner uses and its normalisation are described in docs/learning.md.
#pragma once

#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace btdmp::learn {

// One point per row.
using Points = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

inline constexpr double kNoAbandon = std::numeric_limits<double>::infinity();

// Exact DTW: the minimum over warp paths of the summed Euclidean point costs. band > 0 restricts
// cells to |j - i (m-1)/(n-1)| <= band (widened to the slope if needed so a path exists).
// Returns +infinity exactly when the DTW exceeds abandon_above, and stops early once every cell of
// a row costs more than that (the final cost cannot be lower). a and b must have the same number
// of columns and at least one row each.
double dtw_exact(const Points& a, const Points& b, std::size_t band = 0,
                 double abandon_above = kNoAbandon);

struct WarpPath {
  std::vector<std::pair<std::size_t, std::size_t>> cells;  // (i, j) from (0, 0) to (n-1, m-1)
  double cost = 0;
};

// Exact DTW with its optimal warp path (full cost matrix; for small inputs and FastDTW's base).
WarpPath dtw_path(const Points& a, const Points& b);

// FastDTW: coarsen by 2 recursively, project the coarse path and widen it by `radius` cells,
// then solve DTW inside that window. Never below the exact cost (the window is a restriction).
WarpPath fast_dtw_path(const Points& a, const Points& b, std::size_t radius);
double fast_dtw(const Points& a, const Points& b, std::size_t radius);

enum class DtwKind { Exact, Fast };

struct DtwOptions {
  DtwKind kind = DtwKind::Exact;
  std::size_t band = 0;    // exact only; 0 = no band
  std::size_t radius = 1;  // FastDTW only
};

// Dispatches on options.kind; abandon_above only applies to the exact kind.
double dtw(const Points& a, const Points& b, const DtwOptions& options,
           double abandon_above = kNoAbandon);

}  // namespace btdmp::learn
