// Test support for the DMP integrator: model builders, an independent reference integration of the
// continuous DMP (RK4 at a fine step, every basis evaluated, in double), quaternion helpers built
// on Eigen, and (last section) a driver that records what the integrator under test outputs.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "btdmp/rt/dmp.hpp"

namespace btdmp::test {

using rt::real;

// One DMP with its own parameter table, laid out as model.hpp specifies.
struct TestDmp {
  rt::DmpSpec spec{};
  std::vector<real> params;

  const real* centres() const { return params.data() + spec.basis_offset; }
  const real* widths() const { return centres() + spec.n_basis; }
  const real* weights(int dim) const {
    return params.data() + spec.weight_offset + static_cast<std::size_t>(dim) * spec.n_basis;
  }
  const real* goal() const { return params.data() + spec.goal_offset; }
  int dims() const { return rt::dmp_dim_count(spec); }
};

// Centres equally spaced in time (c_i = exp(-alpha i / (n - 1))), widths from the spacing
// (h_i = 1 / (c_i+1 - c_i)^2, the last one repeated): the layout of Ginesi et al. 2021.
inline void geometric_layout(int n, double alpha, std::vector<double>& c, std::vector<double>& h) {
  c.resize(n);
  h.resize(n);
  for (int i = 0; i < n; ++i) {
    c[i] = std::exp(-alpha * i / (n - 1.0));
  }
  for (int i = 0; i < n - 1; ++i) {
    h[i] = 1.0 / ((c[i + 1] - c[i]) * (c[i + 1] - c[i]));
  }
  h[n - 1] = h[n - 2];
}

// A smooth, deterministic weight profile per dimension (amplitude `amp` in position units).
inline double test_weight(int dim, int i, double amp) {
  return amp * std::sin(0.15 * i + 1.3 * dim) + 0.5 * amp * std::cos(0.05 * i * (dim + 1));
}

// goal: pos_dims values then (if orientation) w, x, y, z.
inline TestDmp make_dmp(int pos_dims, bool orientation, const std::vector<double>& c,
                        const std::vector<double>& h, double alpha, double k, double tau,
                        const std::vector<double>& goal,
                        const std::function<double(int, int)>& weight) {
  TestDmp d;
  const int n = static_cast<int>(c.size());
  d.spec.pos_dims = static_cast<std::uint8_t>(pos_dims);
  d.spec.has_orientation = orientation;
  d.spec.n_basis = static_cast<std::uint16_t>(n);
  d.spec.alpha = real(alpha);
  d.spec.k = real(k);
  d.spec.tau = real(tau);
  d.spec.goal_offset = 0;
  for (double g : goal) {
    d.params.push_back(real(g));
  }
  d.spec.basis_offset = static_cast<std::uint32_t>(d.params.size());
  for (double v : c) {
    d.params.push_back(real(v));
  }
  for (double v : h) {
    d.params.push_back(real(v));
  }
  d.spec.weight_offset = static_cast<std::uint32_t>(d.params.size());
  const int rows = pos_dims + (orientation ? 3 : 0);
  for (int r = 0; r < rows; ++r) {
    for (int i = 0; i < n; ++i) {
      d.params.push_back(real(weight(r, i)));
    }
  }
  return d;
}

inline TestDmp make_geometric_dmp(int pos_dims, bool orientation, int n, double alpha, double k,
                                  double tau, const std::vector<double>& goal, double amp) {
  std::vector<double> c;
  std::vector<double> h;
  geometric_layout(n, alpha, c, h);
  return make_dmp(pos_dims, orientation, c, h, alpha, k, tau, goal,
                  [amp](int dim, int i) { return test_weight(dim, i, amp); });
}

// m_d(s) = sum_i w_di psi_i(s) / sum_i psi_i(s) over every basis, psi_i = exp(-h_i (s - c_i)^2).
// Evaluated as exp(q_min - q_i), which is the same ratio and cannot underflow.
inline void full_basis_average(const TestDmp& d, double s, double* m) {
  const int n = d.spec.n_basis;
  double q_min = 1e300;
  for (int i = 0; i < n; ++i) {
    const double q = double(d.widths()[i]) * (s - d.centres()[i]) * (s - d.centres()[i]);
    q_min = std::fmin(q_min, q);
  }
  double sum = 0;
  for (int r = 0; r < d.dims(); ++r) {
    m[r] = 0;
  }
  for (int i = 0; i < n; ++i) {
    const double q = double(d.widths()[i]) * (s - d.centres()[i]) * (s - d.centres()[i]);
    const double psi = std::exp(q_min - q);
    sum += psi;
    for (int r = 0; r < d.dims(); ++r) {
      m[r] += double(d.weights(r)[i]) * psi;
    }
  }
  for (int r = 0; r < d.dims(); ++r) {
    m[r] /= sum;
  }
}

// State of the continuous DMP for every integrated dimension (positions, then log-error
// components): y, z = tau dy/dt; goal and y0 as in the formulation.
struct RefState {
  std::vector<double> y, z;
};

struct RefProblem {
  const TestDmp* dmp;
  double tau;  // effective tau (spec.tau * tau_scale)
  std::vector<double> goal, y0, z0;
};

// RK4 of   tau dz/dt = K(g - y) - D z - K(g - y0) s + K s m(s),  tau dy/dt = z,  s = e^(-alpha
// t/tau) (the phase in closed form) at step dt / substeps. Calls `sample(k, state)` at t = k dt for
// k = 0..steps, and `fine(j, state)` (if set) after every substep j (t = j dt / substeps).
inline void reference_integrate(const RefProblem& p, double dt, int steps, int substeps,
                                const std::function<void(int, const RefState&)>& sample,
                                const std::function<void(long, const RefState&)>& fine = {}) {
  const TestDmp& d = *p.dmp;
  const int dims = d.dims();
  const double k = d.spec.k;
  const double damping = 2 * std::sqrt(k);
  const double alpha = d.spec.alpha;
  const double hstep = dt / substeps;
  RefState st{p.y0, p.z0};
  std::vector<double> m0(dims), mh(dims), m1(dims);
  auto phase = [&](double t) { return std::exp(-alpha * t / p.tau); };
  full_basis_average(d, 1.0, m0.data());
  auto deriv = [&](double s, const std::vector<double>& m, const std::vector<double>& y,
                   const std::vector<double>& z, std::vector<double>& dy, std::vector<double>& dz) {
    for (int r = 0; r < dims; ++r) {
      dy[r] = z[r] / p.tau;
      dz[r] =
          (k * (p.goal[r] - y[r]) - damping * z[r] - k * (p.goal[r] - p.y0[r]) * s + k * s * m[r]) /
          p.tau;
    }
  };
  std::vector<double> k1y(dims), k1z(dims), k2y(dims), k2z(dims), k3y(dims), k3z(dims), k4y(dims),
      k4z(dims), yt(dims), zt(dims);
  sample(0, st);
  long j = 0;
  for (int step = 1; step <= steps; ++step) {
    for (int sub = 0; sub < substeps; ++sub, ++j) {
      const double t = static_cast<double>(j) * hstep;
      const double s0 = phase(t), sh = phase(t + hstep / 2), s1 = phase(t + hstep);
      full_basis_average(d, sh, mh.data());
      full_basis_average(d, s1, m1.data());
      deriv(s0, m0, st.y, st.z, k1y, k1z);
      for (int r = 0; r < dims; ++r) {
        yt[r] = st.y[r] + hstep / 2 * k1y[r];
        zt[r] = st.z[r] + hstep / 2 * k1z[r];
      }
      deriv(sh, mh, yt, zt, k2y, k2z);
      for (int r = 0; r < dims; ++r) {
        yt[r] = st.y[r] + hstep / 2 * k2y[r];
        zt[r] = st.z[r] + hstep / 2 * k2z[r];
      }
      deriv(sh, mh, yt, zt, k3y, k3z);
      for (int r = 0; r < dims; ++r) {
        yt[r] = st.y[r] + hstep * k3y[r];
        zt[r] = st.z[r] + hstep * k3z[r];
      }
      deriv(s1, m1, yt, zt, k4y, k4z);
      for (int r = 0; r < dims; ++r) {
        st.y[r] += hstep / 6 * (k1y[r] + 2 * k2y[r] + 2 * k3y[r] + k4y[r]);
        st.z[r] += hstep / 6 * (k1z[r] + 2 * k2z[r] + 2 * k3z[r] + k4z[r]);
      }
      m0 = m1;
      if (fine) {
        fine(j + 1, st);
      }
    }
    sample(step, st);
  }
}

// ---------------------------------------------------------------------------------------------
// Quaternions (Eigen, w x y z order in our arrays).

inline Eigen::Quaterniond to_eigen(const double* q) {
  return {q[0], q[1], q[2], q[3]};
}

// Rotation vector phi with exp(phi) = q, taken the short way.
inline Eigen::Vector3d rotation_vector(const Eigen::Quaterniond& q) {
  const Eigen::AngleAxisd aa(q.w() < 0 ? Eigen::Quaterniond(-q.coeffs()) : q);
  return aa.angle() * aa.axis();
}

inline Eigen::Quaterniond from_rotation_vector(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  if (angle == 0) {
    return Eigen::Quaterniond::Identity();
  }
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, phi / angle));
}

