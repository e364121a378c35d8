// Savitzky-Golay smoothing of a pose series with a half window chosen by SURE (smooth.hpp).
#include "btdmp/learn/smooth.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "btdmp/learn/grid.hpp"   // estimate_noise_floor
#include "btdmp/learn/learn.hpp"  // kMinNoiseSamples (includes this header)

namespace btdmp::learn {
namespace {

// Quadratic Savitzky-Golay weights over j = -k..k: c_j = (A - 15 j^2) / N (k >= 1).
struct SgWeights {
  double a = 1, b = 0, norm = 1;
  double centre() const { return a / norm; }
};

SgWeights sg_weights(long k) {
  if (k < 1) return {};
  const auto kd = static_cast<double>(k);
  return {3.0 * (3.0 * kd * kd + 3.0 * kd - 1.0), 15.0,
          (2.0 * kd + 1.0) * (4.0 * kd * kd + 4.0 * kd - 3.0)};
}

// The series as columns: positions, then quaternion components made sign-continuous (q and -q
// are one rotation; averaging across a sign flip would cancel).
Eigen::MatrixXd columns_of(const PoseSeries& s) {
  const auto n = static_cast<Eigen::Index>(s.size());
  const int q = s.has_orientation ? 4 : 0;
  Eigen::MatrixXd y(n, s.pos_dims + q);
  y.leftCols(s.pos_dims) = s.position;
  if (q == 0) return y;
  y.rightCols(4) = s.quaternion;
  for (Eigen::Index i = 1; i < n; ++i) {
    if (y.row(i).rightCols(4).dot(y.row(i - 1).rightCols(4)) < 0) y.row(i).rightCols(4) *= -1.0;
  }
  return y;
}

// Column-wise filter of half window h, O(n) per column by prefix sums of y, m y and m^2 y over
// the centred column (so that the sums stay small against the window's values).
Eigen::MatrixXd filter(const Eigen::MatrixXd& y, long h) {
  const long n = static_cast<long>(y.rows());
  Eigen::MatrixXd out = y;
  if (h < 1 || n < 3) return out;
  std::vector<double> p0(static_cast<std::size_t>(n) + 1), p1(p0.size()), p2(p0.size());
  for (Eigen::Index c = 0; c < y.cols(); ++c) {
    const double mean = y.col(c).mean();
    for (long m = 0; m < n; ++m) {
      const double v = y(m, c) - mean, md = static_cast<double>(m);
      const auto u = static_cast<std::size_t>(m);
      p0[u + 1] = p0[u] + v;
      p1[u + 1] = p1[u] + md * v;
      p2[u + 1] = p2[u] + md * md * v;
    }
    for (long i = 0; i < n; ++i) {
      const long k = std::min({h, i, n - 1 - i});
      if (k < 1) continue;
      const auto lo = static_cast<std::size_t>(i - k), hi = static_cast<std::size_t>(i + k + 1);
      const double s0 = p0[hi] - p0[lo], s1 = p1[hi] - p1[lo], s2 = p2[hi] - p2[lo];
      const auto id = static_cast<double>(i);
      const double sj2 = s2 - 2.0 * id * s1 + id * id * s0;  // sum of j^2 y_{i+j}
      const SgWeights w = sg_weights(k);
      out(i, c) = mean + (w.a * s0 - w.b * sj2) / w.norm;
    }
  }
  return out;
}

double trace_of(long n, long h) {
  double t = 0;
  for (long i = 0; i < n; ++i) t += sg_weights(std::min({h, i, n - 1 - i})).centre();
  return t;
}

}  // namespace

PoseSeries smooth_pose(const PoseSeries& series, int half_window) {
  if (half_window < 0) throw std::invalid_argument("smooth_pose: half window < 0");
  if (half_window == 0) return series;
  const Eigen::MatrixXd y = filter(columns_of(series), half_window);
  PoseSeries out = series;
  out.position = y.leftCols(series.pos_dims);
  if (series.has_orientation) {
    for (Eigen::Index i = 0; i < y.rows(); ++i) {
      Eigen::RowVector4d q = y.row(i).rightCols(4);
      q.normalize();
      // Back to the recorded sign, which the rest of the learner may rely on.
      if (q.dot(series.quaternion.row(i)) < 0) q = -q;
      out.quaternion.row(i) = q;
    }
  }
  return out;
}

SmoothChoice choose_smoothing(const PoseSeries& series, double orientation_weight,
                              const SmoothOptions& options) {
  SmoothChoice out;
  const long n = static_cast<long>(series.size());
  if (!options.enabled || n < static_cast<long>(kMinNoiseSamples)) return out;
  // Per column sigma: estimate_noise_floor's point space holds 2 w q, so w = 0.5 gives q itself.
  const NoiseFloor nf = estimate_noise_floor(series, 0.5);
  const Eigen::MatrixXd y = columns_of(series);
  if (nf.sigma.size() != static_cast<std::size_t>(y.cols())) return out;
  std::vector<double> weight(nf.sigma.size(), 1.0);
  for (std::size_t c = static_cast<std::size_t>(series.pos_dims); c < weight.size(); ++c) {
    weight[c] = 4.0 * orientation_weight * orientation_weight;  // the DTW's 2 w q
  }
  double noise = 0;  // sum of weighted sigma^2
  for (std::size_t c = 0; c < weight.size(); ++c) noise += weight[c] * nf.sigma[c] * nf.sigma[c];
  // h = 0 and h = 1 (the quadratic through 3 points is the identity): the noise itself.
  out.risk.assign(2, noise);
  if (!(noise > 0)) return out;
  const long max_h = std::min<long>(options.max_half_window, (n - 1) / 2);
  double best = noise;
  int since_best = 0;
  for (long h = 2; h <= max_h && since_best < options.patience; ++h) {  // h = 1 is the identity
    const Eigen::MatrixXd s = filter(y, h);
    const double tr = trace_of(n, h);
    double risk = 0;
    for (std::size_t c = 0; c < weight.size(); ++c) {
      const double s2 = nf.sigma[c] * nf.sigma[c];
      const double rss =
          (y.col(static_cast<Eigen::Index>(c)) - s.col(static_cast<Eigen::Index>(c))).squaredNorm();
      risk += weight[c] * (rss + 2.0 * s2 * tr - static_cast<double>(n) * s2);
    }
    risk /= static_cast<double>(n);
    out.risk.push_back(risk);
    if (risk < best) {
      best = risk;
      out.half_window = static_cast<int>(h);
      since_best = 0;
    } else {
      ++since_best;
    }
  }
  return out;
}

}  // namespace btdmp::learn
