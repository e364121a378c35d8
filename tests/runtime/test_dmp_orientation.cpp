// DMP integrator, orientation part: the quaternion DMP on the log error (Koutras & Doulgeri 2019)
// against an independent reference, the exactness of the angular velocity/acceleration maps, and
// starting from a quaternion and angular velocity.
#include <algorithm>
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <vector>

#include "test_dmp_reference.hpp"

using btdmp::rt::DmpDim;
using btdmp::rt::DmpError;
using btdmp::rt::DmpStart;
using btdmp::rt::DmpState;
using btdmp::rt::real;
using namespace btdmp::test;

namespace {

constexpr bool kFloat = sizeof(real) == sizeof(float);
constexpr double kK = 1050;

// Reference quaternion samples at fine resolution around sample times, for derivatives by
// central differences: q at t + j * delta for j = -2..2, delta = `spread` substeps.
struct FineSamples {
  std::vector<int> samples;  // sample indices k (t = k dt)
  int substeps = 100;
  int spread = 10;
  std::vector<std::array<Eigen::Quaterniond, 5>> q;
};

void reference_with_fine(const RefProblem& p, const Eigen::Quaterniond& goal, double dt, int steps,
                         FineSamples& fine) {
  fine.q.assign(fine.samples.size(), {});
  const int pd = p.dmp->spec.pos_dims;
  reference_integrate(
      p, dt, steps, fine.substeps, [](int, const RefState&) {},
      [&](long j, const RefState& r) {
        for (std::size_t n = 0; n < fine.samples.size(); ++n) {
          const long offset = j - static_cast<long>(fine.samples[n]) * fine.substeps;
          if (offset % fine.spread != 0 || std::labs(offset) > 2L * fine.spread) {
            continue;
          }
          const Eigen::Vector3d e(r.y[pd], r.y[pd + 1], r.y[pd + 2]);
          fine.q[n][static_cast<std::size_t>(offset / fine.spread + 2)] =
              orientation_from_error(e, goal);
        }
      });
}

DmpStart start_pose(const real* y, const real* q, const real* w) {
  DmpStart s{};
  s.position = y;
  s.quaternion = q;
  s.angular_velocity = w;
  s.tau_scale = 1;
  return s;
}

// Unit quaternion of a rotation by `angle` about `axis` (w, x, y, z).
std::array<real, 4> axis_angle(double angle, const Eigen::Vector3d& axis) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(angle, axis.normalized()));
  return {real(q.w()), real(q.x()), real(q.y()), real(q.z())};
}

}  // namespace

