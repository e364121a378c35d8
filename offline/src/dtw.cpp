// Exact DTW (two rows, optional band, early abandoning) and FastDTW. The exact kernel is
// specialised on the point dimension so that the point cost compiles to straight-line code.
#include "btdmp/learn/dtw.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace btdmp::learn {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

template <int D>
inline double point_cost(const double* p, const double* q, std::size_t dim) {
  double s = 0;
  if constexpr (D > 0) {
    for (int k = 0; k < D; ++k) {
      const double d = p[k] - q[k];
      s += d * d;
    }
  } else {
    for (std::size_t k = 0; k < dim; ++k) {
      const double d = p[k] - q[k];
      s += d * d;
    }
  }
  return std::sqrt(s);
}

void check_inputs(const Points& a, const Points& b) {
  if (a.rows() == 0 || b.rows() == 0) throw std::invalid_argument("dtw: empty sequence");
  if (a.cols() != b.cols()) throw std::invalid_argument("dtw: sequences differ in dimension");
}

// Column range [lo, hi] of row i under a Sakoe-Chiba band (band 0 = all columns).
struct BandRange {
  std::size_t n, m, band;
  double slope;
  BandRange(std::size_t n_, std::size_t m_, std::size_t band_) : n(n_), m(m_), band(band_) {
    slope = n > 1 ? static_cast<double>(m - 1) / static_cast<double>(n - 1) : 0.0;
    if (band > 0) band = std::max(band, static_cast<std::size_t>(std::ceil(slope)));
  }
  void operator()(std::size_t i, std::size_t& lo, std::size_t& hi) const {
    if (band == 0 || n == 1) {
      lo = 0;
      hi = m - 1;
      return;
    }
    const double centre = static_cast<double>(i) * slope;
    const double w = static_cast<double>(band);
    lo = static_cast<std::size_t>(std::max(0.0, std::ceil(centre - w)));
    hi = static_cast<std::size_t>(std::min(static_cast<double>(m - 1), std::floor(centre + w)));
    if (i + 1 == n) hi = m - 1;
  }
};

// cost[j] <- sqrt(cost[j]); step[j] <- cost[j] + min(prev[j], prev[j + 1]) (from above or the
// diagonal). Restrict pointers and a plain comparison let the compiler vectorise this.
void row_costs(double* __restrict cost, double* __restrict step, const double* __restrict prev,
               std::size_t lo, std::size_t hi) {
  for (std::size_t j = lo; j <= hi; ++j) {
    const double c = std::sqrt(cost[j]);
    const double up = prev[j + 1], diag = prev[j];
    cost[j] = c;
    step[j] = c + (diag < up ? diag : up);
  }
}

