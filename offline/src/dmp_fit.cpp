// DMP fitting against the target forcing term, and rollouts through the runtime integrator.
#include "btdmp/learn/dmp_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>

#include "quat.hpp"

namespace btdmp::learn {

namespace {

// Gaussians below exp(-cutoff) relative to the largest are left out of the design matrix: the
// runtime's own cutoff, so that the fit models the very sum the runtime evaluates.
constexpr double kFitCutoff = static_cast<double>(rt::kDmpBasisCutoff);

// Right Jacobian J_r(e) = J_l(-e): the world-frame angular velocity of q = exp(-e/2) q_goal is
// -J_r(e) de/dt (the runtime inverts this map in dmp_start).
Eigen::Matrix3d right_jacobian(const Eigen::Vector3d& e) {
  return detail::left_jacobian(-e);
}

// Solves A X = B in place (B becomes X) for a symmetric positive definite A that is zero beyond
// `band` off-diagonals: Cholesky within the band (no fill-in outside it), O(n band^2).
// Returns false when A is not positive definite.
bool solve_banded(Eigen::MatrixXd a, Eigen::Index band, Eigen::MatrixXd& b) {
  const Eigen::Index n = a.rows();
  for (Eigen::Index j = 0; j < n; ++j) {
    const Eigen::Index k0 = std::max<Eigen::Index>(0, j - band);
    double d = a(j, j);
    for (Eigen::Index k = k0; k < j; ++k) d -= a(j, k) * a(j, k);
    if (!(d > 0)) return false;
    const double l = std::sqrt(d);
    a(j, j) = l;
    for (Eigen::Index i = j + 1; i <= std::min(n - 1, j + band); ++i) {
      double v = a(i, j);
      for (Eigen::Index k = std::max<Eigen::Index>(0, i - band); k < j; ++k) v -= a(i, k) * a(j, k);
      a(i, j) = v / l;
    }
  }
  for (Eigen::Index c = 0; c < b.cols(); ++c) {
    for (Eigen::Index i = 0; i < n; ++i) {  // L y = b
      double v = b(i, c);
      for (Eigen::Index k = std::max<Eigen::Index>(0, i - band); k < i; ++k) v -= a(i, k) * b(k, c);
      b(i, c) = v / a(i, i);
    }
    for (Eigen::Index i = n - 1; i >= 0; --i) {  // L^T x = y
      double v = b(i, c);
      for (Eigen::Index k = i + 1; k <= std::min(n - 1, i + band); ++k) v -= a(k, i) * b(k, c);
      b(i, c) = v / a(i, i);
    }
  }
  return true;
}

}  // namespace

LocalPolynomial local_polynomial(const std::vector<double>& t, const Eigen::MatrixXd& y,
                                 int half_window) {
  const auto n = static_cast<Eigen::Index>(t.size());
  LocalPolynomial out;
  out.value = y;
  out.first = Eigen::MatrixXd::Zero(n, y.cols());
  out.second = Eigen::MatrixXd::Zero(n, y.cols());
  out.stencil = Eigen::Matrix<double, Eigen::Dynamic, 5>::Zero(n, 5);
  Eigen::MatrixXd& d0 = out.value;
  Eigen::MatrixXd& d1 = out.first;
  Eigen::MatrixXd& d2 = out.second;
  if (n < 2) return out;
  const Eigen::Index h = std::max(1, half_window);
  const Eigen::Index w = std::min<Eigen::Index>(2 * h + 1, n);
  const double scale = (t.back() - t.front()) / static_cast<double>(n - 1);  // conditioning
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index lo = std::clamp<Eigen::Index>(i - h, 0, n - w);
    if (w == 2) {
      const double dt = t[static_cast<std::size_t>(lo + 1)] - t[static_cast<std::size_t>(lo)];
      d1.row(i) = (y.row(lo + 1) - y.row(lo)) / dt;
      out.stencil.row(i) << 2 / (dt * dt), 0, 0, (i == lo ? -1 : 1) / dt, 0;
      continue;
    }
    // Polynomial c0 + c1 r + c2 r^2 [+ c3 r^3] in r = (t - t_i) / scale by least squares over
    // the window. A centred window cancels the odd error terms, so a quadratic is O(h^2) for
    // both derivatives; a window shifted at an end is not, and takes a cubic to stay O(h^2).
    const bool centred = lo == i - h && w == 2 * h + 1;
    const Eigen::Index order = (centred || w < 4) ? 2 : 3;
    Eigen::MatrixXd v(w, order + 1);
    for (Eigen::Index k = 0; k < w; ++k) {
      const double r =
          (t[static_cast<std::size_t>(lo + k)] - t[static_cast<std::size_t>(i)]) / scale;
      double p = 1;
      for (Eigen::Index c = 0; c <= order; ++c, p *= r) v(k, c) = p;
    }
    const Eigen::MatrixXd normal = v.transpose() * v;
    const Eigen::MatrixXd coef = normal.ldlt().solve(v.transpose());  // (order+1) x w
    const Eigen::RowVectorXd c1 = coef.row(1) / scale;
    const Eigen::RowVectorXd c2 = 2.0 * coef.row(2) / (scale * scale);
    d0.row(i) = coef.row(0) * y.middleRows(lo, w);
    d1.row(i) = c1 * y.middleRows(lo, w);
    d2.row(i) = c2 * y.middleRows(lo, w);
    out.stencil.row(i) << c1.squaredNorm(), c2.squaredNorm(), c1.dot(c2), c1[i - lo], c2[i - lo];
  }
  return out;
}

