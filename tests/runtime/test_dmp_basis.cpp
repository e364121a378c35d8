// DMP integrator, basis evaluation: the table-based exponential, the truncation of far Gaussians
// against a full evaluation (with the bound docs/dmp.md states), the window that limits the work,
// and layouts that stress it (wide Gaussians, non-monotone reach, phase beyond every centre).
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
using btdmp::rt::kDmpBasisCutoff;
using btdmp::rt::real;
using namespace btdmp::test;

namespace {

constexpr bool kFloat = sizeof(real) == sizeof(float);
constexpr double kK = 1050;
constexpr double kEps = std::numeric_limits<real>::epsilon();

double q_of(const TestDmp& d, int i, double s) {
  const double c = d.centres()[i];
  return double(d.widths()[i]) * (s - c) * (s - c);
}

struct TruncationStats {
  double worst_error = 0;  // largest |u - u_full| seen (m)
  double worst_ratio = 0;  // largest |u - u_full| / (bound + rounding allowance)
  int max_window = 0;
  bool reach_inside_window = true;  // every basis with q <= cutoff lies in [lo, hi)
  bool finite = true;
};

// Plays the DMP and compares, at every step, each input sample u = s (m + y0 - g) with the full
// evaluation of every basis. The bound (docs/dmp.md, Truncation): with q_min = min_i q_i,
//   |m - m_full| <= 2 max|w| sum_{i omitted} exp(q_min - q_i),
// where the omitted bases are those outside the window and those in it with q_i - q_min_window
// above the cutoff; plus a rounding allowance of 64 eps max|w|.
TruncationStats check_truncation(const TestDmp& d, double dt, int steps) {
  TruncationStats out;
  const real y0[8] = {};
  DmpStart start{};
  start.position = y0;
  start.tau_scale = 1;
  DmpState st{};
  DmpDim dims[8];
  REQUIRE(btdmp::rt::dmp_start(st, dims, 8, d.spec, d.params.data(), start, real(dt)) ==
          DmpError::Ok);
  const int n = d.spec.n_basis;
  const int rows = d.dims();
  double w_max = 0;
  for (int r = 0; r < rows; ++r) {
    for (int i = 0; i < n; ++i) {
      w_max = std::max(w_max, std::fabs(double(d.weights(r)[i])));
    }
  }
  std::vector<double> m(rows);
  for (int k = 0; k <= steps; ++k) {
    if (k > 0) {
      btdmp::rt::dmp_step(st);
    }
    const double s = st.s;
    full_basis_average(d, s, m.data());
    double q_min = 1e300;
    double q_min_window = 1e300;
    for (int i = 0; i < n; ++i) {
      q_min = std::min(q_min, q_of(d, i, s));
      if (i >= st.basis_lo && i < st.basis_hi) {
        q_min_window = std::min(q_min_window, q_of(d, i, s));
      }
    }
    double omitted = 0;
    for (int i = 0; i < n; ++i) {
      const double q = q_of(d, i, s);
      const bool inside = i >= st.basis_lo && i < st.basis_hi;
      if (!inside && q <= double(kDmpBasisCutoff) * (1 - 1e-6)) {
        out.reach_inside_window = false;
      }
      if (!inside || q - q_min_window > double(kDmpBasisCutoff)) {
        omitted += std::exp(q_min - q);
      }
    }
    const double allowance = s * (2 * w_max * omitted + 64 * kEps * std::max(w_max, 1.0));
    for (int r = 0; r < rows; ++r) {
      const double u_full = s * (m[r] + (0.0 - double(d.goal()[r])));
      const double err = std::fabs(double(dims[r].u_prev) - u_full);
      out.finite = out.finite && std::isfinite(double(dims[r].u_prev));
      out.worst_error = std::max(out.worst_error, err);
      if (allowance > 0) {
        out.worst_ratio = std::max(out.worst_ratio, err / allowance);
      }
    }
    out.max_window = std::max(out.max_window, int(st.basis_hi) - int(st.basis_lo));
  }
  return out;
}

}  // namespace

