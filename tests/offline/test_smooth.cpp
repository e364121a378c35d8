// Tracker-noise smoothing before fitting (smooth.hpp): the Savitzky-Golay filter against its
// textbook properties, and the SURE choice of its window against the true error, computed from
// the noise-free signal the test knows.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "btdmp/learn/smooth.hpp"

using namespace btdmp::learn;

namespace {

// n samples at 30 Hz: a smooth reach in x, y, z and a pitch about x.
PoseSeries motion(std::size_t n) {
  PoseSeries s;
  s.pos_dims = 3;
  s.has_orientation = true;
  s.position.resize(static_cast<Eigen::Index>(n), 3);
  s.quaternion.resize(static_cast<Eigen::Index>(n), 4);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / 30.0;
    s.t.push_back(t);
    const auto r = static_cast<Eigen::Index>(k);
    s.position.row(r) << 0.5 + 0.1 * std::sin(0.9 * t), -0.3 + 0.2 * std::cos(0.6 * t),
        0.1 + 0.05 * std::sin(1.7 * t);
    const double pitch = 0.4 * std::sin(0.8 * t);
    s.quaternion.row(r) << std::cos(pitch / 2), std::sin(pitch / 2), 0, 0;
  }
  return s;
}

PoseSeries noisy(PoseSeries s, double pos_sigma, double rot_sigma, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> pn(0, pos_sigma), rn(0, rot_sigma);
  for (Eigen::Index k = 0; k < s.position.rows(); ++k) {
    for (int c = 0; c < 3; ++c) s.position(k, c) += pn(rng);
    // The tracker's noise: q = exp(v) q, v ~ N(0, r^2) per axis.
    const Eigen::Vector3d v(rn(rng), rn(rng), rn(rng));
    const Eigen::Quaterniond dq(Eigen::AngleAxisd(v.norm(), v.normalized()));
    const Eigen::Vector4d q0 = s.quaternion.row(k).transpose();
    const Eigen::Quaterniond q = dq * Eigen::Quaterniond(q0(0), q0(1), q0(2), q0(3));
    s.quaternion.row(k) << q.w(), q.x(), q.y(), q.z();
  }
  return s;
}

// Mean squared error per sample in the DTW point space (position, 2 w q), w = 0.1 m/rad.
double mse(const PoseSeries& a, const PoseSeries& b) {
  double sum = 0;
  for (Eigen::Index k = 0; k < a.position.rows(); ++k) {
    sum += (a.position.row(k) - b.position.row(k)).squaredNorm();
    Eigen::RowVector4d qa = a.quaternion.row(k), qb = b.quaternion.row(k);
    if (qa.dot(qb) < 0) qb = -qb;
    sum += 0.04 * (qa - qb).squaredNorm();
  }
  return sum / static_cast<double>(a.position.rows());
}

// The centre weight of the quadratic Savitzky-Golay filter of half window h (its textbook
// closed form), which is also the sum of its squared weights: the variance gain on white noise.
double centre_weight(double h) {
  return 3 * (3 * h * h + 3 * h - 1) / ((2 * h + 1) * (4 * h * h + 4 * h - 3));
}

}  // namespace

TEST_CASE("smooth: a quadratic in time is reproduced exactly, ends included") {
  PoseSeries s = motion(60);
  for (Eigen::Index k = 0; k < 60; ++k) {
    const double t = s.t[static_cast<std::size_t>(k)];
    s.position.row(k) << 1 + 2 * t - 3 * t * t, -0.5 * t * t, 0.25;
  }
  const PoseSeries out = smooth_pose(s, 7);
  CHECK((out.position - s.position).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(smooth_pose(s, 0).position == s.position);
}

TEST_CASE("smooth: white noise on a constant shrinks by the filter's centre weight") {
  PoseSeries s = motion(20000);
  s.position.setConstant(0.3);
  s.quaternion.col(0).setOnes();
  s.quaternion.rightCols(3).setZero();
  const PoseSeries n = noisy(s, 0.003, 0.0, 5);
  for (int h : {3, 8}) {
    const PoseSeries out = smooth_pose(n, h);
    const double before = (n.position.array() - 0.3).square().mean();
    const double after = (out.position.array() - 0.3).square().mean();
    INFO("h = " << h);
    CHECK(after / before == Approx(centre_weight(h)).epsilon(0.1));
  }
}

TEST_CASE("smooth: SURE picks a window whose true error is near the best one") {
  const PoseSeries clean = motion(400);
  for (const double scale : {1.0, 3.0}) {
    const PoseSeries rec = noisy(clean, 0.001 * scale, 0.01 * scale, 21);
    const SmoothChoice c = choose_smoothing(rec, 0.1);
    double best = mse(rec, clean);
    for (int h = 2; h <= 40; ++h) best = std::min(best, mse(smooth_pose(rec, h), clean));
    const double chosen = mse(smooth_pose(rec, c.half_window), clean);
    INFO("noise x" << scale << ": h = " << c.half_window << ", MSE " << chosen << " vs best "
                   << best << ", unsmoothed " << mse(rec, clean));
    CHECK(c.half_window >= 2);
    CHECK(chosen <= 1.2 * best);
    CHECK(chosen < 0.5 * mse(rec, clean));
  }
  // More noise, a wider window.
  const int low = choose_smoothing(noisy(clean, 0.001, 0.01, 21), 0.1).half_window;
  const int high = choose_smoothing(noisy(clean, 0.003, 0.03, 21), 0.1).half_window;
  CHECK(high > low);
}

TEST_CASE("smooth: a noise-free recording, a short one and a disabled option are left alone") {
  const PoseSeries clean = motion(400);
  // The third differences of a smooth motion give a tiny floor, not 0: whatever window that
  // picks changes the motion by far less than any tracker's noise (0.01 mm here).
  CHECK(mse(smooth_pose(clean, choose_smoothing(clean, 0.1).half_window), clean) < 1e-10);
  CHECK(choose_smoothing(noisy(motion(20), 0.003, 0.03, 1), 0.1).half_window == 0);
  SmoothOptions off;
  off.enabled = false;
  CHECK(choose_smoothing(noisy(clean, 0.003, 0.03, 1), 0.1, off).half_window == 0);
  CHECK_THROWS_AS(smooth_pose(clean, -1), std::invalid_argument);
}