std::pair<Eigen::MatrixXd, Eigen::MatrixXd> local_derivatives(const std::vector<double>& t,
                                                              const Eigen::MatrixXd& y,
                                                              int half_window) {
  LocalPolynomial p = local_polynomial(t, y, half_window);
  return {std::move(p.first), std::move(p.second)};
}

namespace {

// The positions and the log error to the segment's final orientation, y, with their
// derivatives from local polynomials over the padded window.
struct FitDerivatives {
  LocalPolynomial poly;      // over the padded window
  detail::Quat q_goal;       // the orientation goal
  Eigen::MatrixXd y;         // over the padded window, the error measured from q_goal
  Eigen::RowVectorXd y_end;  // the polynomial's value at the segment's last sample
};

FitDerivatives fit_derivatives(const PoseSeries& padded, const PoseSeries& seg, Eigen::Index offset,
                               int dims, int half_window) {
  const Eigen::Index pd = seg.pos_dims;
  const auto rows = static_cast<Eigen::Index>(seg.size());
  // The goal is the local polynomial's value at the last sample rather than the raw sample, so
  // that tracking noise on that one sample does not become a jump at the end of the motion; for
  // the orientation that takes a second pass, as e is measured from the goal.
  const auto prow = static_cast<Eigen::Index>(padded.size());
  const Eigen::Index last_row = offset + rows - 1;
  const auto error_to = [&](const detail::Quat& goal) {
    Eigen::MatrixXd y(prow, dims);
    y.leftCols(pd) = padded.position;
    for (Eigen::Index k = 0; k < prow && seg.has_orientation; ++k) {
      y.block<1, 3>(k, pd) =
          detail::log_error(goal, padded.quaternion.row(k).transpose()).transpose();
    }
    return y;
  };
  FitDerivatives out;
  out.q_goal = detail::Quat(1, 0, 0, 0);
  if (seg.has_orientation) out.q_goal = seg.quaternion.row(rows - 1).transpose();
  out.poly = local_polynomial(padded.t, error_to(out.q_goal), half_window);
  if (seg.has_orientation) {
    const Eigen::Vector3d e_end = out.poly.value.block<1, 3>(last_row, pd).transpose();
    // q = exp(-e/2) q_goal
    out.q_goal = detail::qmul(detail::exp_half(-e_end), out.q_goal).normalized();
    out.poly = local_polynomial(padded.t, error_to(out.q_goal), half_window);
  }
  out.y = error_to(out.q_goal);
  out.y_end = out.poly.value.row(last_row);
  return out;
}

// g (the smoothed end position, 0 for the orientation error), y0, and the goal as the DMP
// stores it (position, then the goal quaternion).
void set_goal(const Eigen::RowVectorXd& y_end, const detail::Quat& q_goal, FitTargets& tg) {
  const int dims = tg.dims();
  const Eigen::Index pd = tg.pos_dims;
  tg.goal.assign(static_cast<std::size_t>(dims), 0.0);
  tg.y0.resize(static_cast<std::size_t>(dims));
  for (int d = 0; d < dims; ++d) {
    if (d < pd) tg.goal[static_cast<std::size_t>(d)] = y_end[d];
    tg.y0[static_cast<std::size_t>(d)] = tg.y(0, d);
  }
  tg.goal_out.assign(tg.goal.begin(), tg.goal.begin() + pd);
  if (tg.has_orientation) tg.goal_out.insert(tg.goal_out.end(), q_goal.data(), q_goal.data() + 4);
}

// The target forcing term's a, and each sample's weight: the inverse of its noise gain,
// relative to the quietest sample.
void set_forcing(const LocalPolynomial& poly, Eigen::Index offset, double k, FitTargets& tg) {
  const int dims = tg.dims();
  const std::size_t n = tg.samples;
  // a = (tau^2 ydd + D tau yd) / K - (g - y); the target forcing term is a + (g - y0) s.
  const double damping = 2.0 * std::sqrt(k);
  tg.a = (tg.tau * tg.tau * tg.ydd + damping * tg.tau * tg.yd) / k;
  for (int d = 0; d < dims; ++d) {
    tg.a.col(d).array() -= tg.goal[static_cast<std::size_t>(d)] - tg.y.col(d).array();
  }
  // Noise gain of f_target = (tau^2/K) ydd + (D tau/K) yd + y + const at each sample.
  const double ca = tg.tau * tg.tau / k, cb = damping * tg.tau / k;
  tg.weight.resize(n);
  double quietest = std::numeric_limits<double>::infinity();
  for (std::size_t s = 0; s < n; ++s) {
    const auto m = poly.stencil.row(offset + static_cast<Eigen::Index>(s));
    const double g2 =
        ca * ca * m[1] + cb * cb * m[0] + 1 + 2 * ca * cb * m[2] + 2 * ca * m[4] + 2 * cb * m[3];
    tg.weight[s] = std::max(g2, 1e-300);
    quietest = std::min(quietest, tg.weight[s]);
  }
  for (double& w : tg.weight) w = quietest / w;
}

// The state the DMP starts from: the first sample's pose and the estimated velocities.
void set_start(const PoseSeries& seg, FitTargets& tg) {
  const Eigen::Index pd = seg.pos_dims;
  tg.start.position.resize(static_cast<std::size_t>(pd));
  tg.start.velocity.resize(static_cast<std::size_t>(pd));
  for (Eigen::Index d = 0; d < pd; ++d) {
    tg.start.position[static_cast<std::size_t>(d)] = seg.position(0, d);
    tg.start.velocity[static_cast<std::size_t>(d)] = tg.yd(0, d);
  }
  if (seg.has_orientation) {
    for (int i = 0; i < 4; ++i)
      tg.start.quaternion[static_cast<std::size_t>(i)] = seg.quaternion(0, i);
    const Eigen::Vector3d e0 = tg.y.block<1, 3>(0, pd).transpose();
    const Eigen::Vector3d ed0 = tg.yd.block<1, 3>(0, pd).transpose();
    const Eigen::Vector3d w0 = -right_jacobian(e0) * ed0;
    for (int i = 0; i < 3; ++i) tg.start.angular_velocity[static_cast<std::size_t>(i)] = w0[i];
  }
}

}  // namespace