TEST_CASE("position + orientation DMP stays within 1e-5 m and 1e-4 rad of the reference over 5 s",
          "[dmp][orientation]") {
  const auto qg = axis_angle(0.4, {0, 0, 1});
  const TestDmp d =
      make_geometric_dmp(3, true, 100, 8, kK, 5, {0.1, 0.3, 0.5, qg[0], qg[1], qg[2], qg[3]}, 0.3);
  const real y0[3] = {real(0.4), real(-0.2), real(0.3)};
  const real v0[3] = {real(0.05), real(-0.1), real(0.02)};
  const auto q0 = axis_angle(2.0, {1, -0.5, 0.3});
  const real w0[3] = {real(0.2), real(-0.3), real(0.1)};
  DmpStart start = start_pose(y0, q0.data(), w0);
  start.velocity = v0;
  const Recording rec = run_dmp(d, start, 1e-3, 5000);
  REQUIRE(rec.q.size() == 5001);
  const RefProblem p = make_problem(d, start);
  const Eigen::Quaterniond goal = goal_quaternion(d, start);

  FineSamples fine;
  fine.samples = {20, 300, 1234, 2500, 4000};
  reference_with_fine(p, goal, 1e-3, 4001, fine);
  const Errors err = max_errors(rec, p, goal, 1e-3, 5000);
  CHECK(err.position < 1e-5);
  CHECK(err.angle < 1e-4);  // measured 1.0e-7 rad (double), 6.2e-7 (float)

  // Angular velocity and acceleration against central differences of the reference quaternion
  // (delta = 1e-4 s: truncation ~1e-8, rounding ~1e-8). The DMP's own discretisation error in
  // de/dt (~1e-5 rad/s) and d2e/dt2 dominates the differences.
  const double delta = 1e-4;
  double ew = 0;
  double ewd = 0;
  for (std::size_t n = 0; n < fine.samples.size(); ++n) {
    const auto& q = fine.q[n];
    const Eigen::Vector3d w = angular_velocity_fd(q[1], q[3], delta);
    const Eigen::Vector3d wd =
        (angular_velocity_fd(q[2], q[4], delta) - angular_velocity_fd(q[0], q[2], delta)) /
        (2 * delta);
    const auto k = static_cast<std::size_t>(fine.samples[n]);
    ew = std::max(ew, (rec.w[k] - w).norm());
    ewd = std::max(ewd, (rec.wd[k] - wd).norm());
  }
  CHECK(ew < 1e-5);   // measured 7.7e-7 rad/s (double), 7.1e-7 (float)
  CHECK(ewd < 1e-3);  // measured 1.4e-5 rad/s^2 (double), 1.9e-5 (float)

  // The output quaternion never flips sign between samples.
  double min_dot = 1;
  for (std::size_t k = 1; k < rec.q.size(); ++k) {
    min_dot = std::min(min_dot, rec.q[k].dot(rec.q[k - 1]));
  }
  CHECK(min_dot > 0.99);
}

TEST_CASE("orientation-only DMP from far away with angular velocity", "[dmp][orientation]") {
  const auto qg = axis_angle(1.0, {0.2, 1, 0});
  const TestDmp d = make_geometric_dmp(0, true, 100, 20, kK, 2, {qg[0], qg[1], qg[2], qg[3]}, 0.5);
  // 2.8 rad from the goal: q0 = exp(2.8 axis / 2) q_goal.
  const Eigen::Quaterniond qs =
      Eigen::Quaterniond(Eigen::AngleAxisd(2.8, Eigen::Vector3d(0.3, -0.2, 1).normalized())) *
      Eigen::Quaterniond(qg[0], qg[1], qg[2], qg[3]);
  const real q0[4] = {real(qs.w()), real(qs.x()), real(qs.y()), real(qs.z())};
  const real w0[3] = {real(-0.5), real(0.4), real(1.0)};
  const DmpStart start = start_pose(nullptr, q0, w0);
  const Recording rec = run_dmp(d, start, 1e-3, 6000);
  REQUIRE(rec.q.size() == 6001);
  const Eigen::Quaterniond goal = goal_quaternion(d, start);
  const Errors err = max_errors(rec, make_problem(d, start), goal, 1e-3, 6000);
  CHECK(err.angle < 1e-4);
  CHECK(rotation_angle(rec.q.back(), goal) < 1e-6);  // settled at the goal after 3 tau
  CHECK(rec.w.back().norm() < 1e-6);
}

