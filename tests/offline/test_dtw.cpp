// DTW: hand-computed cases, brute force over every warp path, the band, early abandoning, and
// FastDTW against exact DTW.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <limits>
#include <random>

#include "btdmp/learn/dtw.hpp"

using namespace btdmp::learn;

namespace {

Points make(std::initializer_list<std::initializer_list<double>> rows) {
  Points p(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(rows.begin()->size()));
  Eigen::Index i = 0;
  for (const auto& r : rows) {
    Eigen::Index j = 0;
    for (const double v : r) p(i, j++) = v;
    ++i;
  }
  return p;
}

double cost(const Points& a, const Points& b, std::size_t i, std::size_t j) {
  return (a.row(static_cast<Eigen::Index>(i)) - b.row(static_cast<Eigen::Index>(j))).norm();
}

// Minimum over every warp path from (0,0) to (n-1,m-1) with steps (1,0), (0,1), (1,1), by
// exhaustive enumeration. `allowed` restricts cells (for the band).
double brute_force(const Points& a, const Points& b,
                   const std::function<bool(std::size_t, std::size_t)>& allowed) {
  const auto n = static_cast<std::size_t>(a.rows());
  const auto m = static_cast<std::size_t>(b.rows());
  double best = std::numeric_limits<double>::infinity();
  std::function<void(std::size_t, std::size_t, double)> walk = [&](std::size_t i, std::size_t j,
                                                                   double sum) {
    if (!allowed(i, j)) return;
    sum += cost(a, b, i, j);
    if (i == n - 1 && j == m - 1) {
      best = std::min(best, sum);
      return;
    }
    if (i + 1 < n) walk(i + 1, j, sum);
    if (j + 1 < m) walk(i, j + 1, sum);
    if (i + 1 < n && j + 1 < m) walk(i + 1, j + 1, sum);
  };
  walk(0, 0, 0.0);
  return best;
}

Points random_points(std::mt19937& rng, std::size_t n, std::size_t dim) {
  std::normal_distribution<double> g(0.0, 1.0);
  Points p(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(dim));
  for (Eigen::Index i = 0; i < p.rows(); ++i) {
    for (Eigen::Index k = 0; k < p.cols(); ++k) p(i, k) = g(rng);
  }
  return p;
}

// A smooth random walk (what trajectories look like).
Points random_walk(std::mt19937& rng, std::size_t n, std::size_t dim) {
  std::normal_distribution<double> g(0.0, 1.0);
  Points p = Points::Zero(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(dim));
  Eigen::RowVectorXd v = Eigen::RowVectorXd::Zero(static_cast<Eigen::Index>(dim));
  for (Eigen::Index i = 1; i < p.rows(); ++i) {
    for (Eigen::Index k = 0; k < v.size(); ++k) v[k] = 0.9 * v[k] + 0.1 * g(rng);
    p.row(i) = p.row(i - 1) + v;
  }
  return p;
}

bool valid_path(const WarpPath& p, std::size_t n, std::size_t m) {
  if (p.cells.empty() || p.cells.front() != std::make_pair(std::size_t{0}, std::size_t{0}) ||
      p.cells.back() != std::make_pair(n - 1, m - 1)) {
    return false;
  }
  for (std::size_t k = 1; k < p.cells.size(); ++k) {
    const auto [i0, j0] = p.cells[k - 1];
    const auto [i1, j1] = p.cells[k];
    const std::size_t di = i1 - i0, dj = j1 - j0;
    if (i1 < i0 || j1 < j0 || di > 1 || dj > 1 || di + dj == 0) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("dtw: a 1-D case computed by hand") {
  // a = 0 1 2, b = 0 2. Costs |a_i - b_j|: [0 2; 1 1; 2 0].
  // D = [0 2; 1 1; 3 1] (D(1,1) = 1 + min(0, 2, 1), D(2,1) = 0 + min(1, 1, 3)), so DTW = 1.
  const Points a = make({{0}, {1}, {2}});
  const Points b = make({{0}, {2}});
  CHECK(dtw_exact(a, b) == Approx(1.0).margin(1e-15));
  const WarpPath p = dtw_path(a, b);
  CHECK(p.cost == Approx(1.0).margin(1e-15));
  // Ties prefer the diagonal: (0,0) -> (1,0) -> (2,1) sums 0 + 1 + 0.
  const std::vector<std::pair<std::size_t, std::size_t>> want = {{0, 0}, {1, 0}, {2, 1}};
  CHECK(p.cells == want);
}

TEST_CASE("dtw: a 2-D case computed by hand") {
  // a = (0,0) (1,0) (1,1) (3,1), b = (0,0) (1,1) (3,1).
  // Costs: row0 [0, sqrt2, sqrt10]; row1 [1, 1, sqrt5]; row2 [sqrt2, 0, 2]; row3 [sqrt10, 2, 0].
  // D row0: 0, 1.41421, 4.57649; row1: 1, 1, 3.23607; row2: 2.41421, 1, 3; row3: 5.57649, 3, 1.
  const Points a = make({{0, 0}, {1, 0}, {1, 1}, {3, 1}});
  const Points b = make({{0, 0}, {1, 1}, {3, 1}});
  CHECK(dtw_exact(a, b) == Approx(1.0).margin(1e-15));
  CHECK(dtw_exact(b, a) == Approx(1.0).margin(1e-15));
  // A shifted copy of b, against brute force.
  Points c = b;
  c.col(1).array() += 0.5;
  CHECK(dtw_exact(a, c) ==
        Approx(brute_force(a, c, [](std::size_t, std::size_t) { return true; })).epsilon(1e-14));
}

TEST_CASE("dtw: equals the minimum over every warp path on small random inputs") {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t n = 1 + rng() % 6, m = 1 + rng() % 6, dim = 1 + rng() % 7;
    const Points a = random_points(rng, n, dim), b = random_points(rng, m, dim);
    const double want = brute_force(a, b, [](std::size_t, std::size_t) { return true; });
    CHECK(dtw_exact(a, b) == Approx(want).epsilon(1e-13));
    const WarpPath p = dtw_path(a, b);
    CHECK(p.cost == Approx(want).epsilon(1e-13));
    CHECK(valid_path(p, n, m));
    double sum = 0;
    for (const auto& [i, j] : p.cells) sum += cost(a, b, i, j);
    CHECK(sum == Approx(p.cost).epsilon(1e-13));
  }
}

TEST_CASE("dtw: the Sakoe-Chiba band is the minimum over the paths inside it") {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 100; ++trial) {
    const std::size_t n = 2 + rng() % 6, m = 2 + rng() % 6, band = 1 + rng() % 3;
    const Points a = random_points(rng, n, 2), b = random_points(rng, m, 2);
    const double slope = static_cast<double>(m - 1) / static_cast<double>(n - 1);
    const double w = std::max(static_cast<double>(band), std::ceil(slope));
    const auto inside = [&](std::size_t i, std::size_t j) {
      if (i == n - 1)
        return j >= static_cast<std::size_t>(
                        std::max(0.0, std::ceil(static_cast<double>(i) * slope - w)));
      return std::abs(static_cast<double>(j) - static_cast<double>(i) * slope) <= w + 1e-12;
    };
    const double want = brute_force(a, b, inside);
    const double got = dtw_exact(a, b, band);
    INFO("n " << n << " m " << m << " band " << band);
    CHECK(got == Approx(want).epsilon(1e-13));
    CHECK(got >= dtw_exact(a, b) - 1e-12);
  }
  // A band wider than the inputs changes nothing.
  const Points a = random_points(rng, 30, 3), b = random_points(rng, 40, 3);
  CHECK(dtw_exact(a, b, 100) == dtw_exact(a, b));
}

TEST_CASE("dtw: early abandoning returns infinity only when the DTW exceeds the threshold") {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    const Points a = random_walk(rng, 60, 3), b = random_walk(rng, 50, 3);
    const double exact = dtw_exact(a, b);
    CHECK(dtw_exact(a, b, 0, exact) == exact);  // at the threshold: kept
    CHECK(dtw_exact(a, b, 0, 2 * exact) == exact);
    CHECK(std::isinf(dtw_exact(a, b, 0, 0.5 * exact)));  // far below: abandoned
    const double t = exact * (0.5 + 0.5 * std::uniform_real_distribution<double>(0, 1)(rng));
    const double r = dtw_exact(a, b, 0, t);
    CHECK((std::isinf(r) || r == exact));  // never a partial value
  }
}