FitTargets prepare_fit(const PoseSeries& series, const FitOptions& options, std::size_t first,
                       std::size_t last) {
  if (last == kWholeSeries) last = series.size() - 1;
  if (series.size() < 2 || last >= series.size() || last <= first) {
    throw std::invalid_argument("prepare_fit: a segment needs at least 2 samples of the series");
  }
  if (!(options.k > 0)) throw std::invalid_argument("prepare_fit: K must be > 0");
  // The derivative stencil reaches into the neighbours of the segment where there are any, so
  // that only the ends of the whole series need one-sided estimates.
  const std::size_t reach = static_cast<std::size_t>(std::max(1, options.derivative_half_window));
  const std::size_t pad_first = first > reach ? first - reach : 0;
  const std::size_t pad_last = std::min(series.size() - 1, last + reach);
  const PoseSeries padded = series.slice(pad_first, pad_last);
  const PoseSeries seg = series.slice(first, last);
  const std::size_t n = seg.size();
  const auto offset = static_cast<Eigen::Index>(first - pad_first);

  FitTargets tg;
  tg.pos_dims = seg.pos_dims;
  tg.has_orientation = seg.has_orientation;
  tg.samples = n;
  tg.tau = seg.t.back() - seg.t.front();
  tg.dt = tg.tau / static_cast<double>(n - 1);
  tg.k = options.k;
  const auto rows = static_cast<Eigen::Index>(n);

  const FitDerivatives fd =
      fit_derivatives(padded, seg, offset, tg.dims(), options.derivative_half_window);
  tg.y = fd.y.middleRows(offset, rows);
  tg.yd = fd.poly.first.middleRows(offset, rows);
  tg.ydd = fd.poly.second.middleRows(offset, rows);
  set_goal(fd.y_end, fd.q_goal, tg);
  set_forcing(fd.poly, offset, options.k, tg);
  tg.u.resize(n);
  for (std::size_t k = 0; k < n; ++k) tg.u[k] = (seg.t[k] - seg.t.front()) / tg.tau;
  set_start(seg, tg);
  return tg;
}