template <int D>
double dtw_rows(const Points& a, const Points& b, std::size_t band, double abandon_above) {
  const auto n = static_cast<std::size_t>(a.rows());
  const auto m = static_cast<std::size_t>(b.rows());
  const auto dim = static_cast<std::size_t>(a.cols());
  const BandRange range(n, m, band);
  // b by dimension (bt[k * m + j]), so that one row's point costs are a loop over j that the
  // compiler vectorises; only the min-chain along the row stays serial.
  std::vector<double> bt(dim * m);
  for (std::size_t j = 0; j < m; ++j) {
    for (std::size_t k = 0; k < dim; ++k)
      bt[k * m + j] = b(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(k));
  }
  // prev/cur hold D(i-1, j-1) at index j; index 0 is the virtual column left of the matrix.
  std::vector<double> prev(m + 1, kInf), cur(m + 1, kInf), cost(m), step(m);
  prev[0] = 0;  // the virtual corner D(-1, -1)
  const double* pa = a.data();
  const std::size_t dims = D > 0 ? static_cast<std::size_t>(D) : dim;
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t lo = 0, hi = 0;
    range(i, lo, hi);
    const double* ai = pa + i * dim;
    if constexpr (D > 0) {
      // The dimension is known: one pass, the sum in a register, vectorised across j.
      const double* __restrict b0 = bt.data();
      double* __restrict c = cost.data();
      double* __restrict st = step.data();
      const double* __restrict pv = prev.data();
      for (std::size_t j = lo; j <= hi; ++j) {
        double acc = 0;
        for (int k = 0; k < D; ++k) {
          const double d = ai[k] - b0[static_cast<std::size_t>(k) * m + j];
          acc += d * d;
        }
        const double cj = std::sqrt(acc);
        const double up = pv[j + 1], diag = pv[j];
        c[j] = cj;
        st[j] = cj + (diag < up ? diag : up);  // from above or the diagonal
      }
    } else {
      for (std::size_t j = lo; j <= hi; ++j) cost[j] = 0;
      for (std::size_t k = 0; k < dims; ++k) {
        const double ak = ai[k];
        const double* bk = bt.data() + k * m;
        for (std::size_t j = lo; j <= hi; ++j) {
          const double d = ak - bk[j];
          cost[j] += d * d;
        }
      }
      row_costs(cost.data(), step.data(), prev.data(), lo, hi);
    }
    double left = kInf;  // D(i, lo - 1)
    double row_min = kInf;
    cur[lo] = kInf;
    for (std::size_t j = lo; j <= hi; ++j) {
      left = std::min(step[j], cost[j] + left);
      cur[j + 1] = left;
      row_min = std::min(row_min, left);
    }
    if (row_min > abandon_above) return kInf;
    std::swap(prev, cur);
  }
  if (prev[m] > abandon_above) return kInf;
  return prev[m];
}

// A window of allowed cells: row i holds columns [lo[i], hi[i]], both non-decreasing in i.
struct Window {
  std::vector<std::size_t> lo, hi;
};

WarpPath dtw_window(const Points& a, const Points& b, const Window& w) {
  const auto n = static_cast<std::size_t>(a.rows());
  const auto dim = static_cast<std::size_t>(a.cols());
  std::vector<std::size_t> offset(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) offset[i + 1] = offset[i] + (w.hi[i] - w.lo[i] + 1);
  std::vector<double> cost(offset[n], kInf);
  const auto at = [&](std::size_t i, std::size_t j) {
    if (j < w.lo[i] || j > w.hi[i]) return kInf;
    return cost[offset[i] + (j - w.lo[i])];
  };
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = w.lo[i]; j <= w.hi[i]; ++j) {
      const double c = point_cost<0>(a.data() + i * dim, b.data() + j * dim, dim);
      double best = 0;
      if (i > 0 || j > 0) {
        best = kInf;
        if (i > 0) best = std::min(best, at(i - 1, j));
        if (j > 0) best = std::min(best, at(i, j - 1));
        if (i > 0 && j > 0) best = std::min(best, at(i - 1, j - 1));
      }
      cost[offset[i] + (j - w.lo[i])] = c + best;
    }
  }
  WarpPath path;
  std::size_t i = n - 1, j = w.hi[n - 1];
  path.cost = at(i, j);
  path.cells.emplace_back(i, j);
  while (i > 0 || j > 0) {
    // Prefer the diagonal on ties so that the path is as short as possible.
    const double diag = (i > 0 && j > 0) ? at(i - 1, j - 1) : kInf;
    const double up = i > 0 ? at(i - 1, j) : kInf;
    const double left = j > 0 ? at(i, j - 1) : kInf;
    if (diag <= up && diag <= left) {
      --i, --j;
    } else if (up <= left) {
      --i;
    } else {
      --j;
    }
    path.cells.emplace_back(i, j);
  }
  std::reverse(path.cells.begin(), path.cells.end());
  return path;
}

Points coarsen(const Points& p) {
  const Eigen::Index n = p.rows();
  Points out((n + 1) / 2, p.cols());
  for (Eigen::Index i = 0; i < out.rows(); ++i) {
    if (2 * i + 1 < n) {
      out.row(i) = 0.5 * (p.row(2 * i) + p.row(2 * i + 1));
    } else {
      out.row(i) = p.row(2 * i);
    }
  }
  return out;
}

