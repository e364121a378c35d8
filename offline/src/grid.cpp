// Grid search. Two parallel passes: (1) fit and roll out every candidate and take the cost of the
// diagonal warp path, an upper bound on its DTW; (2) DTW in increasing order of that bound, each
// abandoned as soon as it cannot beat the best found so far (shared between threads). Abandoning
// only discards candidates strictly worse than the final best, so the chosen candidate, the
// minimum DTW with ties broken by (N, alpha) order, is the same for any thread count.
#include "btdmp/learn/grid.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <thread>

#include "parallel.hpp"
#include "quat.hpp"

namespace btdmp::learn {

Points pose_points(const PoseSeries& series, double orientation_weight, const PoseSeries* align) {
  const auto n = static_cast<Eigen::Index>(series.size());
  const Eigen::Index pd = series.pos_dims;
  Points p(n, pd + (series.has_orientation ? 4 : 0));
  p.leftCols(pd) = series.position;
  if (series.has_orientation) {
    const double scale = 2.0 * orientation_weight;
    for (Eigen::Index k = 0; k < n; ++k) {
      Eigen::RowVector4d q = series.quaternion.row(k);
      if (align != nullptr && k < static_cast<Eigen::Index>(align->size()) &&
          q.dot(align->quaternion.row(k)) < 0) {
        q = -q;
      }
      p.block<1, 4>(k, pd) = scale * q;
    }
  }
  return p;
}

NoiseFloor estimate_noise_floor(const PoseSeries& series, double orientation_weight,
                                std::size_t first, std::size_t last) {
  if (last == kWholeSeries) last = series.size() - 1;
  NoiseFloor out;
  if (series.size() == 0 || last >= series.size() || last < first + 7) return out;
  const Points p = pose_points(series.slice(first, last), orientation_weight);
  const Eigen::Index n = p.rows() - 3;
  std::vector<double> d(static_cast<std::size_t>(n));
  const auto median = [](std::vector<double>& v) {
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
  };
  double sum2 = 0;
  for (Eigen::Index c = 0; c < p.cols(); ++c) {
    for (Eigen::Index k = 0; k < n; ++k) {
      d[static_cast<std::size_t>(k)] = p(k + 3, c) - 3 * p(k + 2, c) + 3 * p(k + 1, c) - p(k, c);
    }
    const double centre = median(d);
    for (double& v : d) v = std::abs(v - centre);
    const double sigma = 1.4826 * median(d) / std::sqrt(20.0);
    out.sigma.push_back(sigma);
    sum2 += sigma * sigma;
  }
  out.floor = std::sqrt(sum2);
  return out;
}

unsigned resolve_threads(unsigned threads) {
  if (threads > 0) return threads;
  return std::max(1u, std::thread::hardware_concurrency());
}

namespace {

struct Candidate {
  int n_basis = 0;
  double alpha = 0;
  DmpParams dmp;
  Points points;
  double bound = 0;  // cost of the diagonal warp path
  double dtw = 0;
};

double diagonal_cost(const Points& a, const Points& b) {
  const Eigen::Index n = std::min(a.rows(), b.rows());
  double sum = 0;
  for (Eigen::Index k = 0; k < n; ++k) sum += (a.row(k) - b.row(k)).norm();
  return sum;
}

void atomic_min(std::atomic<double>& target, double value) {
  double current = target.load(std::memory_order_relaxed);
  while (value < current &&
         !target.compare_exchange_weak(current, value, std::memory_order_relaxed)) {
  }
}

}  // namespace

namespace {

double seconds_since(std::chrono::steady_clock::time_point started) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
}

// A long segment is learned on score_points samples over the same span: the same motion, at a
// bounded cost per candidate (docs/learning.md, "Long demonstrations"). The DTW is scaled back
// to the segment's own sample count, so that thresholds per sample mean the same either way.
GridResult grid_search_resampled(const PoseSeries& segment, const GridOptions& options,
                                 std::chrono::steady_clock::time_point started) {
  GridOptions inner = options;
  inner.score_points = 0;
  GridResult r = grid_search(resample(segment, options.score_points), inner);
  r.dtw *= static_cast<double>(segment.size()) / static_cast<double>(options.score_points);
  r.samples = segment.size();
  r.seconds = seconds_since(started);
  return r;
}

// Candidates in (N, alpha) order, so that ties go to the fewest bases, then the smallest alpha.
std::vector<Candidate> make_candidates(const GridOptions& options) {
  std::vector<int> basis = options.basis;
  std::vector<double> alphas = options.alpha;
  const bool valid =
      std::all_of(basis.begin(), basis.end(), [](int nb) { return nb >= 1; }) &&
      std::all_of(alphas.begin(), alphas.end(), [](double a) { return std::isfinite(a) && a > 0; });
  if (!valid) throw std::invalid_argument("grid_search: N must be >= 1 and alpha finite and > 0");
  std::sort(basis.begin(), basis.end());
  basis.erase(std::unique(basis.begin(), basis.end()), basis.end());
  std::sort(alphas.begin(), alphas.end());
  alphas.erase(std::unique(alphas.begin(), alphas.end()), alphas.end());
  std::vector<Candidate> cand;
  for (const int nb : basis) {
    for (const double alpha : alphas) {
      Candidate c;
      c.n_basis = nb;
      c.alpha = alpha;
      cand.push_back(std::move(c));
    }
  }
  return cand;
}

// Pass 1: fit and roll out every candidate, and bound its DTW by the diagonal warp path.
void fit_and_bound(std::vector<Candidate>& cand, const FitTargets& targets,
                   const PoseSeries& segment, const Points& demo, const GridOptions& options,
                   unsigned threads) {
  detail::parallel_for(cand.size(), threads, [&](std::size_t i) {
    Candidate& c = cand[i];
    c.dmp = fit_dmp(targets, c.n_basis, c.alpha, options.fit);
    const PoseSeries roll =
        rollout(c.dmp, targets.start, targets.dt, targets.samples, 1, segment.t.front());
    c.points = pose_points(roll, options.orientation_weight, &segment);
    c.bound = diagonal_cost(demo, c.points);
    if (!std::isfinite(c.bound)) c.bound = std::numeric_limits<double>::infinity();
  });
}

// Pass 2: DTW in increasing order of the bound, each abandoned (infinite) once it cannot beat
// the best so far. Returns how many were abandoned.
std::size_t score_by_dtw(std::vector<Candidate>& cand, const Points& demo,
                         const GridOptions& options, unsigned threads) {
  std::vector<std::size_t> order(cand.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return cand[a].bound < cand[b].bound; });
  std::atomic<double> best{cand[order.front()].bound};
  std::atomic<std::size_t> abandoned{0};
  detail::parallel_for(order.size(), threads, [&](std::size_t r) {
    Candidate& c = cand[order[r]];
    // The margin covers rounding: the diagonal bound and the DTW sum the same costs differently,
    // and a candidate whose best path is the diagonal must not be abandoned against itself.
    const double threshold = best.load(std::memory_order_relaxed) * (1.0 + 1e-9);
    c.dtw = dtw(demo, c.points, options.dtw, threshold);
    if (std::isnan(c.dtw)) c.dtw = std::numeric_limits<double>::infinity();
    if (std::isinf(c.dtw)) {
      abandoned.fetch_add(1, std::memory_order_relaxed);
    } else {
      atomic_min(best, c.dtw);
    }
  });
  return abandoned.load();
}

