// DMP integrator, position part and common behaviour: accuracy against an independent RK4
// reference of the continuous formulation, dimensions, goal override, time scaling, switching,
// convergence, done, errors. Orientation: test_dmp_orientation.cpp; bases: test_dmp_basis.cpp.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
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
constexpr double kK = 1050;  // Ginesi et al.'s spring constant

double max_position_error(const Recording& rec, const RefProblem& p, double dt, int steps) {
  return max_errors(rec, p, Eigen::Quaterniond::Identity(), dt, steps).position;
}

DmpStart start_at(const real* y, const real* v) {
  DmpStart s{};
  s.position = y;
  s.velocity = v;
  s.tau_scale = 1;
  return s;
}

}  // namespace

TEST_CASE("3-D position DMP stays within 1e-5 m of the RK4 reference over a 5 s motion", "[dmp]") {
  const TestDmp d = make_geometric_dmp(3, false, 100, 8, kK, 5, {0.1, 0.3, 0.5}, 0.3);
  const real y0[3] = {real(0.4), real(-0.2), real(0.3)};
  const real v0[3] = {real(0.05), real(-0.1), real(0.02)};
  const DmpStart start = start_at(y0, v0);
  const Recording rec = run_dmp(d, start, 1e-3, 5000);
  REQUIRE(rec.y.size() == 5001);
  const double err = max_position_error(rec, make_problem(d, start), 1e-3, 5000);
  // Requirement: 1e-5 m in both builds (measured 1.4e-7 double, 3e-7 float; docs/dmp.md).
  CHECK(err < 1e-5);
}

TEST_CASE("the discretisation error is second order in dt", "[dmp]") {
  // First-order hold on the normalised forcing: halving dt quarters the error. The reference is
  // RK4 at dt / 100 (its error is ~1e-14 here).
  const TestDmp d = make_geometric_dmp(1, false, 50, 6, kK, 1, {0.2}, 0.5);
  const real y0[1] = {real(-0.1)};
  const DmpStart start = start_at(y0, nullptr);
  const RefProblem p = make_problem(d, start);
  std::vector<double> errors;
  for (double dt : {4e-3, 2e-3, 1e-3}) {
    const int steps = static_cast<int>(std::lround(1.0 / dt));
    const Recording rec = run_dmp(d, start, dt, steps);
    errors.push_back(max_position_error(rec, p, dt, steps));
  }
  CAPTURE(errors[0], errors[1], errors[2]);  // 2.4e-5, 6.0e-6, 1.5e-6 m (a fast 1 s motion)
  CHECK(errors[0] / errors[1] == Approx(4).margin(0.4));
  CHECK(errors[1] / errors[2] == Approx(4).margin(0.4));
}

TEST_CASE("position DMPs of 1, 2, 3 and 7 dimensions match the reference per dimension", "[dmp]") {
  for (int dims : {1, 2, 3, 7}) {
    CAPTURE(dims);
    std::vector<double> goal;
    std::vector<real> y0;
    std::vector<real> v0;
    for (int i = 0; i < dims; ++i) {
      goal.push_back(0.1 * i - 0.2);
      y0.push_back(real(0.3 - 0.05 * i));
      v0.push_back(real(0.02 * i));
    }
    const TestDmp d = make_geometric_dmp(dims, false, 60, 5, kK, 1, goal, 0.2);
    const DmpStart start = start_at(y0.data(), v0.data());
    const Recording rec = run_dmp(d, start, 1e-3, 1200);
    REQUIRE(rec.y.size() == 1201);
    CHECK(max_position_error(rec, make_problem(d, start), 1e-3, 1200) < 1e-5);

    // Each dimension is independent: a 1-D DMP with that dimension's row gives the same samples.
    for (int i = 0; i < dims; ++i) {
      std::vector<double> c(d.centres(), d.centres() + 60);
      std::vector<double> h(d.widths(), d.widths() + 60);
      const real* row = d.weights(i);
      const TestDmp one = make_dmp(1, false, c, h, 5, kK, 1, {goal[i]},
                                   [row](int, int j) { return double(row[j]); });
      const DmpStart s1 = start_at(&y0[i], &v0[i]);
      const Recording r1 = run_dmp(one, s1, 1e-3, 1200);
      double diff = 0;
      for (std::size_t k = 0; k < r1.y.size(); ++k) {
        diff = std::max(diff, std::fabs(r1.y[k][0] - rec.y[k][i]));
      }
      CHECK(diff <= (kFloat ? 1e-6 : 1e-14));
    }
  }
}