// Angle of the rotation between two orientations (sign of the quaternions ignored).
inline double rotation_angle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::Quaterniond d = a * b.conjugate();
  return 2 * std::atan2(d.vec().norm(), std::fabs(d.w()));
}

// The formulation's map from the log error to the orientation: q = exp(-e/2) q_goal.
inline Eigen::Quaterniond orientation_from_error(const Eigen::Vector3d& e,
                                                 const Eigen::Quaterniond& goal) {
  return from_rotation_vector(e).conjugate() * goal;
}

// Angular velocity (world frame) of a quaternion trajectory from samples at t - h and t + h.
inline Eigen::Vector3d angular_velocity_fd(const Eigen::Quaterniond& before,
                                           const Eigen::Quaterniond& after, double h) {
  return rotation_vector(after * before.conjugate()) / (2 * h);
}

// Start state of the reference for a DMP started from `start` (independent of the runtime: the
// log error from Eigen, its rate by differentiating it along the rotation exp(omega0 t) q0).
inline RefProblem make_problem(const TestDmp& d, const rt::DmpStart& start) {
  RefProblem p;
  p.dmp = &d;
  p.tau = double(d.spec.tau) * double(start.tau_scale);
  const real* goal = start.goal_override ? start.goal_override : d.goal();
  for (int i = 0; i < d.spec.pos_dims; ++i) {
    p.goal.push_back(goal[i]);
    p.y0.push_back(start.position[i]);
    p.z0.push_back(start.velocity ? p.tau * double(start.velocity[i]) : 0.0);
  }
  if (d.spec.has_orientation) {
    const Eigen::Quaterniond qg(goal[d.spec.pos_dims], goal[d.spec.pos_dims + 1],
                                goal[d.spec.pos_dims + 2], goal[d.spec.pos_dims + 3]);
    const Eigen::Quaterniond q0(start.quaternion[0], start.quaternion[1], start.quaternion[2],
                                start.quaternion[3]);
    auto error_at = [&](double t) {
      Eigen::Vector3d w0 = Eigen::Vector3d::Zero();
      if (start.angular_velocity) {
        w0 = Eigen::Vector3d(start.angular_velocity[0], start.angular_velocity[1],
                             start.angular_velocity[2]);
      }
      const Eigen::Quaterniond q = from_rotation_vector(w0 * t) * q0.normalized();
      return rotation_vector(qg.normalized() * q.conjugate());
    };
    const double h = 1e-6;
    const Eigen::Vector3d e0 = error_at(0);
    const Eigen::Vector3d edot = (error_at(h) - error_at(-h)) / (2 * h);
    for (int i = 0; i < 3; ++i) {
      p.goal.push_back(0);
      p.y0.push_back(e0[i]);
      p.z0.push_back(p.tau * edot[i]);
    }
  }
  return p;
}

