// Noise-aware segmentation: the noise floor estimated from the data against known synthetic
// noise, and the same DMP count for a teacher demo at 1 mm / 0.01 rad and at 3 mm / 0.03 rad.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <random>

#include <Eigen/Geometry>
#include "btdmp/extras/synthetic.hpp"
#include "btdmp/learn/learn.hpp"

using namespace btdmp::learn;
namespace fs = std::filesystem;

namespace {

const fs::path kDemos = fs::path(__FILE__).parent_path() / ".." / ".." / "tools" / "demos";

SyntheticOptions synthetic(double pos_noise, double rot_noise, double rate) {
  SyntheticOptions o;
  o.position_noise = pos_noise;
  o.orientation_noise = rot_noise;
  o.orientation = rot_noise > 0;
  o.rate = rate;
  o.condition = false;
  return o;
}

// Adds white Gaussian noise on top of a recorded demo, as the teacher's tracker does
// (tools/plant: p += N(0, s^2) per axis, q = exp(N(0, r^2) per axis) q): recorded at sigma_0,
// adding sqrt(sigma^2 - sigma_0^2) gives a recording of the same motion at sigma.
Demo add_noise(Demo d, double pos_sigma, double rot_sigma, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> pn(0.0, pos_sigma), rn(0.0, rot_sigma);
  for (Eigen::Index k = 0; k < d.pose.position.rows(); ++k) {
    for (Eigen::Index c = 0; c < d.pose.position.cols(); ++c) d.pose.position(k, c) += pn(rng);
    if (!d.pose.has_orientation) continue;
    const Eigen::Vector3d v(rn(rng), rn(rng), rn(rng));
    const double angle = v.norm();
    const Eigen::Vector3d axis = angle > 0 ? Eigen::Vector3d(v / angle) : Eigen::Vector3d::UnitX();
    const Eigen::Quaterniond dq(Eigen::AngleAxisd(angle, axis));
    const Eigen::Vector4d q0 = d.pose.quaternion.row(k).transpose();
    Eigen::Quaterniond q(q0(0), q0(1), q0(2), q0(3));
    q = (dq * q).normalized();
    Eigen::Vector4d out(q.w(), q.x(), q.y(), q.z());
    if (k > 0 && out.dot(d.pose.quaternion.row(k - 1).transpose()) < 0) out = -out;
    d.pose.quaternion.row(k) = out.transpose();
  }
  return d;
}

std::vector<std::size_t> dmp_counts(const LearnedModel& m) {
  std::vector<std::size_t> n;
  for (const TrajectoryReport& t : m.report.trajectories) n.push_back(t.dmps.size());
  return n;
}

}  // namespace

TEST_CASE("noise: the estimator recovers known position noise at 30 Hz and 1 kHz") {
  const double sigma = GENERATE(0.0005, 0.001, 0.003);
  const double rate = GENERATE(30.0, 1000.0);
  const Demo d = make_synthetic_demo(7, synthetic(sigma, 0, rate));
  const NoiseFloor f = estimate_noise_floor(d.pose, 0.1);
  REQUIRE(f.sigma.size() == 3);
  for (const double s : f.sigma) CHECK(s == Approx(sigma).epsilon(0.15));
  CHECK(f.floor == Approx(std::sqrt(3.0) * sigma).epsilon(0.1));
}

TEST_CASE("noise: orientation noise counts with the DTW orientation weight") {
  // A rotation of r rad per axis moves (qx, qy, qz) by r / 2 each; the point cost scales the
  // quaternion by 2 w, so each rotational axis adds (w r)^2 to the floor's square.
  const double w = 0.1, p = 0.001, r = 0.03;
  const Demo d = make_synthetic_demo(8, synthetic(p, r, 30.0));
  const NoiseFloor f = estimate_noise_floor(d.pose, w);
  REQUIRE(f.sigma.size() == 7);
  CHECK(f.floor == Approx(std::sqrt(3 * p * p + 3 * (w * r) * (w * r))).epsilon(0.15));
}

TEST_CASE("noise: a smooth motion without noise has a floor far below any tracker's") {
  const Demo d = make_synthetic_demo(9, synthetic(0, 0, 30.0));
  CHECK(estimate_noise_floor(d.pose, 0.1).floor < 2e-5);
  CHECK(estimate_noise_floor(d.pose, 0.1, 0, 5).floor == 0.0);  // too few samples: not estimated
}

TEST_CASE("noise: the threshold adds the noise floor to epsilon in quadrature") {
  SegmentOptions o;
  o.epsilon = 0.003;
  CHECK(segment_threshold(o, 0.004) == Approx(0.005));
  o.noise_factor = 0;
  CHECK(segment_threshold(o, 0.004) == Approx(0.003));
}

TEST_CASE("noise: a teacher demo at 3 mm / 0.03 rad keeps the DMP count of 1 mm / 0.01 rad") {
  const std::string scenario = GENERATE("O1", "O2", "O3", "sweep");
  const Demo clean = load_demo((kDemos / (scenario + ".csv")).string());
  // The committed demos are recorded at 1 mm / 0.01 rad; sqrt(3^2 - 1^2) more makes 3 mm.
  const Demo noisy = add_noise(clean, std::sqrt(8.0) * 1e-3, std::sqrt(8.0) * 1e-2, 11);
  const LearnedModel a = learn_model({clean}, LearnOptions{});
  const LearnedModel b = learn_model({noisy}, LearnOptions{});
  const std::vector<std::size_t> na = dmp_counts(a), nb = dmp_counts(b);
  REQUIRE(na.size() == nb.size());
  for (std::size_t i = 0; i < na.size(); ++i) {
    INFO(scenario << " trajectory " << i << ": " << na[i] << " vs " << nb[i] << " DMPs");
    CHECK(nb[i] <= na[i] + 1);
    CHECK(nb[i] + 1 >= na[i]);
    // The floor the learner reports tracks the noise it was given (about 3x).
    const double ratio =
        b.report.trajectories[i].noise_floor / a.report.trajectories[i].noise_floor;
    CHECK(ratio > 2.4);
    CHECK(ratio < 3.6);
  }
  if (scenario == std::string("O1")) {
    // The bare epsilon of 3 mm (the paper's rule) is below the noisy demo's floor: fitted to the
    // recorded samples (no smoothing), it splits on noise. This is what the noise-aware threshold
    // prevents (smoothing alone prevents it too: the smoothed series' floor is below epsilon).
    LearnOptions bare;
    bare.segment.noise_factor = 0;
    bare.smooth.enabled = false;
    const std::vector<std::size_t> nc = dmp_counts(learn_model({noisy}, bare));
    std::size_t total_bare = 0, total_aware = 0;
    for (std::size_t i = 0; i < nc.size(); ++i) total_bare += nc[i], total_aware += nb[i];
    CHECK(total_bare > 2 * total_aware);
  }
}
