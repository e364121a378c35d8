// Fitting one DMP to one trajectory segment, in exactly the runtime's formulation (docs/dmp.md,
// runtime/include/btdmp/rt/dmp.hpp), and rolling it out with the runtime's own integrator:
//
//   tau dz/dt = K (g - y) - D z - K (g - y0) s + K f(s),   tau dy/dt = z,   D = 2 sqrt(K)
//   f(s) = s sum_i w_i psi_i(s) / sum_i psi_i(s),   psi_i(s) = exp(-h_i (s - c_i)^2)
//   tau ds/dt = -alpha s
//   orientation: e = 2 log(q_goal (x) conj(q)), the same DMP on e with goal 0,
//                q = exp(-e / 2) (x) q_goal
//
// Derivatives, basis placement, K and the regularisation are described in docs/learning.md.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "btdmp/learn/demo.hpp"
#include "btdmp/rt/dmp.hpp"

namespace btdmp::learn {

// A learned DMP in double precision; the layout of goal and weights follows rt::DmpSpec.
struct DmpParams {
  int pos_dims = 0;
  bool has_orientation = false;
  int n_basis = 0;
  double alpha = 0;             // canonical system constant
  double k = 0;                 // spring constant K (D = 2 sqrt(K))
  double tau = 0;               // the demonstrated duration (s)
  std::vector<double> goal;     // pos_dims positions, then qw, qx, qy, qz when has_orientation
  std::vector<double> centres;  // n_basis, non-increasing in (0, 1]
  std::vector<double> widths;   // n_basis, > 0
  std::vector<double> weights;  // dims() rows of n_basis: positions, then e_x, e_y, e_z

  int dims() const { return pos_dims + (has_orientation ? 3 : 0); }
};

// Where a rollout starts (the demo's first sample of the segment).
struct StartState {
  std::vector<double> position;                     // pos_dims
  std::vector<double> velocity;                     // pos_dims, dx/dt
  std::array<double, 4> quaternion{1, 0, 0, 0};     // w, x, y, z
  std::array<double, 3> angular_velocity{0, 0, 0};  // rad/s, world frame
};

struct FitOptions {
  double k = 1000.0;          // spring constant K
  double ridge = 1e-8;        // ridge lambda, relative to the mean diagonal of the normal matrix
  double width_factor = 1.0;  // h_i = width_factor / (c_i - c_{i+1})^2
  int derivative_half_window = 2;  // local quadratic over 2h+1 samples for dy/dt and d2y/dt2
  // Past the segment's end the forcing is fitted to vanish over this many time constants of the
  // spring (tau / sqrt(K) each), so that a DMP played on settles at its goal like the plain
  // spring instead of extrapolating the last weights; 0 = off (docs/learning.md).
  double settle = 4.0;
};

// Everything about a segment that does not depend on (N, alpha): computed once per segment and
// shared by every candidate of the grid search.
struct FitTargets {
  int pos_dims = 0;
  bool has_orientation = false;
  std::size_t samples = 0;
  double tau = 0;  // duration of the segment
  double dt = 0;   // tau / (samples - 1): the rollout step
  double k = 0;
  std::vector<double> u;       // normalised time (t - t0) / tau of each sample
  Eigen::MatrixXd y, yd, ydd;  // samples x dims: positions then the log error e
  Eigen::MatrixXd a;           // samples x dims: (tau^2 ydd + D tau yd) / K - (g - y)
  // Least-squares weight of each sample: the inverse noise variance of its target forcing term
  // (white noise on the samples through the derivative stencil), relative to the quietest
  // sample. 1 inside a series; smaller where the stencil is one-sided at its ends.
  std::vector<double> weight;
  std::vector<double> goal;  // per dim (0 for e), then DmpParams::goal layout in goal_out
  std::vector<double> goal_out;
  std::vector<double> y0;  // per dim
  StartState start;

  int dims() const { return pos_dims + (has_orientation ? 3 : 0); }
};

// Local least-squares polynomial (Savitzky-Golay on the actual sample times) over 2h+1 samples:
// a quadratic on centred windows, a cubic on the windows shifted inward at the ends (both O(dt^2)
// for the derivatives). Value, first and second derivative at every sample, per column of y.
// `stencil` describes, per sample, the linear combination of window samples that gives the
// derivatives, for noise propagation: columns |c1|^2, |c2|^2, c1.c2, c1_i, c2_i, where c1 and c2
// are the first- and second-derivative weights over the window and c1_i, c2_i their weight on
// the sample itself.
struct LocalPolynomial {
  Eigen::MatrixXd value, first, second;
  Eigen::Matrix<double, Eigen::Dynamic, 5> stencil;
};
LocalPolynomial local_polynomial(const std::vector<double>& t, const Eigen::MatrixXd& y,
                                 int half_window);
// {first, second} of local_polynomial.
std::pair<Eigen::MatrixXd, Eigen::MatrixXd> local_derivatives(const std::vector<double>& t,
                                                              const Eigen::MatrixXd& y,
                                                              int half_window);

inline constexpr std::size_t kWholeSeries = static_cast<std::size_t>(-1);

// The targets for samples first..last of `series` (default: all of it). The derivative stencil
// uses samples just outside the segment when the series has them, so that segments inside a
// trajectory get centred estimates at their ends. The goal is the local polynomial's value at
// the segment's last sample: that sample, with its tracking noise smoothed out.
FitTargets prepare_fit(const PoseSeries& series, const FitOptions& options = {},
                       std::size_t first = 0, std::size_t last = kWholeSeries);

// Centres c_i = exp(-alpha i / (N - 1)) (equally spaced in time), widths from the spacing.
void make_basis(int n_basis, double alpha, double width_factor, std::vector<double>& centres,
                std::vector<double>& widths);

// Least-squares weights for (n_basis, alpha) against the target forcing term, all dimensions at
// once (one design matrix, one factorisation).
DmpParams fit_dmp(const FitTargets& targets, int n_basis, double alpha,
                  const FitOptions& options = {});

// The DMP as the runtime stores it: a spec and its parameter block (offsets from 0).
struct RuntimeDmp {
  rt::DmpSpec spec{};
  std::vector<rt::real> params;
};
RuntimeDmp to_runtime(const DmpParams& dmp);

// Plays the DMP with btdmp::rt::dmp_start / dmp_step / dmp_read at step dt / substeps and keeps
// every substeps-th state: `samples` samples at times t0, t0 + dt, ... Throws std::runtime_error
// if the runtime rejects the DMP or its start. velocity_out (optional) receives dx/dt and, for
// orientation, the angular velocity, in the layout of StartState.
PoseSeries rollout(const DmpParams& dmp, const StartState& start, double dt, std::size_t samples,
                   int substeps = 1, double t0 = 0, std::vector<StartState>* states = nullptr);

}  // namespace btdmp::learn