// The goal orientation of a DMP started from `start` (the model's or the override).
inline Eigen::Quaterniond goal_quaternion(const TestDmp& d, const rt::DmpStart& start) {
  const real* g = (start.goal_override ? start.goal_override : d.goal()) + d.spec.pos_dims;
  return Eigen::Quaterniond(g[0], g[1], g[2], g[3]).normalized();
}

// ---------------------------------------------------------------------------------------------
// Driver of the integrator under test: starts it and records every output sample.

struct Recording {
  std::vector<std::vector<double>> y, v, a;  // [sample][pos dim]
  std::vector<Eigen::Quaterniond> q;
  std::vector<Eigen::Vector3d> w, wd;
  std::vector<bool> done;
};

inline void record(const rt::DmpState& st, Recording& rec) {
  const int pd = st.spec->pos_dims;
  real y[255], v[255], a[255], q[4], w[3], wd[3];
  rt::DmpOutput out{y, v, a, q, w, wd};
  rt::dmp_read(st, out);
  rec.y.emplace_back(y, y + pd);
  rec.v.emplace_back(v, v + pd);
  rec.a.emplace_back(a, a + pd);
  if (st.spec->has_orientation) {
    rec.q.emplace_back(q[0], q[1], q[2], q[3]);
    rec.w.emplace_back(w[0], w[1], w[2]);
    rec.wd.emplace_back(wd[0], wd[1], wd[2]);
  }
  rec.done.push_back(rt::dmp_done(st));
}

