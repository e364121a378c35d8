// An independent reference for the DMP formulation of docs/dmp.md: RK4 on the continuous system
// with every basis evaluated (no truncation), written from the equations, not from the learner or
// the runtime. Used to generate trajectories of known DMPs.
#pragma once

#include <cmath>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace btdmp::test {

struct ReferenceDmp {
  double k = 1000, alpha = 4, tau = 2;
  std::vector<double> centres, widths;
  std::vector<std::vector<double>> weights;  // per dimension
  std::vector<double> y0, goal, v0;          // per dimension; v0 = dy/dt at start

  double forcing(std::size_t d, double s) const {
    double num = 0, den = 0;
    for (std::size_t i = 0; i < centres.size(); ++i) {
      const double psi = std::exp(-widths[i] * (s - centres[i]) * (s - centres[i]));
      num += weights[d][i] * psi;
      den += psi;
    }
    return s * num / den;
  }

  // Samples y(t) at t = 0, dt, ..., (samples-1) dt with RK4 at dt / substeps.
  Eigen::MatrixXd integrate(double dt, std::size_t samples, int substeps) const {
    const std::size_t dims = y0.size();
    Eigen::MatrixXd out(static_cast<Eigen::Index>(samples), static_cast<Eigen::Index>(dims));
    const double damping = 2 * std::sqrt(k);
    const double h = dt / substeps;
    for (std::size_t d = 0; d < dims; ++d) {
      // state (y, z, s); tau y' = z, tau z' = K(g-y) - D z - K(g-y0) s + K f(s), tau s' = -alpha s
      const auto rhs = [&](const Eigen::Vector3d& x) {
        const double f = forcing(d, x[2]);
        return Eigen::Vector3d(
            x[1] / tau,
            (k * (goal[d] - x[0]) - damping * x[1] - k * (goal[d] - y0[d]) * x[2] + k * f) / tau,
            -alpha * x[2] / tau);
      };
      Eigen::Vector3d x(y0[d], tau * v0[d], 1.0);
      for (std::size_t n = 0; n < samples; ++n) {
        out(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(d)) = x[0];
        if (n + 1 == samples) break;
        for (int j = 0; j < substeps; ++j) {
          const Eigen::Vector3d k1 = rhs(x);
          const Eigen::Vector3d k2 = rhs(x + 0.5 * h * k1);
          const Eigen::Vector3d k3 = rhs(x + 0.5 * h * k2);
          const Eigen::Vector3d k4 = rhs(x + h * k3);
          x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
        }
      }
    }
    return out;
  }
};

// The learner takes a segment's last sample as the DMP's goal, but a DMP trajectory has not
// reached its goal at t = tau. This sets the goal so that it has: y at the last sample is affine
// in g (the equations are linear), so two integrations give the g with y(T) = g exactly.
inline void end_at_goal(ReferenceDmp& dmp, double dt, std::size_t samples, int substeps) {
  const std::size_t dims = dmp.y0.size();
  dmp.goal.assign(dims, 0.0);
  const Eigen::RowVectorXd ya = dmp.integrate(dt, samples, substeps).bottomRows(1);
  dmp.goal.assign(dims, 1.0);
  const Eigen::RowVectorXd yb = dmp.integrate(dt, samples, substeps).bottomRows(1);
  for (std::size_t d = 0; d < dims; ++d) {
    const auto i = static_cast<Eigen::Index>(d);
    dmp.goal[d] = ya[i] / (1.0 - (yb[i] - ya[i]));  // g = ya + (yb - ya) g
  }
}

// Centres exp(-alpha i / (N-1)), widths 1 / spacing^2 (the learner's default basis).
inline void reference_basis(ReferenceDmp& dmp, int n) {
  dmp.centres.clear();
  dmp.widths.clear();
  for (int i = 0; i < n; ++i) dmp.centres.push_back(std::exp(-dmp.alpha * i / (n - 1.0)));
  for (int i = 0; i + 1 < n; ++i) {
    const double gap =
        dmp.centres[static_cast<std::size_t>(i)] - dmp.centres[static_cast<std::size_t>(i) + 1];
    dmp.widths.push_back(1.0 / (gap * gap));
  }
  dmp.widths.push_back(dmp.widths.back());
}

// q = exp(-e/2) (x) q_goal, with Eigen's (w, x, y, z) quaternions.
inline Eigen::Quaterniond quaternion_of_error(const Eigen::Vector3d& e,
                                              const Eigen::Quaterniond& q_goal) {
  const double th = e.norm();
  const Eigen::Quaterniond r =
      th < 1e-15 ? Eigen::Quaterniond::Identity()
                 : Eigen::Quaterniond(Eigen::AngleAxisd(-th, e / th));  // exp(-e/2)
  return r * q_goal;
}

}  // namespace btdmp::test