void make_basis(int n_basis, double alpha, double width_factor, std::vector<double>& centres,
                std::vector<double>& widths) {
  if (n_basis < 1) throw std::invalid_argument("make_basis: n_basis must be >= 1");
  const auto n = static_cast<std::size_t>(n_basis);
  centres.resize(n);
  widths.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double u = n == 1 ? 0.0 : static_cast<double>(i) / static_cast<double>(n - 1);
    centres[i] = std::exp(-alpha * u);
  }
  if (n == 1) {
    widths[0] = width_factor;
    return;
  }
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double gap = centres[i] - centres[i + 1];
    widths[i] = width_factor / (gap * gap);
  }
  widths[n - 1] = widths[n - 2];
}

namespace {

// The settle rows: past its demonstrated end (u > 1) a DMP that keeps playing (the controller's
// end hold, or an action halted late) is driven by the forcing term's extrapolation, s times the
// last bases' weights, which nothing in the segment constrains. A segment that ends in motion
// (the condition changed mid-stroke) leaves a large forcing term there: played on, the DMP
// carried on for about tau / alpha seconds, centimetres past its goal (docs/learning.md, "Past
// the end of a segment"). These rows ask for no input beyond the end, u(s) = s (m(s) - (g - y0))
// = 0, i.e. target forcing s (g - y0), over `settle` time constants of the spring (tau / sqrt(K)
// each), at the segment's sample spacing (8 to 64 rows), each of the quietest sample's weight:
// played past tau, the DMP is then the critically damped spring that settles at g.
// Only where the bases and the samples resolve that span (both spacings at most half of it):
// on a short segment (a few samples, more bases than samples) the rows cannot be met without
// weights that swing between the samples, and there the spring is fast anyway (its time
// constant is tau / sqrt(K): 3 ms for a 0.1 s segment), so the forcing's tail moves it little.
template <class AddRow>
void add_settle_rows(const FitTargets& tg, int n_basis, double alpha, const FitOptions& options,
                     const std::vector<double>& gap, std::vector<double>& f, AddRow&& add_row) {
  if (!(options.settle > 0) || tg.samples < 2 || n_basis < 2) return;
  const double span = options.settle / std::sqrt(tg.k);  // in u = t / tau
  const double sample_gap = 1.0 / static_cast<double>(tg.samples - 1);
  const double basis_gap = 1.0 / static_cast<double>(n_basis - 1);
  if (std::max(sample_gap, basis_gap) > 0.5 * span) return;
  // 8 to 64 rows: a 1 kHz recording's spacing would add thousands of rows for nothing.
  const double spacing = std::clamp(sample_gap, span / 64.0, span / 8.0);
  const auto rows = static_cast<std::size_t>(std::ceil(span / spacing - 1e-9));
  for (std::size_t j = 1; j <= rows; ++j) {
    const double s = std::exp(-alpha * (1.0 + static_cast<double>(j) * spacing));
    for (std::size_t d = 0; d < f.size(); ++d) f[d] = s * gap[d];
    add_row(s, 1.0);
  }
}

// A DMP with all but its weights: shape, timing, goal and bases.
DmpParams unweighted_dmp(const FitTargets& tg, int n_basis, double alpha,
                         const FitOptions& options) {
  DmpParams dmp;
  dmp.pos_dims = tg.pos_dims;
  dmp.has_orientation = tg.has_orientation;
  dmp.n_basis = n_basis;
  dmp.alpha = alpha;
  dmp.k = tg.k;
  dmp.tau = tg.tau;
  dmp.goal = tg.goal_out;
  make_basis(n_basis, alpha, options.width_factor, dmp.centres, dmp.widths);
  return dmp;
}

// The normal equations of the weighted least-squares fit of the weights, one row (one phase)
// at a time. Each row touches only the bases within the cutoff of its phase, so the normal
// matrix is banded and is solved as such.
class NormalEquations {
 public:
  NormalEquations(const DmpParams& dmp, int dims)
      : dmp_(dmp),
        nb_(dmp.n_basis),
        normal_(Eigen::MatrixXd::Zero(nb_, nb_)),
        rhs_(Eigen::MatrixXd::Zero(nb_, dims)),
        q_(nb_),
        r_(nb_) {}