TEST_CASE("angular velocity and acceleration are the exact derivatives of the quaternion",
          "[dmp][orientation]") {
  // Put chosen e, de/dt, d2e/dt2 in the state and compare dmp_read with derivatives of
  // q(t) = exp(-e(t)/2) q_goal, e(t) = e + e' t + e'' t^2 / 2, by central differences in long
  // double (delta = 3e-5: truncation and rounding ~1e-10).
  using ld = long double;
  const auto qg = axis_angle(0.7, {1, 2, 3});
  const TestDmp d = make_geometric_dmp(0, true, 10, 4, kK, 1.5, {qg[0], qg[1], qg[2], qg[3]}, 0);
  const double tau = 1.5;
  const double damping = 2 * std::sqrt(kK);
  using Q = Eigen::Quaternion<ld>;
  using V = Eigen::Matrix<ld, 3, 1>;
  const Q goal = Q(ld(qg[0]), ld(qg[1]), ld(qg[2]), ld(qg[3])).normalized();
  auto q_of = [&](const V& e) {
    const ld half = e.norm() / 2;
    const V axis = half > 0 ? V(e / e.norm()) : V(1, 0, 0);
    const Q exp_neg(std::cos(half), -std::sin(half) * axis.x(), -std::sin(half) * axis.y(),
                    -std::sin(half) * axis.z());
    return Q(exp_neg * goal);
  };
  auto sub = [](const Q& a, const Q& b) { return Q(a.coeffs() - b.coeffs()); };
  auto scale = [](const Q& a, ld c) { return Q(a.coeffs() * c); };

  for (double theta : {0.0, 1e-8, 0.2, 0.999, 1.001, 2.0, 3.1, 4.5}) {
    for (int trial = 0; trial < 3; ++trial) {
      CAPTURE(theta, trial);
      const V dir = V(std::sin(1.0 + trial), std::cos(2.0 * trial), 0.5 + 0.3 * trial).normalized();
      const V e = dir * ld(theta);
      const V ed(0.3 - 0.2 * trial, 0.7, -0.4 + 0.5 * trial);
      const V edd(-1.5, 0.8 * trial, 2.0);
      // Round the inputs to real first so that both sides see the same state.
      V er;
      V edr;
      V eddr;
      DmpState st{};
      DmpDim dims[3];
      const real q_start[4] = {qg[0], qg[1], qg[2], qg[3]};
      REQUIRE(btdmp::rt::dmp_start(st, dims, 3, d.spec, d.params.data(),
                                   start_pose(nullptr, q_start, nullptr),
                                   real(1e-3)) == DmpError::Ok);
      for (int i = 0; i < 3; ++i) {
        dims[i].y = dims[i].x = real(e[i]);
        dims[i].z = real(tau * double(ed[i]));
        er[i] = ld(dims[i].x);
        edr[i] = ld(dims[i].z) / ld(tau);
        // u such that (K (u - x) - D z) / tau^2 = e''
        dims[i].u_prev = real((tau * tau * double(edd[i]) + damping * double(dims[i].z)) / kK +
                              double(dims[i].x));
        eddr[i] = (ld(kK) * (ld(dims[i].u_prev) - er[i]) - ld(damping) * ld(dims[i].z)) /
                  (ld(tau) * ld(tau));
      }
      real q[4], w[3], wd[3];
      btdmp::rt::dmp_read(st, {nullptr, nullptr, nullptr, q, w, wd});

      const ld h = 3e-5L;
      auto e_at = [&](ld t) { return V(er + edr * t + eddr * (t * t / 2)); };
      const Q q0 = q_of(e_at(0)), qp = q_of(e_at(h)), qm = q_of(e_at(-h));
      const Q qdot = scale(sub(qp, qm), 1 / (2 * h));
      const Q qddot = scale(Q((qp.coeffs() - 2 * q0.coeffs() + qm.coeffs())), 1 / (h * h));
      const V w_ref = (scale(qdot * q0.conjugate(), 2)).vec();
      const V wd_ref = (scale(qddot * q0.conjugate(), 2)).vec();  // + 2 qdot conj(qdot): real
      const double tol_q = kFloat ? 2e-7 : 1e-15;
      const double tol = kFloat ? 2e-5 : 1e-8;
      for (int i = 0; i < 4; ++i) {
        CHECK(double(q[i]) == Approx(double(q0.coeffs()[(i + 3) % 4])).margin(tol_q));
      }
      for (int i = 0; i < 3; ++i) {
        CHECK(double(w[i]) == Approx(double(w_ref[i])).margin(tol * (1 + double(w_ref.norm()))));
        CHECK(double(wd[i]) == Approx(double(wd_ref[i])).margin(tol * (1 + double(wd_ref.norm()))));
      }
    }
  }
}