TEST_CASE("the table-based exponential matches std::exp on [0, 40]", "[dmp][basis]") {
  double worst = 0;
  for (int j = 0; j <= 400000; ++j) {
    const real r = real(j * 1e-4);
    const long double ref = std::exp(-static_cast<long double>(r));
    const long double got = btdmp::rt::dmp_exp_neg(r);
    worst = std::max(worst, double(std::fabs(got - ref) / ref));
  }
  // Taylor truncation 3.9e-14 (double, degree 4 on |f| <= ln2/128) or 4e-11 (float, degree 3),
  // plus a few roundings.
  CHECK(worst < (kFloat ? 4 * kEps : 4e-14 + 8 * kEps));
}

TEST_CASE("truncated basis evaluation is within its bound of the full evaluation", "[dmp][basis]") {
  SECTION("geometric layout, N = 100") {
    const TestDmp d = make_geometric_dmp(3, false, 100, 8, kK, 1, {0.1, 0.3, 0.5}, 0.5);
    const TruncationStats t = check_truncation(d, 1e-3, 1500);
    CHECK(t.reach_inside_window);
    CHECK(t.worst_ratio <= 1);
    CHECK(t.worst_error < (kFloat ? 1e-6 : 2e-8));  // measured 4.5e-9 m (double): e^-20 level
    CHECK(t.max_window <= 11);
  }
  SECTION("wide Gaussians (alpha / (N - 1) > 0.25): every basis stays in reach") {
    const TestDmp d = make_geometric_dmp(2, false, 50, 20, kK, 1, {0.1, 0.3}, 0.5);
    const TruncationStats t = check_truncation(d, 1e-3, 1500);
    CHECK(t.reach_inside_window);
    CHECK(t.worst_ratio <= 1);
    CHECK(t.max_window == 50);  // more than one 32-basis chunk
  }
  SECTION("non-monotone reach falls back to scanning every basis") {
    std::vector<double> c;
    std::vector<double> h;
    geometric_layout(40, 4, c, h);
    for (int i = 0; i < 40; ++i) {
      h[i] *= (i % 3 == 0) ? 0.05 : 1.0;  // every third one wide
    }
    const TestDmp d = make_dmp(1, false, c, h, 4, kK, 1, {0.2},
                               [](int r, int i) { return test_weight(r, i, 0.4); });
    REQUIRE(btdmp::rt::dmp_window_bound(d.spec, d.params.data()) == 40);
    const TruncationStats t = check_truncation(d, 1e-3, 1500);
    CHECK(t.reach_inside_window);
    CHECK(t.worst_ratio <= 1);
  }
  SECTION("phase above the first and below the last centre (narrow, uncovered ends)") {
    // Centres in [0.3, 0.6], narrow: at s = 1 and for s < 0.3 no basis is within the cutoff, the
    // window keeps the nearest one and the average stays finite and within the bound.
    std::vector<double> c(30);
    std::vector<double> h(30, 4e4);
    for (int i = 0; i < 30; ++i) {
      c[i] = 0.6 - 0.3 * i / 29.0;
    }
    const TestDmp d = make_dmp(1, false, c, h, 1, kK, 1, {0.2},
                               [](int r, int i) { return test_weight(r, i, 0.4); });
    const TruncationStats t = check_truncation(d, 1e-3, 3000);  // s down to e^-3 = 0.05
    CHECK(t.finite);
    CHECK(t.reach_inside_window);
    CHECK(t.worst_ratio <= 1);
  }
}

TEST_CASE("dmp_window_bound bounds the window dmp_step uses", "[dmp][basis]") {
  struct Layout {
    int n;
    double alpha;
  };
  for (const Layout& l : {Layout{100, 8}, Layout{100, 20}, Layout{50, 20}, Layout{50, 10},
                          Layout{30, 3}, Layout{10, 15}, Layout{80, 19}}) {
    CAPTURE(l.n, l.alpha);
    const TestDmp d = make_geometric_dmp(1, false, l.n, l.alpha, kK, 1, {0.1}, 0.2);
    const TruncationStats t = check_truncation(d, 1e-3, 3000);
    const int bound = btdmp::rt::dmp_window_bound(d.spec, d.params.data());
    CHECK(t.max_window <= bound);
    CHECK(t.max_window >= bound - 1);  // and is tight (the steps sample the phase finely)
  }
}