TEST_CASE("goal override replaces the model's goal", "[dmp]") {
  const TestDmp d = make_geometric_dmp(2, false, 40, 6, kK, 1, {0.5, 0.5}, 0.2);
  const real y0[2] = {0, 0};
  const real goal[2] = {real(-0.3), real(0.8)};
  DmpStart start = start_at(y0, nullptr);
  start.goal_override = goal;
  const Recording rec = run_dmp(d, start, 1e-3, 3000);
  CHECK(max_position_error(rec, make_problem(d, start), 1e-3, 3000) < 1e-5);
  CHECK(rec.y.back()[0] == Approx(-0.3).margin(1e-6));
  CHECK(rec.y.back()[1] == Approx(0.8).margin(1e-6));
}

TEST_CASE("tau_scale 2 plays the same path at half speed", "[dmp]") {
  const TestDmp d = make_geometric_dmp(3, false, 80, 8, kK, 1, {0.1, 0.3, 0.5}, 0.3);
  const real y0[3] = {real(0.4), real(-0.2), real(0.3)};
  const real v0[3] = {real(0.1), real(-0.2), real(0.05)};
  const real v0_half[3] = {real(0.05), real(-0.1), real(0.025)};
  const DmpStart normal = start_at(y0, v0);
  DmpStart slow = start_at(y0, v0_half);
  slow.tau_scale = 2;

  SECTION("at twice the step the samples are the same, velocities halved") {
    // Same dt / tau, so the same discrete system: equal up to rounding.
    const Recording a = run_dmp(d, normal, 1e-3, 1500);
    const Recording b = run_dmp(d, slow, 2e-3, 1500);
    double dy = 0;
    double dv = 0;
    for (std::size_t k = 0; k < a.y.size(); ++k) {
      for (int i = 0; i < 3; ++i) {
        dy = std::max(dy, std::fabs(a.y[k][i] - b.y[k][i]));
        dv = std::max(dv, std::fabs(a.v[k][i] - 2 * b.v[k][i]));
      }
    }
    CHECK(dy <= (kFloat ? 2e-6 : 1e-13));
    CHECK(dv <= (kFloat ? 2e-5 : 1e-12));
  }
  SECTION("at the same step y_slow(2t) = y(t) up to the discretisation error") {
    const Recording a = run_dmp(d, normal, 1e-3, 1500);
    const Recording b = run_dmp(d, slow, 1e-3, 3000);
    double dy = 0;
    for (std::size_t k = 0; k < a.y.size(); ++k) {
      for (int i = 0; i < 3; ++i) {
        dy = std::max(dy, std::fabs(a.y[k][i] - b.y[2 * k][i]));
      }
    }
    // Both follow the same continuous path, each within its discretisation error: 2.3e-6 m at
    // dt / tau = 1e-3 for this fast motion, a quarter of it at 5e-4 (measured difference 1.7e-6).
    CHECK(dy < 5e-6);
  }
}