// The minimum DTW, scanned in (N, alpha) order so that the result is the same for any thread
// count.
std::size_t choose_candidate(const std::vector<Candidate>& cand) {
  std::size_t chosen = 0;
  for (std::size_t i = 1; i < cand.size(); ++i) {
    if (cand[i].dtw < cand[chosen].dtw) chosen = i;  // strict: ties keep the earlier (N, alpha)
  }
  if (!std::isfinite(cand[chosen].dtw)) {
    throw std::runtime_error("grid_search: no candidate has a finite DTW (non-finite rollout?)");
  }
  return chosen;
}

}  // namespace

GridResult grid_search(const PoseSeries& series, const GridOptions& options, std::size_t first,
                       std::size_t last) {
  const auto started = std::chrono::steady_clock::now();
  if (options.basis.empty() || options.alpha.empty()) {
    throw std::invalid_argument("grid_search: empty grid");
  }
  if (last == kWholeSeries) last = series.size() - 1;
  if (series.size() < 2 || last >= series.size() || last <= first) {
    throw std::invalid_argument("grid_search: segment of < 2 samples");
  }
  const PoseSeries segment = series.slice(first, last);
  if (options.score_points >= 2 && segment.size() > options.score_points) {
    return grid_search_resampled(segment, options, started);
  }
  const FitTargets targets = prepare_fit(series, options.fit, first, last);
  const Points demo = pose_points(segment, options.orientation_weight);
  const unsigned threads = resolve_threads(options.threads);
  std::vector<Candidate> cand = make_candidates(options);
  fit_and_bound(cand, targets, segment, demo, options, threads);
  const std::size_t abandoned = score_by_dtw(cand, demo, options, threads);
  const std::size_t chosen = choose_candidate(cand);

  GridResult result;
  result.dmp = std::move(cand[chosen].dmp);
  result.start = targets.start;
  result.dtw = cand[chosen].dtw;
  result.samples = segment.size();
  result.candidates = cand.size();
  result.abandoned = abandoned;
  result.seconds = seconds_since(started);
  return result;
}

}  // namespace btdmp::learn