// The cells of the coarse path widened by `radius` coarse cells, projected onto the fine grid.
Window expand(const WarpPath& coarse, std::size_t n_coarse, std::size_t n, std::size_t m,
              std::size_t radius) {
  std::vector<long> clo(n_coarse, std::numeric_limits<long>::max()), chi(n_coarse, -1);
  const long r = static_cast<long>(radius);
  for (const auto& [ci, cj] : coarse.cells) {
    const long I = static_cast<long>(ci), J = static_cast<long>(cj);
    for (long k = std::max(0L, I - r); k <= std::min(static_cast<long>(n_coarse) - 1, I + r); ++k) {
      const auto ks = static_cast<std::size_t>(k);
      clo[ks] = std::min(clo[ks], J - r);
      chi[ks] = std::max(chi[ks], J + r);
    }
  }
  Window w;
  w.lo.resize(n);
  w.hi.resize(n);
  const long last = static_cast<long>(m) - 1;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t c = std::min(i / 2, n_coarse - 1);
    w.lo[i] = static_cast<std::size_t>(std::clamp(2 * clo[c], 0L, last));
    w.hi[i] = static_cast<std::size_t>(std::clamp(2 * chi[c] + 1, 0L, last));
  }
  w.lo[0] = 0;
  w.hi[n - 1] = m - 1;
  for (std::size_t i = 1; i < n; ++i) w.hi[i] = std::max(w.hi[i], w.hi[i - 1]);
  for (std::size_t i = n - 1; i-- > 0;) w.lo[i] = std::min(w.lo[i], w.lo[i + 1]);
  // Consecutive rows must overlap or touch, or no path crosses from one to the next.
  for (std::size_t i = 1; i < n; ++i) w.lo[i] = std::min(w.lo[i], w.hi[i - 1] + 1);
  return w;
}

}  // namespace

double dtw_exact(const Points& a, const Points& b, std::size_t band, double abandon_above) {
  check_inputs(a, b);
  switch (a.cols()) {
    case 1:
      return dtw_rows<1>(a, b, band, abandon_above);
    case 2:
      return dtw_rows<2>(a, b, band, abandon_above);
    case 3:
      return dtw_rows<3>(a, b, band, abandon_above);
    case 4:
      return dtw_rows<4>(a, b, band, abandon_above);
    case 5:
      return dtw_rows<5>(a, b, band, abandon_above);
    case 6:
      return dtw_rows<6>(a, b, band, abandon_above);
    case 7:
      return dtw_rows<7>(a, b, band, abandon_above);
    default:
      return dtw_rows<0>(a, b, band, abandon_above);
  }
}

WarpPath dtw_path(const Points& a, const Points& b) {
  check_inputs(a, b);
  const auto n = static_cast<std::size_t>(a.rows());
  const auto m = static_cast<std::size_t>(b.rows());
  Window full{std::vector<std::size_t>(n, 0), std::vector<std::size_t>(n, m - 1)};
  return dtw_window(a, b, full);
}

WarpPath fast_dtw_path(const Points& a, const Points& b, std::size_t radius) {
  check_inputs(a, b);
  const auto n = static_cast<std::size_t>(a.rows());
  const auto m = static_cast<std::size_t>(b.rows());
  const std::size_t min_size = radius + 2;
  if (n <= min_size || m <= min_size) return dtw_path(a, b);
  const Points ca = coarsen(a), cb = coarsen(b);
  const WarpPath low = fast_dtw_path(ca, cb, radius);
  return dtw_window(a, b, expand(low, static_cast<std::size_t>(ca.rows()), n, m, radius));
}

double fast_dtw(const Points& a, const Points& b, std::size_t radius) {
  return fast_dtw_path(a, b, radius).cost;
}

double dtw(const Points& a, const Points& b, const DtwOptions& options, double abandon_above) {
  if (options.kind == DtwKind::Fast) return fast_dtw(a, b, options.radius);
  return dtw_exact(a, b, options.band, abandon_above);
}

}  // namespace btdmp::learn