TEST_CASE("a DMP started from the state of another mid-motion continues smoothly", "[dmp]") {
  const TestDmp a = make_geometric_dmp(3, true, 60, 6, kK, 2, {0.1, 0.3, 0.5, 1, 0, 0, 0}, 0.3);
  const TestDmp b =
      make_geometric_dmp(3, true, 40, 10, kK, 1.5, {-0.2, 0.1, 0.4, 0.5, 0.5, 0.5, 0.5}, -0.2);
  const real y0[3] = {0, 0, 0};
  const real q0[4] = {real(0.9238795), 0, real(0.3826834), 0};
  const real w0[3] = {real(0.3), 0, real(-0.2)};
  DmpStart sa = start_at(y0, nullptr);
  sa.quaternion = q0;
  sa.angular_velocity = w0;
  DmpDim dims_a[6];
  DmpState st_a{};
  const Recording ra = run_dmp(a, sa, 1e-3, 700, &st_a, dims_a);  // switch at t = 0.7 s
  REQUIRE(ra.y.size() == 701);

  real y[3], v[3], acc[3], q[4], w[3], wd[3];
  btdmp::rt::dmp_read(st_a, {y, v, acc, q, w, wd});
  DmpStart sb = start_at(y, v);
  sb.quaternion = q;
  sb.angular_velocity = w;
  const Recording rb = run_dmp(b, sb, 1e-3, 5);
  REQUIRE(rb.y.size() == 6);
  const double tol = kFloat ? 1e-6 : 1e-13;
  for (int i = 0; i < 3; ++i) {
    CHECK(rb.y[0][i] == Approx(y[i]).margin(tol));
    CHECK(rb.v[0][i] == Approx(v[i]).margin(tol));
    CHECK(rb.w[0][i] == Approx(w[i]).margin(kFloat ? 1e-5 : 1e-12));
  }
  // Same quaternion, same sign.
  const Eigen::Quaterniond qa(q[0], q[1], q[2], q[3]);
  CHECK((rb.q[0].coeffs() - qa.coeffs()).norm() <= (kFloat ? 1e-6 : 1e-14));
  // And the following samples are those of the continuous DMP B started from that state (only the
  // acceleration jumps at a switch: B's forcing term at s = 1 is not A's).
  const Errors err = max_errors(rb, make_problem(b, sb), goal_quaternion(b, sb), 1e-3, 5);
  CHECK(err.position < 1e-7);
  CHECK(err.angle < 1e-6);
}

TEST_CASE("with zero weights the integrator is exact and reaches the goal without overshoot",
          "[dmp]") {
  // Zero weights leave only the phase term, which the discretisation integrates exactly:
  // x'' + 2 w x' + w^2 x = w^2 x0 e^(-alpha r) in scaled time r = t / tau has the closed form
  // x = (C1 + C2 r) e^(-w r) + A e^(-alpha r), A = w^2 x0 / (w - alpha)^2.
  const double alpha = 4;
  const double tau = 1;
  const TestDmp d = make_geometric_dmp(1, false, 30, alpha, kK, tau, {1.0}, 0.0);
  const real y0[1] = {real(0.2)};
  const real v0[1] = {0};
  const Recording rec = run_dmp(d, start_at(y0, v0), 1e-3, 3000);
  const double w = std::sqrt(kK);
  const double x0 = 0.2 - 1.0;
  const double A = w * w * x0 / ((w - alpha) * (w - alpha));
  const double c1 = x0 - A;
  const double c2 = 0 + alpha * A + w * c1;  // x'(0) = z0 = 0
  double err = 0;
  bool overshoot = false;
  for (std::size_t k = 0; k < rec.y.size(); ++k) {
    const double r = static_cast<double>(k) * 1e-3 / tau;
    const double x = (c1 + c2 * r) * std::exp(-w * r) + A * std::exp(-alpha * r);
    err = std::max(err, std::fabs(rec.y[k][0] - (1.0 + x)));
    overshoot = overshoot || rec.y[k][0] > 1.0;
  }
  CHECK(err <= (kFloat ? 1e-6 : 1e-13));
  CHECK_FALSE(overshoot);
  CHECK(std::fabs(rec.y.back()[0] - 1.0) < 1e-5);  // |A| e^(-3 alpha) = 6.4e-6 at t = 3 tau
}

TEST_CASE("with weights the DMP settles at the goal", "[dmp]") {
  const TestDmp d = make_geometric_dmp(3, false, 100, 8, kK, 1, {0.1, 0.3, 0.5}, 0.5);
  const real y0[3] = {real(0.4), real(-0.2), real(0.3)};
  const Recording rec = run_dmp(d, start_at(y0, nullptr), 1e-3, 3000);
  for (int i = 0; i < 3; ++i) {
    CHECK(rec.y.back()[i] == Approx(d.goal()[i]).margin(1e-7));
    CHECK(std::fabs(rec.v.back()[i]) < 1e-6);
  }
}