  // One least-squares row: phase s, weight wk, target forcing f (one value per dimension).
  void add_row(double s, double wk, const std::vector<double>& f) {
    const auto [lo, hi] = active_bases(s);
    // weighted least squares: sum_k wk (r.w - f_k)^2
    // Rank-one update of the band, lower triangle only (mirrored before the solve); plain loops,
    // as these blocks are too small for Eigen's dynamic-size products to pay off.
    for (Eigen::Index j = lo; j <= hi; ++j) {
      const double rj = wk * r_[j];
      double* col = normal_.col(j).data();
      for (Eigen::Index i = j; i <= hi; ++i) col[i] += r_[i] * rj;
      double* row = rhs_.row(j).data();
      for (std::size_t d = 0; d < f.size(); ++d) row[d] += rj * f[d];
    }
  }

  // The weights, one column per dimension, with the ridge scaled to the mean diagonal.
  // Consumes the equations.
  Eigen::MatrixXd solve(double ridge) {
    normal_.triangularView<Eigen::StrictlyUpper>() = normal_.transpose();
    const double mean_diag = normal_.trace() / static_cast<double>(nb_);
    const double lambda = ridge * (mean_diag > 0 ? mean_diag : 1.0);
    normal_.diagonal().array() += lambda;
    Eigen::MatrixXd weights = rhs_;  // solved in place
    if (!solve_banded(normal_, band_, weights)) {
      Eigen::LLT<Eigen::MatrixXd> llt(normal_);  // the band solve failed: fall back to dense
      weights = llt.info() == Eigen::Success ? Eigen::MatrixXd(llt.solve(rhs_))
                                             : Eigen::MatrixXd(normal_.ldlt().solve(rhs_));
    }
    return weights;
  }

 private:
  // The bases lo..hi within the cutoff of phase s, with r_i = s psi_i / sum psi in r_.
  std::pair<Eigen::Index, Eigen::Index> active_bases(double s) {
    // q_i = h_i (s - c_i)^2 is unimodal in i for this basis (centres and spacings shrink
    // together), and its minimum moves to higher i as s decreases: walk to it from the previous
    // sample's, then widen to the bases in reach. Only those q_i are computed.
    const auto q_at = [&](Eigen::Index i) {
      const double ds = s - dmp_.centres[static_cast<std::size_t>(i)];
      return dmp_.widths[static_cast<std::size_t>(i)] * ds * ds;
    };
    double q_min = q_at(nearest_);
    while (nearest_ + 1 < nb_) {
      const double next = q_at(nearest_ + 1);
      if (next > q_min) break;
      q_min = next;
      ++nearest_;
    }
    q_[nearest_] = q_min;
    Eigen::Index lo = nearest_, hi = nearest_;
    while (lo > 0 && (q_[lo - 1] = q_at(lo - 1)) - q_min <= kFitCutoff) --lo;
    while (hi + 1 < nb_ && (q_[hi + 1] = q_at(hi + 1)) - q_min <= kFitCutoff) ++hi;
    band_ = std::max(band_, hi - lo);
    double sum = 0;
    for (Eigen::Index i = lo; i <= hi; ++i) {
      const double rel = q_[i] - q_min;
      r_[i] = rel <= kFitCutoff ? std::exp(-rel) : 0.0;
      sum += r_[i];
    }
    const double scale = s / sum;  // r_i = s psi_i / sum psi
    for (Eigen::Index i = lo; i <= hi; ++i) r_[i] *= scale;
    return {lo, hi};
  }