TEST_CASE("fastdtw: never below exact DTW, close to it, and exact with a large radius") {
  std::mt19937 rng(5);
  double worst = 0;
  std::vector<double> ratios;
  for (int trial = 0; trial < 60; ++trial) {
    const std::size_t n = 20 + rng() % 200, m = 20 + rng() % 200, dim = 1 + rng() % 4;
    const Points a = random_walk(rng, n, dim), b = random_walk(rng, m, dim);
    const double exact = dtw_exact(a, b);
    for (const std::size_t r : {1, 3, 10}) {
      const WarpPath p = fast_dtw_path(a, b, r);
      CHECK(valid_path(p, n, m));
      CHECK(p.cost >= exact * (1 - 1e-12));
      const double ratio = p.cost / exact;
      worst = std::max(worst, ratio);
      if (r == 10) ratios.push_back(ratio);
    }
    CHECK(fast_dtw(a, b, std::max(n, m)) == Approx(exact).epsilon(1e-12));
  }
  std::sort(ratios.begin(), ratios.end());
  INFO("worst fast/exact " << worst << ", median at r=10 " << ratios[ratios.size() / 2]);
  CHECK(ratios[ratios.size() / 2] < 1.01);  // radius 10: within 1% on the median case
  CHECK(worst < 1.25);                      // and within 25% for radius 1 on smooth walks
}

TEST_CASE("dtw: bad inputs are refused") {
  const Points a = make({{0, 0}});
  const Points b = make({{0}});
  CHECK_THROWS_AS(dtw_exact(a, b), std::invalid_argument);
  CHECK_THROWS_AS(dtw_exact(Points(0, 2), a), std::invalid_argument);
  DtwOptions fast;
  fast.kind = DtwKind::Fast;
  CHECK(dtw(a, a, fast) == 0.0);
}