TEST_CASE("starting from a quaternion and angular velocity reads them back", "[dmp][orientation]") {
  const auto qg = axis_angle(0.5, {0, 1, 1});
  const TestDmp d =
      make_geometric_dmp(1, true, 20, 5, kK, 1, {0.0, qg[0], qg[1], qg[2], qg[3]}, 0.2);
  const Eigen::Quaterniond goal = goal_quaternion(d, start_pose(nullptr, nullptr, nullptr));
  const real y0[1] = {0};
  const real w0[3] = {real(0.7), real(-1.1), real(0.4)};
  struct Case {
    double angle;
    Eigen::Vector3d axis;
    bool negate;  // the same rotation with the other sign
  };
  for (const Case& c :
       {Case{0.0, {1, 0, 0}, false}, Case{0.3, {1, 0, 0}, true}, Case{2.0, {0.5, -1, 0.2}, false},
        Case{3.1, {0, 0.2, 1}, true}, Case{-2.9, {1, 1, 0}, false}}) {
    CAPTURE(c.angle, c.negate);
    auto q0 = axis_angle(c.angle, c.axis);
    // Compose with the goal so that the start is `angle` away from it, then maybe flip the sign.
    const Eigen::Quaterniond qs = Eigen::Quaterniond(q0[0], q0[1], q0[2], q0[3]) * goal;
    const double sign = c.negate ? -1 : 1;
    const real q_start[4] = {real(sign * qs.w()), real(sign * qs.x()), real(sign * qs.y()),
                             real(sign * qs.z())};
    DmpState st{};
    DmpDim dims[4];
    REQUIRE(btdmp::rt::dmp_start(st, dims, 4, d.spec, d.params.data(), start_pose(y0, q_start, w0),
                                 real(1e-3)) == DmpError::Ok);
    real q[4], w[3];
    btdmp::rt::dmp_read(st, {nullptr, nullptr, nullptr, q, w, nullptr});
    const double tol = kFloat ? 1e-6 : 1e-14;
    for (int i = 0; i < 4; ++i) {
      CHECK(q[i] == Approx(q_start[i]).margin(tol));  // same sign
    }
    for (int i = 0; i < 3; ++i) {
      CHECK(w[i] == Approx(w0[i]).margin(kFloat ? 1e-5 : 1e-12));
    }
    // The log error is the short way: |e0| = the rotation angle to the goal, at most pi.
    const Eigen::Vector3d e0(dims[1].y, dims[1 + 1].y, dims[1 + 2].y);
    CHECK(e0.norm() == Approx(rotation_angle(qs, goal)).margin(kFloat ? 1e-6 : 1e-12));
  }
}

namespace {

// Every field of two DMP states that a step or a read uses, compared bit for bit.
bool same_state(const DmpState& a, const DmpState& b) {
  if (a.dim_count != b.dim_count || std::memcmp(a.q_goal, b.q_goal, sizeof a.q_goal) != 0 ||
      a.s != b.s || a.steps != b.steps) {
    return false;
  }
  for (int i = 0; i < a.dim_count; ++i) {
    const DmpDim& x = a.dims[i];
    const DmpDim& y = b.dims[i];
    const real u[] = {x.y, x.x, x.z, x.y0, x.goal, x.u_prev, x.start_offset};
    const real v[] = {y.y, y.x, y.z, y.y0, y.goal, y.u_prev, y.start_offset};
    if (std::memcmp(u, v, sizeof u) != 0) return false;
  }
  return true;
}

}  // namespace