  const DmpParams& dmp_;  // its centres and widths
  Eigen::Index nb_;
  Eigen::MatrixXd normal_;
  // Row-major: the update for basis j touches one contiguous row of all dimensions.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rhs_;
  Eigen::VectorXd q_, r_;
  Eigen::Index band_ = 0;     // the normal matrix is zero beyond this many off-diagonals
  Eigen::Index nearest_ = 0;  // basis nearest to the phase (largest psi)
};

// Weights column d -> dmp.weights[d * n_basis + i], the runtime's layout.
void store_weights(const Eigen::MatrixXd& weights, int dims, DmpParams& dmp) {
  const Eigen::Index nb = dmp.n_basis;
  dmp.weights.resize(static_cast<std::size_t>(dims) * static_cast<std::size_t>(nb));
  for (int d = 0; d < dims; ++d) {
    for (Eigen::Index i = 0; i < nb; ++i) {
      dmp.weights[static_cast<std::size_t>(d * nb + i)] = weights(i, d);
    }
  }
}

}  // namespace

DmpParams fit_dmp(const FitTargets& tg, int n_basis, double alpha, const FitOptions& options) {
  DmpParams dmp = unweighted_dmp(tg, n_basis, alpha, options);
  const int dims = tg.dims();
  NormalEquations equations(dmp, dims);
  std::vector<double> f(static_cast<std::size_t>(dims)), gap(static_cast<std::size_t>(dims));
  for (std::size_t d = 0; d < gap.size(); ++d) gap[d] = tg.goal[d] - tg.y0[d];
  // One row per sample, target forcing a + (g - y0) s; the settle rows fill f themselves.
  const auto add_row = [&](double s, double wk) { equations.add_row(s, wk, f); };
  for (std::size_t k = 0; k < tg.samples; ++k) {
    const double s = std::exp(-alpha * tg.u[k]);
    for (std::size_t d = 0; d < f.size(); ++d) {
      f[d] = tg.a(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(d)) + s * gap[d];
    }
    add_row(s, tg.weight[k]);
  }
  add_settle_rows(tg, n_basis, alpha, options, gap, f, add_row);
  store_weights(equations.solve(options.ridge), dims, dmp);
  return dmp;
}

RuntimeDmp to_runtime(const DmpParams& dmp) {
  if (dmp.pos_dims < 0 || dmp.pos_dims > 255 || dmp.n_basis < 1 || dmp.n_basis > 65535) {
    throw std::invalid_argument("to_runtime: dimensions or basis count out of range");
  }
  const auto nb = static_cast<std::size_t>(dmp.n_basis);
  const std::size_t goal_size =
      static_cast<std::size_t>(dmp.pos_dims) + (dmp.has_orientation ? 4 : 0);
  if (dmp.goal.size() != goal_size || dmp.centres.size() != nb || dmp.widths.size() != nb ||
      dmp.weights.size() != static_cast<std::size_t>(dmp.dims()) * nb) {
    throw std::invalid_argument("to_runtime: parameter sizes do not match the DMP's shape");
  }
  RuntimeDmp out;
  out.spec.pos_dims = static_cast<std::uint8_t>(dmp.pos_dims);
  out.spec.has_orientation = dmp.has_orientation;
  out.spec.n_basis = static_cast<std::uint16_t>(dmp.n_basis);
  out.spec.alpha = static_cast<rt::real>(dmp.alpha);
  out.spec.k = static_cast<rt::real>(dmp.k);
  out.spec.tau = static_cast<rt::real>(dmp.tau);
  out.spec.goal_offset = 0;
  out.spec.basis_offset = static_cast<std::uint32_t>(goal_size);
  out.spec.weight_offset = static_cast<std::uint32_t>(goal_size + 2 * nb);
  out.params.reserve(goal_size + 2 * nb + dmp.weights.size());
  const auto append = [&](const std::vector<double>& v) {
    for (const double x : v) out.params.push_back(static_cast<rt::real>(x));
  };
  append(dmp.goal);
  append(dmp.centres);
  append(dmp.widths);
  append(dmp.weights);
  return out;
}

