#include "nauplius/shooting/search/direct_transcription.h"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "nauplius/core/dual.h"
#include "nauplius/core/swimmer_model.h"

namespace nauplius::shooting {

namespace {

const core::SwimmerModel kModel{2};

// SQP globalization: the largest change of any unknown (radians) in one iteration, and the
// initial weight of the ℓ1 merit function's constraint term (raised to 1.1·|μ| as needed).
constexpr double kMaxDirectStep = 0.5;
constexpr double kInitialMeritPenalty = 10.0;

// Pose increment over one interval of length h with θ linear from ta to tb (u constant): one
// RK4 step of d(x, y, φ)/dt = Σ u_i w_i(φ, θ(t)). Only φ enters the right-hand side.
template <typename S>
void StepIncrement(double h, const S& phi, const S* ta, const S* tb, S* delta) {
  const S u[2] = {(tb[0] - ta[0]) / h, (tb[1] - ta[1]) / h};
  auto rate = [&](double tau, const S& ph, S* out) {
    const S theta[2] = {ta[0] + tau * u[0], ta[1] + tau * u[1]};
    S w[6];
    core::BodyVelocities(kModel, ph, theta, w);
    for (int r = 0; r < 3; ++r) out[r] = u[0] * w[r] + u[1] * w[3 + r];
  };
  S k1[3], k2[3], k3[3], k4[3];
  rate(0.0, phi, k1);
  rate(0.5 * h, phi + (0.5 * h) * k1[2], k2);
  rate(0.5 * h, phi + (0.5 * h) * k2[2], k3);
  rate(h, phi + h * k3[2], k4);
  for (int r = 0; r < 3; ++r) delta[r] = (h / 6.0) * (k1[r] + 2.0 * k2[r] + 2.0 * k3[r] + k4[r]);
}

// Increment with its first and second derivatives in l = (φ_k, θ_k, θ_{k+1}).
struct StepDerivatives {
  double delta[3];
  double jacobian[3][5];
  double hessian[3][5][5];
};

void StepWithDerivatives(double h, double phi, const double* ta, const double* tb,
                         StepDerivatives& out) {
  using D1 = core::Dual<double, 5>;
  using D2 = core::Dual<D1, 5>;
  auto variable = [](double value, int k) {
    D2 x(D1::Variable(value, k));
    x.d[k] = D1(1.0);
    return x;
  };
  const D2 p = variable(phi, 0);
  const D2 a[2] = {variable(ta[0], 1), variable(ta[1], 2)};
  const D2 b[2] = {variable(tb[0], 3), variable(tb[1], 4)};
  D2 d[3];
  StepIncrement(h, p, a, b, d);
  for (int r = 0; r < 3; ++r) {
    out.delta[r] = d[r].v.v;
    for (int i = 0; i < 5; ++i) {
      out.jacobian[r][i] = d[r].v.d[i];
      for (int j = 0; j < 5; ++j) out.hessian[r][i][j] = d[r].d[i].d[j];
    }
  }
}

// Unknown vector layout: θ1_0, θ2_0, …, θ1_N, θ2_N, x0, y0, φ0.
struct Layout {
  int intervals;
  int size() const { return 2 * (intervals + 1) + 3; }
  int theta(int k, int leg) const { return 2 * k + leg; }
  int pose(int r) const { return 2 * (intervals + 1) + r; }
  // Index in v of state component c (0..4) at t = 0.
  int start(int c) const { return c < 3 ? pose(c) : theta(0, c - 3); }
};

Eigen::Vector3d FinalPoseOnly(const Layout& layout, double h, const Eigen::VectorXd& v) {
  Eigen::Vector3d s(v[layout.pose(0)], v[layout.pose(1)], v[layout.pose(2)]);
  for (int k = 0; k < layout.intervals; ++k) {
    double delta[3];
    StepIncrement(h, s[2], v.data() + layout.theta(k, 0), v.data() + layout.theta(k + 1, 0), delta);
    s += Eigen::Vector3d(delta[0], delta[1], delta[2]);
  }
  return s;
}

// The boundary equations c_j = a·q_c(0) + b·q_c(T) − v_j, with q(T) = (s_N, θ_N).
double BoundaryValue(const Layout& layout, const BoundaryEquation& e, const Eigen::VectorXd& v,
                     const Eigen::Vector3d& final_pose) {
  const int c = e.component;
  const double end = c < 3 ? final_pose[c] : v[layout.theta(layout.intervals, c - 3)];
  return e.at_start * v[layout.start(c)] + e.at_end * end - e.value;
}

// A = Σ u_i ∂F_i/∂q at (φ, θ) (5×5; the x, y columns are zero).
Eigen::Matrix<double, 5, 5> FieldJacobian(double phi, const double* theta, const double* u) {
  using D = core::Dual<double, 3>;
  const D p = D::Variable(phi, 0);
  const D t[2] = {D::Variable(theta[0], 1), D::Variable(theta[1], 2)};
  D w[6];
  core::BodyVelocities(kModel, p, t, w);
  Eigen::Matrix<double, 5, 5> a = Eigen::Matrix<double, 5, 5>::Zero();
  for (int r = 0; r < 3; ++r) {
    for (int j = 0; j < 3; ++j) a(r, 2 + j) = u[0] * w[r].d[j] + u[1] * w[3 + r].d[j];
  }
  return a;
}

}  // namespace

Eigen::MatrixXd IntegratePose(const Eigen::MatrixXd& theta, const Eigen::Vector3d& pose0,
                              double horizon) {
  const int n = static_cast<int>(theta.cols()) - 1;
  const double h = horizon / n;
  Eigen::MatrixXd pose(3, n + 1);
  pose.col(0) = pose0;
  for (int k = 0; k < n; ++k) {
    double delta[3];
    const double ta[2] = {theta(0, k), theta(1, k)}, tb[2] = {theta(0, k + 1), theta(1, k + 1)};
    StepIncrement(h, pose(2, k), ta, tb, delta);
    pose.col(k + 1) = pose.col(k) + Eigen::Vector3d(delta[0], delta[1], delta[2]);
  }
  return pose;
}

namespace {

// Storage reused across SQP iterations (allocating these ~n² blocks every iteration was a
// third of the run time, in the kernel's page-fault handling).
struct DerivativeWorkspace {
  std::vector<StepDerivatives> steps;
  Eigen::MatrixXd dphi;  // row k: ∂φ_k/∂v
};

void ComputeFinalPoseDerivatives(const Eigen::VectorXd& v, double horizon,
                                 const Eigen::Vector3d& nu, DerivativeWorkspace& work,
                                 FinalPoseDerivatives& out) {
  const int n = static_cast<int>(v.size()) / 2 - 2;  // intervals
  const Layout layout{n};
  if (v.size() != layout.size()) throw std::invalid_argument("direct unknowns have the wrong size");
  const double h = horizon / n;
  const int size = layout.size();
  // Forward: s_k and D = ∂s_k/∂v; keep ∂φ_k/∂v (row k of dphi) and the local derivatives.
  work.steps.resize(n);
  work.dphi.resize(n, size);
  Eigen::MatrixXd& d = out.jacobian;
  d.setZero(3, size);
  for (int r = 0; r < 3; ++r) d(r, layout.pose(r)) = 1.0;
  Eigen::Vector3d s(v[layout.pose(0)], v[layout.pose(1)], v[layout.pose(2)]);
  for (int k = 0; k < n; ++k) {
    StepDerivatives& step = work.steps[k];
    StepWithDerivatives(h, s[2], v.data() + layout.theta(k, 0), v.data() + layout.theta(k + 1, 0),
                        step);
    work.dphi.row(k) = d.row(2);
    const int columns[4] = {layout.theta(k, 0), layout.theta(k, 1), layout.theta(k + 1, 0),
                            layout.theta(k + 1, 1)};
    for (int r = 0; r < 3; ++r) {
      d.row(r) += step.jacobian[r][0] * work.dphi.row(k);
      for (int c = 0; c < 4; ++c) d(r, columns[c]) += step.jacobian[r][1 + c];
      s[r] += step.delta[r];
    }
  }
  out.pose = s;
  // Backward: ν̄_N = ν, Q_k = Σ_r ν̄_{k+1,r} ∇²Δ_k^r, ∇²(νᵀs_N) = Σ_k Φ_kᵀ Q_k Φ_k with
  // Φ_k = ∂(φ_k, θ_k, θ_{k+1})/∂v, and ν̄_k = ν̄_{k+1} + (ν̄_{k+1}·∂Δ_k/∂φ_k) e_φ.
  out.hessian.setZero(size, size);
  Eigen::Vector3d adjoint = nu;
  for (int k = n - 1; k >= 0; --k) {
    const StepDerivatives& step = work.steps[k];
    double q[5][5];
    for (int i = 0; i < 5; ++i) {
      for (int j = 0; j < 5; ++j) {
        q[i][j] = adjoint[0] * step.hessian[0][i][j] + adjoint[1] * step.hessian[1][i][j] +
                  adjoint[2] * step.hessian[2][i][j];
      }
    }
    const int columns[4] = {layout.theta(k, 0), layout.theta(k, 1), layout.theta(k + 1, 0),
                            layout.theta(k + 1, 1)};
    const auto g = work.dphi.row(k);
    out.hessian.noalias() += (q[0][0] * g.transpose()) * g;
    for (int a = 0; a < 4; ++a) {
      out.hessian.col(columns[a]) += q[0][1 + a] * g.transpose();
      out.hessian.row(columns[a]) += q[1 + a][0] * g;
      for (int b = 0; b < 4; ++b) out.hessian(columns[a], columns[b]) += q[1 + a][1 + b];
    }
    adjoint[2] += adjoint[0] * step.jacobian[0][0] + adjoint[1] * step.jacobian[1][0] +
                  adjoint[2] * step.jacobian[2][0];
  }
}

}  // namespace

FinalPoseDerivatives FinalPoseWithDerivatives(const Eigen::VectorXd& v, double horizon,
                                              const Eigen::Vector3d& nu) {
  DerivativeWorkspace work;
  FinalPoseDerivatives out;
  ComputeFinalPoseDerivatives(v, horizon, nu, work, out);
  return out;
}

DirectSolution SolveDirect(const ShootingProblem& problem, const Eigen::MatrixXd& theta_guess,
                           const Eigen::Vector3d& pose_guess, const DirectOptions& options) {
  problem.Validate();
  const int n = options.intervals;
  if (n < 2 || theta_guess.rows() != 2 || theta_guess.cols() != n + 1) {
    throw std::invalid_argument("direct guess must be 2 × (intervals + 1)");
  }
  const Layout layout{n};
  const int size = layout.size();
  const double h = problem.horizon / n;
  Eigen::VectorXd v(size);
  for (int k = 0; k <= n; ++k) v.segment<2>(layout.theta(k, 0)) = theta_guess.col(k);
  for (int r = 0; r < 3; ++r) v[layout.pose(r)] = pose_guess[r];
  // Held components: start values fixed by the BC and the symmetry gauges of the shooting
  // (the same continuous symmetries make the direct problem's Hessian singular).
  const std::vector<BoundaryEquation>& equations = problem.bc.equations();
  for (const auto& e : equations) {
    if (e.at_start != 0.0 && e.at_end == 0.0) v[layout.start(e.component)] = e.value / e.at_start;
  }
  // Linear gauge rows gᵀv = gᵀv_guess: the shooting's symmetry gauges (the same continuous
  // symmetries make the direct problem's Hessian singular), and for periodic problems a phase
  // condition orthogonal to the guess's time derivative (time shifts are a near-symmetry of
  // the discretization, exact in the limit, which leaves the reduced Hessian nearly singular).
  std::vector<Eigen::VectorXd> gauge_rows;
  const Gauges gauges = ChooseGauges(problem.bc);
  for (int index : gauges.held) {
    Eigen::VectorXd g = Eigen::VectorXd::Zero(size);
    g[layout.start(index)] = 1.0;
    gauge_rows.push_back(g);
  }
  if (gauges.time_shift_phase) {
    Eigen::VectorXd g = Eigen::VectorXd::Zero(size);
    for (int k = 0; k <= n; ++k) {
      const int previous = k == 0 ? 0 : k - 1, next = k == n ? n : k + 1;
      g.segment<2>(layout.theta(k, 0)) =
          (theta_guess.col(next) - theta_guess.col(previous)) / ((next - previous) * h);
    }
    if (g.norm() > 0.0) gauge_rows.push_back(g / g.norm());
  }
  Eigen::MatrixXd gauge_matrix(gauge_rows.size(), size);
  for (std::size_t j = 0; j < gauge_rows.size(); ++j)
    gauge_matrix.row(Eigen::Index(j)) = gauge_rows[j].transpose();
  const Eigen::VectorXd gauge_values = gauge_matrix * v;
  const int boundary_rows = static_cast<int>(equations.size());
  const int m = boundary_rows + static_cast<int>(gauge_rows.size());

  // E = Σ_k Σ_i (θ_{k+1,i} − θ_{k,i})² / h = ½ vᵀ A v with a constant banded A.
  Eigen::MatrixXd energy_hessian = Eigen::MatrixXd::Zero(size, size);
  for (int k = 0; k < n; ++k) {
    for (int leg = 0; leg < 2; ++leg) {
      const int a = layout.theta(k, leg), b = layout.theta(k + 1, leg);
      energy_hessian(a, a) += 2 / h;
      energy_hessian(b, b) += 2 / h;
      energy_hessian(a, b) -= 2 / h;
      energy_hessian(b, a) -= 2 / h;
    }
  }
  auto energy = [&](const Eigen::VectorXd& x) { return 0.5 * x.dot(energy_hessian * x); };
  auto constraints = [&](const Eigen::VectorXd& x, const Eigen::Vector3d& final_pose) {
    Eigen::VectorXd c(m);
    for (int j = 0; j < boundary_rows; ++j)
      c[j] = BoundaryValue(layout, equations[j], x, final_pose);
    c.tail(m - boundary_rows) = gauge_matrix * x - gauge_values;
    return c;
  };

  DirectSolution result;
  Eigen::VectorXd mu = Eigen::VectorXd::Zero(m);
  double penalty = kInitialMeritPenalty;
  DerivativeWorkspace work;
  FinalPoseDerivatives pose;
  Eigen::MatrixXd jacobian(m, size), hessian(size, size), q(size, size), null, hessian_null,
      reduced;
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(size, m);
  Eigen::LLT<Eigen::MatrixXd> llt(size);
  for (int iteration = 0; iteration <= options.max_iterations; ++iteration) {
    Eigen::Vector3d nu = Eigen::Vector3d::Zero();  // multipliers' weights on the final pose
    for (int j = 0; j < boundary_rows; ++j) {
      if (equations[j].component < 3) nu[equations[j].component] += mu[j] * equations[j].at_end;
    }
    ComputeFinalPoseDerivatives(v, problem.horizon, nu, work, pose);
    const Eigen::VectorXd c = constraints(v, pose.pose);
    jacobian.setZero();
    for (int j = 0; j < boundary_rows; ++j) {
      const BoundaryEquation& e = equations[j];
      jacobian(j, layout.start(e.component)) += e.at_start;
      if (e.component < 3) {
        jacobian.row(j) += e.at_end * pose.jacobian.row(e.component);
      } else {
        jacobian(j, layout.theta(n, e.component - 3)) += e.at_end;
      }
    }
    jacobian.bottomRows(m - boundary_rows) = gauge_matrix;
    const Eigen::VectorXd gradient = energy_hessian * v;
    result.constraint_violation = c.cwiseAbs().maxCoeff();
    result.optimality = (gradient + jacobian.transpose() * mu).cwiseAbs().maxCoeff() /
                        std::max(1.0, gradient.cwiseAbs().maxCoeff());
    result.iterations = iteration;
    if (result.constraint_violation <= options.constraint_tolerance &&
        result.optimality <= options.optimality_tolerance) {
      result.converged = true;
      break;
    }
    if (iteration == options.max_iterations) break;
    // Null-space SQP step: C d = −c, then the quadratic model minimized on null(C).
    hessian = energy_hessian + pose.hessian;
    qr.compute(jacobian.transpose());
    const int rank = static_cast<int>(qr.rank());
    q = qr.householderQ();
    null = q.rightCols(size - rank);
    const Eigen::VectorXd d_range =
        q.leftCols(rank) * (jacobian * q.leftCols(rank)).colPivHouseholderQr().solve(-c);
    hessian_null.noalias() = hessian * null;
    reduced.noalias() = null.transpose() * hessian_null;
    const Eigen::VectorXd reduced_gradient = null.transpose() * (gradient + hessian * d_range);
    // Far from a solution the reduced Hessian can be indefinite: shift it until it is not.
    double shift = 0.0;
    llt.compute(reduced);
    const double scale = std::max(1.0, reduced.diagonal().cwiseAbs().maxCoeff());
    while (llt.info() != Eigen::Success) {
      const double next = shift == 0.0 ? 1e-8 * scale : 10.0 * shift;
      reduced.diagonal().array() += next - shift;
      shift = next;
      llt.compute(reduced);
    }
    Eigen::VectorXd step = d_range - null * llt.solve(reduced_gradient);
    // Bound the step: far from a solution the linearized boundary equations are poor, and a
    // full step typically shrinks a loop to zero motion, where the displacement (second order
    // in the loop size) has a degenerate Jacobian and the solver cannot recover.
    const double longest = step.cwiseAbs().maxCoeff();
    if (longest > kMaxDirectStep) step *= kMaxDirectStep / longest;
    const Eigen::VectorXd mu_new = (jacobian * jacobian.transpose())
                                       .completeOrthogonalDecomposition()
                                       .solve(-jacobian * (gradient + hessian * step));
    // ℓ1 merit function with backtracking.
    penalty = std::max(penalty, 1.1 * mu_new.cwiseAbs().maxCoeff() + 1e-3);
    const double merit = energy(v) + penalty * c.lpNorm<1>();
    const double slope = gradient.dot(step) - penalty * c.lpNorm<1>();
    double alpha = 1.0;
    Eigen::VectorXd trial;
    bool accepted = false;
    while (alpha >= 1e-6) {
      trial = v + alpha * step;
      const Eigen::VectorXd trial_c = constraints(trial, FinalPoseOnly(layout, h, trial));
      if (energy(trial) + penalty * trial_c.lpNorm<1>() <=
          merit + 1e-4 * alpha * std::min(slope, 0.0)) {
        accepted = true;
        break;
      }
      alpha *= 0.5;
    }
    if (!accepted) break;  // no descent: report the current point
    const bool stalled =
        (alpha * step).cwiseAbs().maxCoeff() <= 1e-13 * std::max(1.0, v.cwiseAbs().maxCoeff());
    v = trial;
    mu += alpha * (mu_new - mu);
    if (stalled) break;
  }
  result.feasible = result.constraint_violation <= options.constraint_tolerance;
  result.times = Eigen::VectorXd::LinSpaced(n + 1, 0.0, problem.horizon);
  Eigen::MatrixXd theta(2, n + 1);
  for (int k = 0; k <= n; ++k) theta.col(k) = v.segment<2>(layout.theta(k, 0));
  result.q.resize(5, n + 1);
  result.q.topRows(3) =
      IntegratePose(theta, Eigen::Vector3d(v[layout.pose(0)], v[layout.pose(1)], v[layout.pose(2)]),
                    problem.horizon);
  result.q.bottomRows(2) = theta;
  result.u = (theta.rightCols(n) - theta.leftCols(n)) / h;
  result.energy = result.u.squaredNorm() * h;
  return result;
}

Nodes EstimateShootingNodes(const ShootingProblem& problem, const DirectSolution& direct,
                            double* fit_residual) {
  const int n = static_cast<int>(direct.u.cols());
  const double h = problem.horizon / n;
  // Integrate (pose, M) with two RK4 half steps per interval; keep q, M at grid points and
  // midpoints.
  using Matrix5 = Eigen::Matrix<double, 5, 5>;
  std::vector<Matrix5> m_grid(n + 1), m_mid(n);
  std::vector<Eigen::Matrix<double, 5, 1>> q_mid(n);
  Matrix5 m = Matrix5::Identity();
  m_grid[0] = m;
  for (int k = 0; k < n; ++k) {
    const double u[2] = {direct.u(0, k), direct.u(1, k)};
    Eigen::Vector3d pose = direct.q.col(k).head<3>();
    const Eigen::Vector2d theta0 = direct.q.col(k).tail<2>();
    auto derivative = [&](double tau, const Eigen::Vector3d& s, const Matrix5& mm,
                          Eigen::Vector3d& ds, Matrix5& dm) {
      const double theta[2] = {theta0[0] + tau * u[0], theta0[1] + tau * u[1]};
      double w[6];
      core::BodyVelocities(kModel, s[2], theta, w);
      for (int r = 0; r < 3; ++r) ds[r] = u[0] * w[r] + u[1] * w[3 + r];
      dm = -FieldJacobian(s[2], theta, u).transpose() * mm;
    };
    auto rk4 = [&](double tau0, double step) {
      Eigen::Vector3d s1, s2, s3, s4;
      Matrix5 m1, m2, m3, m4;
      derivative(tau0, pose, m, s1, m1);
      derivative(tau0 + step / 2, pose + step / 2 * s1, m + step / 2 * m1, s2, m2);
      derivative(tau0 + step / 2, pose + step / 2 * s2, m + step / 2 * m2, s3, m3);
      derivative(tau0 + step, pose + step * s3, m + step * m3, s4, m4);
      pose += step / 6 * (s1 + 2 * s2 + 2 * s3 + s4);
      m += step / 6 * (m1 + 2 * m2 + 2 * m3 + m4);
    };
    rk4(0.0, h / 2);
    q_mid[k] << pose, theta0 + h / 2 * Eigen::Vector2d(u[0], u[1]);
    m_mid[k] = m;
    rk4(h / 2, h / 2);
    m_grid[k + 1] = m;
  }
  // Least squares for p0: F_i(q_mid)ᵀ M(t_mid) p0 = u_i, plus transversality rows (weighted).
  const BoundarySystem system = problem.bc.System();
  int transversal = 0;
  for (bool t : system.transversality) transversal += t;
  Eigen::MatrixXd a(2 * n + transversal, 5);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(2 * n + transversal);
  for (int k = 0; k < n; ++k) {
    const Eigen::MatrixXd fields = core::ControlFields(kModel, q_mid[k]);
    for (int leg = 0; leg < 2; ++leg) {
      a.row(2 * k + leg) = fields.col(leg).transpose() * m_mid[k];
      b[2 * k + leg] = direct.u(leg, k);
    }
  }
  const double weight = std::sqrt(double(n));
  int row = 2 * n;
  for (int r = 0; r < 10; ++r) {
    if (!system.transversality[r]) continue;
    a.row(row) =
        weight * (system.start.block<1, 5>(r, 5) + system.end.block<1, 5>(r, 5) * m_grid[n]);
    ++row;
  }
  const Eigen::Matrix<double, 5, 1> p0 = a.colPivHouseholderQr().solve(b);
  if (fit_residual) {
    const Eigen::VectorXd misfit = (a * p0 - b).head(2 * n);
    *fit_residual = misfit.norm() / std::max(b.head(2 * n).norm(), 1e-12);
  }
  // Nodes at the shooting times, linear interpolation on the direct grid.
  Nodes nodes(10, problem.segments + 1);
  for (int j = 0; j <= problem.segments; ++j) {
    const double t = problem.node_time(j);
    const double position = std::clamp(t / h, 0.0, double(n));
    const int k = std::min(static_cast<int>(std::floor(position)), n - 1);
    const double w = position - k;
    const Eigen::Matrix<double, 5, 1> q = (1 - w) * direct.q.col(k) + w * direct.q.col(k + 1);
    const Eigen::Matrix<double, 5, 1> p = ((1 - w) * m_grid[k] + w * m_grid[k + 1]) * p0;
    nodes.col(j) << q, p;
  }
  return nodes;
}

}  // namespace nauplius::shooting