// Runs `steps` steps of dt; sample k is the output after k steps (sample 0 = at the start).
// To keep the final state (state_out), pass the storage for its dimensions too (dims_out, 16).
inline Recording run_dmp(const TestDmp& d, const rt::DmpStart& start, double dt, int steps,
                         rt::DmpState* state_out = nullptr, rt::DmpDim* dims_out = nullptr) {
  rt::DmpState st{};
  rt::DmpDim local[16];
  rt::DmpDim* dims = dims_out ? dims_out : local;
  Recording rec;
  if (rt::dmp_start(st, dims, 16, d.spec, d.params.data(), start, real(dt)) != rt::DmpError::Ok) {
    return rec;
  }
  record(st, rec);
  for (int k = 0; k < steps; ++k) {
    rt::dmp_step(st);
    record(st, rec);
  }
  if (state_out) {
    *state_out = st;
  }
  return rec;
}

// Largest |recorded - reference| over every sample and position dimension (m), and largest angle
// between recorded and reference orientation (rad), the reference by reference_integrate.
struct Errors {
  double position = 0;
  double angle = 0;
};

inline Errors max_errors(const Recording& rec, const RefProblem& p, const Eigen::Quaterniond& goal,
                         double dt, int steps) {
  Errors err;
  const int pd = p.dmp->spec.pos_dims;
  reference_integrate(p, dt, steps, 100, [&](int k, const RefState& r) {
    for (int i = 0; i < pd; ++i) {
      err.position = std::max(err.position, std::fabs(rec.y[k][i] - r.y[i]));
    }
    if (p.dmp->spec.has_orientation) {
      const Eigen::Vector3d e(r.y[pd], r.y[pd + 1], r.y[pd + 2]);
      err.angle = std::max(err.angle, rotation_angle(rec.q[k], orientation_from_error(e, goal)));
    }
  });
  return err;
}

}  // namespace btdmp::test