// dmp_prepare() stores the model's goal orientation normalised; a start with those constants takes
// it instead of normalising the goal again, and must be the plain start bit for bit: the state
// after the start and every sample of 300 steps. A goal override is normalised at the start
// (the prepared goal is not its goal); a zero goal is not prepared and still refused.
TEST_CASE("a prepared start takes the prepared unit goal: the same start bit for bit",
          "[dmp][orientation][prepare]") {
  const auto unit = axis_angle(1.2, {1, -0.5, 0.3});
  const double scale = 1.7;  // a goal that is not unit: the normalisation changes it
  const TestDmp d = make_geometric_dmp(
      1, true, 20, 5, kK, 1,
      {0.3, scale * unit[0], scale * unit[1], scale * unit[2], scale * unit[3]}, 0.2);
  const real dt = real(1e-3);
  btdmp::rt::DmpConstants k;
  DmpDim scratch[4];
  REQUIRE(btdmp::rt::dmp_prepare(k, d.spec, d.params.data(), 1, dt, scratch, 4) == DmpError::Ok);
  REQUIRE(k.goal_ready);
  // The stored goal: the demonstrated rotation, unit length (against the unscaled axis-angle).
  for (int i = 0; i < 4; ++i) CHECK(k.q_goal[i] == Approx(unit[i]).margin(kFloat ? 1e-6 : 1e-15));

  const real y0[1] = {real(-0.1)};
  const auto q0 = axis_angle(2.5, {0.2, 1, -0.4});
  const real w0[3] = {real(0.7), real(-1.1), real(0.4)};
  const auto other = axis_angle(-0.8, {0, 0, 1});
  const real override_goal[5] = {real(0.5), other[0], other[1], other[2], other[3]};
  for (const bool overridden : {false, true}) {
    CAPTURE(overridden);
    DmpStart plain = start_pose(y0, q0.data(), w0);
    plain.goal_override = overridden ? override_goal : nullptr;
    DmpStart fast = plain;
    fast.prepared = &k;
    DmpState a{};
    DmpState b{};
    DmpDim da[4];
    DmpDim db[4];
    REQUIRE(btdmp::rt::dmp_start(a, da, 4, d.spec, d.params.data(), plain, dt) == DmpError::Ok);
    REQUIRE(btdmp::rt::dmp_start(b, db, 4, d.spec, d.params.data(), fast, dt) == DmpError::Ok);
    REQUIRE(b.prepared == &k);  // the constants were taken
    CHECK(same_state(a, b));
    if (overridden) CHECK(std::fabs(b.q_goal[3]) == Approx(std::fabs(other[3])).margin(1e-6));
    for (int step = 0; step < 300; ++step) {
      btdmp::rt::dmp_step(a);
      btdmp::rt::dmp_step(b);
      real qa[4], wa[3], aa[3], qb[4], wb[3], ab[3];
      btdmp::rt::dmp_read(a, {nullptr, nullptr, nullptr, qa, wa, aa});
      btdmp::rt::dmp_read(b, {nullptr, nullptr, nullptr, qb, wb, ab});
      INFO("step " << step);
      REQUIRE(std::memcmp(qa, qb, sizeof qa) == 0);
      REQUIRE(std::memcmp(wa, wb, sizeof wa) == 0);
      REQUIRE(std::memcmp(aa, ab, sizeof aa) == 0);
    }
    CHECK(same_state(a, b));
  }

  // A zero goal quaternion: nothing to prepare, and the start refuses it as the plain one does.
  TestDmp zero = d;
  for (int i = 1; i < 5; ++i) zero.params[zero.spec.goal_offset + static_cast<std::size_t>(i)] = 0;
  REQUIRE(btdmp::rt::dmp_prepare(k, zero.spec, zero.params.data(), 1, dt, scratch, 4) ==
          DmpError::Ok);
  CHECK_FALSE(k.goal_ready);
  DmpStart fast = start_pose(y0, q0.data(), w0);
  fast.prepared = &k;
  DmpState st{};
  DmpDim dims[4];
  CHECK(btdmp::rt::dmp_start(st, dims, 4, zero.spec, zero.params.data(), fast, dt) ==
        DmpError::BadStart);
  // Position only: no goal orientation to prepare.
  const TestDmp pos = make_geometric_dmp(2, false, 10, 5, kK, 1, {0.1, 0.2}, 0.2);
  REQUIRE(btdmp::rt::dmp_prepare(k, pos.spec, pos.params.data(), 1, dt, scratch, 4) ==
          DmpError::Ok);
  CHECK_FALSE(k.goal_ready);
}