TEST_CASE("outputs: velocity and acceleration are the derivatives of the position", "[dmp]") {
  const TestDmp d = make_geometric_dmp(2, false, 60, 6, kK, 1, {0.1, 0.3}, 0.3);
  const real y0[2] = {real(0.4), real(-0.2)};
  const real v0[2] = {real(0.3), real(0.1)};
  const DmpStart start = start_at(y0, v0);
  const Recording rec = run_dmp(d, start, 1e-3, 1000);
  // Against the reference state: v = z / tau, a = (K (g - y) - D z + K u) / tau^2.
  const RefProblem p = make_problem(d, start);
  double ev = 0;
  double ea = 0;
  std::vector<double> m(2);
  reference_integrate(p, 1e-3, 1000, 100, [&](int k, const RefState& r) {
    const double s = std::exp(-6.0 * k * 1e-3 / p.tau);
    full_basis_average(d, s, m.data());
    for (int i = 0; i < 2; ++i) {
      const double acc = (kK * (p.goal[i] - r.y[i]) - 2 * std::sqrt(kK) * r.z[i] -
                          kK * (p.goal[i] - p.y0[i]) * s + kK * s * m[i]) /
                         (p.tau * p.tau);
      ev = std::max(ev, std::fabs(rec.v[k][i] - r.z[i] / p.tau));
      ea = std::max(ea, std::fabs(rec.a[k][i] - acc));
    }
  });
  CHECK(ev < 1e-4);  // measured 4.7e-5 m/s
  CHECK(ea < 2e-2);  // measured 3.6e-3 m/s^2: K / tau^2 = 1050 amplifies the 1e-6 m error
}

TEST_CASE("dmp_done once t >= tau", "[dmp]") {
  const TestDmp d = make_geometric_dmp(1, false, 10, 3, kK, 0.5, {1.0}, 0.1);
  const real y0[1] = {0};
  DmpStart start = start_at(y0, nullptr);
  auto first_done = [&](double dt) {
    const Recording rec = run_dmp(d, start, dt, 2000);
    const auto it = std::find(rec.done.begin(), rec.done.end(), true);
    return static_cast<long>(it - rec.done.begin());
  };
  CHECK(first_done(1e-3) == 500);  // tau a multiple of dt: done on that step
  CHECK(first_done(3e-3) == 167);  // 166 * 3 ms < 0.5 s <= 167 * 3 ms
  start.tau_scale = 2;
  CHECK(first_done(1e-3) == 1000);
}

TEST_CASE("dmp_start rejects what it cannot run", "[dmp]") {
  const TestDmp d = make_geometric_dmp(3, true, 10, 3, kK, 1, {0, 0, 0, 1, 0, 0, 0}, 0.1);
  const real y0[3] = {0, 0, 0};
  const real q0[4] = {1, 0, 0, 0};
  const real zero_q[4] = {0, 0, 0, 0};
  DmpStart ok = start_at(y0, nullptr);
  ok.quaternion = q0;
  DmpState st{};
  DmpDim dims[6];
  const real* p = d.params.data();
  CHECK(btdmp::rt::dmp_start(st, dims, 6, d.spec, p, ok, real(1e-3)) == DmpError::Ok);
  CHECK(btdmp::rt::dmp_start(st, dims, 5, d.spec, p, ok, real(1e-3)) == DmpError::TooManyDims);
  CHECK(btdmp::rt::dmp_start(st, dims, 6, d.spec, p, ok, real(0)) == DmpError::BadStep);
  CHECK(btdmp::rt::dmp_start(st, dims, 6, d.spec, p, ok, -real(1e-3)) == DmpError::BadStep);
  DmpStart bad = ok;
  bad.position = nullptr;
  CHECK(btdmp::rt::dmp_start(st, dims, 6, d.spec, p, bad, real(1e-3)) == DmpError::BadStart);
  bad = ok;
  bad.quaternion = nullptr;
  CHECK(btdmp::rt::dmp_start(st, dims, 6, d.spec, p, bad, real(1e-3)) == DmpError::BadStart);
  bad = ok;
  bad.quaternion = zero_q;
  CHECK(btdmp::rt::dmp_start(st, dims, 6, d.spec, p, bad, real(1e-3)) == DmpError::BadStart);
  bad = ok;
  bad.tau_scale = 0;
  CHECK(btdmp::rt::dmp_start(st, dims, 6, d.spec, p, bad, real(1e-3)) == DmpError::BadStart);
  bad.tau_scale = std::numeric_limits<real>::quiet_NaN();
  CHECK(btdmp::rt::dmp_start(st, dims, 6, d.spec, p, bad, real(1e-3)) == DmpError::BadStart);
}