PoseSeries rollout(const DmpParams& dmp, const StartState& start, double dt, std::size_t samples,
                   int substeps, double t0, std::vector<StartState>* states) {
  if (samples == 0 || substeps < 1 || !(dt > 0)) {
    throw std::invalid_argument("rollout: need samples > 0, substeps >= 1 and dt > 0");
  }
  const RuntimeDmp rdmp = to_runtime(dmp);
  const auto pd = static_cast<std::size_t>(dmp.pos_dims);
  if (start.position.size() != pd || (!start.velocity.empty() && start.velocity.size() != pd)) {
    throw std::invalid_argument("rollout: start state does not match the DMP's dimensions");
  }
  std::vector<rt::real> p0(start.position.begin(), start.position.end());
  std::vector<rt::real> v0(start.velocity.begin(), start.velocity.end());
  const rt::real q0[4] = {
      static_cast<rt::real>(start.quaternion[0]), static_cast<rt::real>(start.quaternion[1]),
      static_cast<rt::real>(start.quaternion[2]), static_cast<rt::real>(start.quaternion[3])};
  const rt::real w0[3] = {static_cast<rt::real>(start.angular_velocity[0]),
                          static_cast<rt::real>(start.angular_velocity[1]),
                          static_cast<rt::real>(start.angular_velocity[2])};
  rt::DmpStart rstart{};
  rstart.position = p0.data();
  rstart.velocity = v0.empty() ? nullptr : v0.data();
  rstart.quaternion = q0;
  rstart.angular_velocity = w0;
  rstart.goal_override = nullptr;
  rstart.tau_scale = 1;

  std::vector<rt::DmpDim> dims(static_cast<std::size_t>(dmp.dims()));
  rt::DmpState state{};
  const rt::DmpError err =
      rt::dmp_start(state, dims.data(), static_cast<std::uint8_t>(dims.size()), rdmp.spec,
                    rdmp.params.data(), rstart, static_cast<rt::real>(dt / substeps));
  if (err != rt::DmpError::Ok) {
    throw std::runtime_error(std::string("rollout: the runtime rejected the DMP (dmp_start: ") +
                             rt::to_string(err) + ")");
  }

  PoseSeries out;
  out.pos_dims = dmp.pos_dims;
  out.has_orientation = dmp.has_orientation;
  const auto rows = static_cast<Eigen::Index>(samples);
  out.t.resize(samples);
  out.position.resize(rows, dmp.pos_dims);
  if (dmp.has_orientation) out.quaternion.resize(rows, 4);
  if (states != nullptr) states->assign(samples, StartState{});
  std::vector<rt::real> pos(pd), vel(pd);
  rt::real quat[4], omega[3];
  // Scoring needs the pose only; velocities are read (and cost a Jacobian) only when asked for.
  const bool full = states != nullptr;
  const rt::DmpOutput output{pos.data(), full ? vel.data() : nullptr, nullptr,
                             quat,       full ? omega : nullptr,      nullptr};
  for (std::size_t k = 0; k < samples; ++k) {
    if (k > 0) {
      for (int i = 0; i < substeps; ++i) rt::dmp_step(state);
    }
    rt::dmp_read(state, output);
    const auto r = static_cast<Eigen::Index>(k);
    out.t[k] = t0 + dt * static_cast<double>(k);
    for (std::size_t d = 0; d < pd; ++d) out.position(r, static_cast<Eigen::Index>(d)) = pos[d];
    if (dmp.has_orientation) {
      for (int i = 0; i < 4; ++i) out.quaternion(r, i) = quat[i];
    }
    if (states != nullptr) {
      StartState& st = (*states)[k];
      st.position.assign(pos.begin(), pos.end());
      st.velocity.assign(vel.begin(), vel.end());
      for (int i = 0; i < 4; ++i) st.quaternion[static_cast<std::size_t>(i)] = quat[i];
      for (int i = 0; i < 3; ++i) st.angular_velocity[static_cast<std::size_t>(i)] = omega[i];
    }
  }
  return out;
}

}  // namespace btdmp::learn
