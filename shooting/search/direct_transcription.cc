#include "nauplius/shooting/search/direct_transcription.h"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>

#include "nauplius/core/dual.h"
#include "nauplius/core/errors.h"
#include "nauplius/core/jet.h"
#include "nauplius/core/swimmer_model.h"
#include "nauplius/shooting/problem/symmetries.h"
#include "nauplius/shooting/search/direct_transcription_internal.h"

namespace nauplius::shooting {

namespace {

const core::SwimmerModel kModel{2};

// SQP globalization: the initial weight of the ℓ1 merit function's constraint term (raised to
// 1.1·|μ| as needed).
constexpr double kInitialMeritPenalty = 10.0;

// The pose increment of one interval depends on (φ_k, θ_k, θ_{k+1}) only through the legs'
// inertial angles at its ends, α_a = θ_k + φ_k and α_b = θ_{k+1} + φ_k (docs/model.md (2.2):
// M and K_i depend on α_i = θ_i + φ alone, and along the RK4 stages α moves by the leg speed
// and the φ increments), so its second-order jets carry 4 directions instead of 5.
using Jet4 = core::Jet<4>;  // value, gradient, Hessian in (α_a1, α_a2, α_b1, α_b2)

// The body velocities w(α) in any scalar (core::BodyVelocities at φ = 0, θ = α).
template <typename S>
void VelocitiesAt(const S* alpha, S* w) {
  core::BodyVelocities(kModel, S(0.0), alpha, w);
}

// For the 4-direction jets the velocities are evaluated as jets in the two angles α_1, α_2 and
// composed by the chain rule, ∇²(w∘α) = Σ ∂²w/∂α_m∂α_n ∇α_m ∇α_nᵀ + Σ ∂w/∂α_m ∇²α_m: the
// resistance solve, the costly part, then runs on 6 numbers per value instead of 15.
template <>
void VelocitiesAt<Jet4>(const Jet4* alpha, Jet4* w) {
  using Jet2 = core::Jet<2>;
  const Jet2 a[2] = {Jet2::Variable(alpha[0].v, 0), Jet2::Variable(alpha[1].v, 1)};
  Jet2 f[6];
  core::BodyVelocities(kModel, Jet2(0.0), a, f);
  for (int r = 0; r < 6; ++r) {
    Jet4& out = w[r];
    out = Jet4(f[r].v);
    for (int i = 0; i < 4; ++i) out.g[i] = f[r].g[0] * alpha[0].g[i] + f[r].g[1] * alpha[1].g[i];
    for (int i = 0, e = 0; i < 4; ++i) {
      for (int j = 0; j <= i; ++j, ++e) {
        double h = f[r].g[0] * alpha[0].h[e] + f[r].g[1] * alpha[1].h[e];
        for (int m = 0; m < 2; ++m) {
          for (int n = 0; n < 2; ++n) {
            h += f[r].hessian(m, n) * alpha[m].g[i] * alpha[n].g[j];
          }
        }
        out.h[e] = h;
      }
    }
  }
}

// Pose increment over one interval of length h with θ linear (u constant), in the inertial
// angles at its ends: one RK4 step of d(x, y, φ)/dt = Σ u_i w_i(α(t)), α(t) = α_a + t u + (φ(t)
// − φ_k).
template <typename S>
void StepIncrement(double h, const S* aa, const S* ab, S* delta) {
  const S u[2] = {(ab[0] - aa[0]) / h, (ab[1] - aa[1]) / h};
  auto rate = [&](double tau, const S& dphi, S* out) {
    const S alpha[2] = {aa[0] + tau * u[0] + dphi, aa[1] + tau * u[1] + dphi};
    S w[6];
    VelocitiesAt(alpha, w);
    for (int r = 0; r < 3; ++r) out[r] = u[0] * w[r] + u[1] * w[3 + r];
  };
  S k1[3], k2[3], k3[3], k4[3];
  rate(0.0, S(0.0), k1);
  rate(0.5 * h, (0.5 * h) * k1[2], k2);
  rate(0.5 * h, (0.5 * h) * k2[2], k3);
  rate(h, h * k3[2], k4);
  for (int r = 0; r < 3; ++r) delta[r] = (h / 6.0) * (k1[r] + 2.0 * k2[r] + 2.0 * k3[r] + k4[r]);
}

// The same from (φ_k, θ_k, θ_{k+1}).
template <typename S>
void StepIncrement(double h, const S& phi, const S* ta, const S* tb, S* delta) {
  const S aa[2] = {ta[0] + phi, ta[1] + phi}, ab[2] = {tb[0] + phi, tb[1] + phi};
  StepIncrement(h, aa, ab, delta);
}

}  // namespace

namespace direct_internal {

// Jets in (α_a1, α_a2, α_b1, α_b2), mapped back to l = (φ_k, θ_k, θ_{k+1}) by α_m = φ + l_{1+m}:
// ∂/∂φ = Σ_m ∂/∂α_m, ∂/∂l_{1+m} = ∂/∂α_m, and the Hessian Tᵀ H T for that linear map.
void StepWithDerivatives(double h, double phi, const double* ta, const double* tb,
                         StepDerivatives& out) {
  const Jet4 aa[2] = {Jet4::Variable(ta[0] + phi, 0), Jet4::Variable(ta[1] + phi, 1)};
  const Jet4 ab[2] = {Jet4::Variable(tb[0] + phi, 2), Jet4::Variable(tb[1] + phi, 3)};
  Jet4 d[3];
  StepIncrement(h, aa, ab, d);
  for (int r = 0; r < 3; ++r) {
    out.delta[r] = d[r].v;
    double total = 0.0;
    for (int m = 0; m < 4; ++m) {
      out.jacobian[r][1 + m] = d[r].g[m];
      total += d[r].g[m];
    }
    out.jacobian[r][0] = total;
    double all = 0.0;
    for (int i = 0; i < 4; ++i) {
      double row = 0.0;
      for (int j = 0; j < 4; ++j) {
        out.hessian[r][1 + i][1 + j] = d[r].hessian(i, j);
        row += d[r].hessian(i, j);
      }
      out.hessian[r][1 + i][0] = out.hessian[r][0][1 + i] = row;
      all += row;
    }
    out.hessian[r][0][0] = all;
  }
}

Eigen::Vector3d StepIncrementValue(double h, double phi, const double* ta, const double* tb) {
  double delta[3];
  StepIncrement(h, phi, ta, tb, delta);
  return Eigen::Vector3d(delta[0], delta[1], delta[2]);
}

}  // namespace direct_internal

namespace {

using direct_internal::Layout;
using direct_internal::StepDerivatives;
using direct_internal::StepWithDerivatives;

Eigen::Vector3d FinalPoseOnly(const Layout& layout, double h, const Eigen::VectorXd& v) {
  Eigen::Vector3d s(v[layout.pose(0)], v[layout.pose(1)], v[layout.pose(2)]);
  for (int k = 0; k < layout.intervals; ++k) {
    double delta[3];
    StepIncrement(h, s[2], v.data() + layout.theta(k, 0), v.data() + layout.theta(k + 1, 0), delta);
    s += Eigen::Vector3d(delta[0], delta[1], delta[2]);
  }
  return s;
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

// Forward: s_k and D = ∂s_k/∂v; keep ∂φ_k/∂v (row k of dphi) and the local derivatives.
void ForwardPass(const Eigen::VectorXd& v, double horizon, DerivativeWorkspace& work,
                 FinalPoseDerivatives& out) {
  const int n = static_cast<int>(v.size()) / 2 - 2;  // intervals
  const Layout layout{n};
  if (v.size() != layout.size()) throw core::InputError("direct unknowns have the wrong size");
  const double h = horizon / n;
  const int size = layout.size();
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
}

// Backward, after ForwardPass: ν̄_N = ν, Q_k = Σ_r ν̄_{k+1,r} ∇²Δ_k^r, ∇²(νᵀs_N) =
// Σ_k Φ_kᵀ Q_k Φ_k with Φ_k = ∂(φ_k, θ_k, θ_{k+1})/∂v, and ν̄_k = ν̄_{k+1} +
// (ν̄_{k+1}·∂Δ_k/∂φ_k) e_φ.
void BackwardPass(const Eigen::Vector3d& nu, const DerivativeWorkspace& work,
                  FinalPoseDerivatives& out) {
  const int n = static_cast<int>(work.steps.size());
  const Layout layout{n};
  out.hessian.setZero(layout.size(), layout.size());
  Eigen::Vector3d adjoint = nu;
  Eigen::VectorXd curvature(n);  // Q_k's (φ_k, φ_k) entries: Σ_k Q_k,00 g_k g_kᵀ in one product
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
    curvature[k] = q[0][0];
    for (int a = 0; a < 4; ++a) {
      out.hessian.col(columns[a]) += q[0][1 + a] * g.transpose();
      out.hessian.row(columns[a]) += q[1 + a][0] * g;
      for (int b = 0; b < 4; ++b) out.hessian(columns[a], columns[b]) += q[1 + a][1 + b];
    }
    adjoint[2] += adjoint[0] * step.jacobian[0][0] + adjoint[1] * step.jacobian[1][0] +
                  adjoint[2] * step.jacobian[2][0];
  }
  const Eigen::MatrixXd scaled = curvature.asDiagonal() * work.dphi;
  out.hessian.noalias() += work.dphi.transpose() * scaled;
}

void ComputeFinalPoseDerivatives(const Eigen::VectorXd& v, double horizon,
                                 const Eigen::Vector3d& nu, DerivativeWorkspace& work,
                                 FinalPoseDerivatives& out) {
  ForwardPass(v, horizon, work, out);
  BackwardPass(nu, work, out);
}

}  // namespace

FinalPoseDerivatives FinalPoseWithDerivatives(const Eigen::VectorXd& v, double horizon,
                                              const Eigen::Vector3d& nu) {
  DerivativeWorkspace work;
  FinalPoseDerivatives out;
  ComputeFinalPoseDerivatives(v, horizon, nu, work, out);
  return out;
}

namespace {

// min Σ h|u_k|² subject to the BC's boundary equations and the gauge rows, optionally with
// the box as bounds on the angles: SQP with the exact Hessian of the Lagrangian, null-space
// QP steps with an active set of bounds, ℓ1 merit function with backtracking.
class DirectSqp {
 public:
  DirectSqp(const ShootingProblem& problem, const DirectOptions& options,
            const Eigen::MatrixXd& theta_guess, const Eigen::Vector3d& pose_guess)
      : problem_(problem),
        options_(options),
        layout_{options.intervals},
        size_(layout_.size()),
        h_(problem.horizon / options.intervals),
        equations_(problem.bc.equations()) {
    SetUpUnknowns(theta_guess, pose_guess);
    SetUpBounds();  // clips the start into the box before the gauges hold any of its values
    SetUpGaugeRows(theta_guess);
    SetUpEnergy();
  }

  // Without the box: one SQP run. With it, the box is an exterior quadratic penalty whose
  // weight grows by kBoxWeightGrowth per run (each run warm-started from the last), so the
  // angles end within ~1e-6 of the faces they rest on (docs/box.md §B8).
  DirectSolution Run() {
    DirectSolution result;
    mu_ = Eigen::VectorXd::Zero(m_);
    if (!options_.box) return Finish(RunSqp(result));
    for (box_weight_ = kFirstBoxWeight; box_weight_ <= kLastBoxWeight;
         box_weight_ *= kBoxWeightGrowth) {
      penalty_ = kInitialMeritPenalty;
      RunSqp(result);
      if (!result.converged && result.termination != DirectTermination::kStalled) break;
    }
    return Finish(result);
  }

  DirectSolution& RunSqp(DirectSolution& result) {
    result.converged = false;
    for (int iteration = 0; iteration <= options_.max_iterations; ++iteration) {
      Linearize();
      result.iterations = iteration;
      if (CheckConvergence(result)) break;
      if (iteration == options_.max_iterations) {
        result.termination = DirectTermination::kMaxIterations;
        break;
      }
      if (options_.stop.stop_requested()) {
        result.termination = DirectTermination::kStopped;
        break;
      }
      if (options_.abandon_after > 0 && iteration >= options_.abandon_after &&
          result.constraint_violation > options_.abandon_violation) {
        result.termination = DirectTermination::kAbandoned;
        break;
      }
      Eigen::VectorXd mu_new;
      Eigen::VectorXd step = QpStep(mu_new);
      double alpha = 1.0;
      if (!LineSearch(step, mu_new, alpha)) {
        result.termination = DirectTermination::kLineSearchFailure;  // report the current point
        break;
      }
      const bool stalled =
          (alpha * step).cwiseAbs().maxCoeff() <= 1e-13 * std::max(1.0, v_.cwiseAbs().maxCoeff());
      v_ += alpha * step;
      mu_ += alpha * (mu_new - mu_);
      if (stalled) {
        result.termination = DirectTermination::kStalled;
        break;
      }
    }
    return result;
  }

 private:
  void SetUpUnknowns(const Eigen::MatrixXd& theta_guess, const Eigen::Vector3d& pose_guess) {
    v_ = direct_internal::InitialUnknowns(problem_, layout_, theta_guess, pose_guess);
  }

  void SetUpGaugeRows(const Eigen::MatrixXd& theta_guess) {
    gauge_matrix_ = direct_internal::GaugeRows(problem_, options_, layout_, theta_guess);
    gauge_values_ = gauge_matrix_ * v_;
    boundary_rows_ = static_cast<int>(equations_.size());
    m_ = boundary_rows_ + static_cast<int>(gauge_matrix_.rows());
  }

  void SetUpEnergy() { energy_hessian_ = direct_internal::EnergyHessian(layout_, h_); }

  void SetUpBounds() {
    constexpr double kInfinity = std::numeric_limits<double>::infinity();
    lower_ = Eigen::VectorXd::Constant(size_, -kInfinity);
    upper_ = Eigen::VectorXd::Constant(size_, kInfinity);
    if (!options_.box) return;
    constexpr double kPi = std::numbers::pi;
    for (int k = 0; k <= layout_.intervals; ++k) {
      lower_[layout_.theta(k, 0)] = 0.0;
      upper_[layout_.theta(k, 0)] = kPi;
      lower_[layout_.theta(k, 1)] = kPi;
      upper_[layout_.theta(k, 1)] = 2 * kPi;
      box_angles_.push_back(layout_.theta(k, 0));
      box_angles_.push_back(layout_.theta(k, 1));
    }
    ClipToBounds(v_);
  }
  void ClipToBounds(Eigen::VectorXd& x) const { x = x.cwiseMax(lower_).cwiseMin(upper_); }

  // Σ h|u|², plus with the box ρ·h·Σ (distance of an angle outside its bounds)².
  double Energy(const Eigen::VectorXd& x) const {
    double penalty = 0.0;
    for (int j : box_angles_) {
      const double out = std::max({lower_[j] - x[j], x[j] - upper_[j], 0.0});
      penalty += out * out;
    }
    return 0.5 * x.dot(energy_hessian_ * x) + box_weight_ * h_ * penalty;
  }
  // The penalty's gradient and (diagonal) Hessian at v_.
  void AddBoxPenalty(Eigen::VectorXd& gradient, Eigen::MatrixXd& hessian) const {
    for (int j : box_angles_) {
      const double below = lower_[j] - v_[j], above = v_[j] - upper_[j];
      if (below <= 0.0 && above <= 0.0) continue;
      gradient[j] += 2.0 * box_weight_ * h_ * (below > 0.0 ? -below : above);
      hessian(j, j) += 2.0 * box_weight_ * h_;
    }
  }
  Eigen::VectorXd Constraints(const Eigen::VectorXd& x, const Eigen::Vector3d& final_pose) const {
    Eigen::VectorXd c(m_);
    for (int j = 0; j < boundary_rows_; ++j)
      c[j] = direct_internal::BoundaryValue(layout_, equations_[j], x, final_pose);
    c.tail(m_ - boundary_rows_) = gauge_matrix_ * x - gauge_values_;
    return c;
  }

  // c, its Jacobian, the gradient of E and the Hessian of the Lagrangian at v.
  void Linearize() {
    const Eigen::Vector3d nu = direct_internal::PoseMultiplierWeights(equations_, mu_.data());
    ComputeFinalPoseDerivatives(v_, problem_.horizon, nu, work_, pose_);
    c_ = Constraints(v_, pose_.pose);
    jacobian_.setZero(m_, size_);
    for (int j = 0; j < boundary_rows_; ++j) {
      jacobian_.row(j) =
          direct_internal::BoundaryGradient(layout_, equations_[j], pose_.jacobian).transpose();
    }
    jacobian_.bottomRows(m_ - boundary_rows_) = gauge_matrix_;
    gradient_ = energy_hessian_ * v_;
    hessian_ = energy_hessian_ + pose_.hessian;
    AddBoxPenalty(gradient_, hessian_);
  }

  // ∂L/∂v (with the box: of the penalized energy).
  Eigen::VectorXd ReducedStationarity() const { return gradient_ + jacobian_.transpose() * mu_; }

  bool CheckConvergence(DirectSolution& result) const {
    result.constraint_violation = c_.cwiseAbs().maxCoeff();
    result.violation_history.push_back(result.constraint_violation);
    // Relative to the energy's own gradient: the box penalty's grows with its weight.
    result.optimality = ReducedStationarity().cwiseAbs().maxCoeff() /
                        std::max(1.0, (energy_hessian_ * v_).cwiseAbs().maxCoeff());
    if (result.constraint_violation <= options_.constraint_tolerance &&
        result.optimality <= options_.optimality_tolerance) {
      result.converged = true;
      result.termination = DirectTermination::kConverged;
      return true;
    }
    return false;
  }

  // The equality-constrained QP step: C d = −c, the quadratic model minimized on null(C).
  // Q of Cᵀ = QR is applied as its m Householder reflectors, never formed: QᵀHQ then costs
  // O(n²m) instead of O(n³) (n unknowns, m ≈ 10 equations; measured on the 120-interval
  // refinement of row (a): the QP step was most of its ~25 ms per SQP iteration).
  Eigen::VectorXd EqualityQpStep(Eigen::VectorXd& mu_new) const {
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(jacobian_.transpose());
    const int rank = static_cast<int>(qr.rank());
    const auto q = qr.householderQ();
    // y = Qᵀd: its first `rank` entries meet C d = −c, the rest minimize the model on null(C).
    Eigen::VectorXd y = Eigen::VectorXd::Zero(size_);
    if (rank > 0) {
      const Eigen::MatrixXd range_part =
          (q.transpose() * jacobian_.transpose()).topRows(rank).transpose();  // C·Q₁
      y.head(rank) = range_part.colPivHouseholderQr().solve(-c_);
    }
    Eigen::VectorXd d = q * y;
    const int free = size_ - rank;
    if (free > 0) {
      const Eigen::MatrixXd rotated = (q.transpose() * hessian_) * q;  // QᵀHQ
      Eigen::MatrixXd reduced = rotated.bottomRightCorner(free, free);
      const Eigen::VectorXd reduced_gradient =
          (q.transpose() * (gradient_ + hessian_ * d)).tail(free);
      Eigen::LLT<Eigen::MatrixXd> llt(reduced);
      // Far from a solution the reduced Hessian can be indefinite: shift it until it is not.
      double shift = 0.0;
      const double scale = std::max(1.0, reduced.diagonal().cwiseAbs().maxCoeff());
      while (llt.info() != Eigen::Success && std::isfinite(shift)) {
        const double next = shift == 0.0 ? 1e-8 * scale : 10.0 * shift;
        reduced.diagonal().array() += next - shift;
        shift = next;
        llt.compute(reduced);
      }
      Eigen::VectorXd correction = Eigen::VectorXd::Zero(size_);
      correction.tail(free) = llt.solve(reduced_gradient);
      d -= q * correction;
    }
    mu_new = Multipliers(d);
    return d;
  }

  // Least-squares multipliers of the step: Cᵀ μ = −(∇E + H d).
  Eigen::VectorXd Multipliers(const Eigen::VectorXd& d) const {
    return (jacobian_ * jacobian_.transpose())
        .completeOrthogonalDecomposition()
        .solve(-jacobian_ * (gradient_ + hessian_ * d));
  }

  // The QP step, bounded: far from a solution the linearized boundary equations are poor,
  // and a full step typically shrinks a loop to zero motion, where the displacement (second
  // order in the loop size) has a degenerate Jacobian and the solver cannot recover.
  Eigen::VectorXd QpStep(Eigen::VectorXd& mu_new) {
    Eigen::VectorXd d = EqualityQpStep(mu_new);
    const double longest = d.cwiseAbs().maxCoeff();
    if (longest > options_.max_step) {
      d *= options_.max_step / longest;
      mu_new = Multipliers(d);
    }
    return d;
  }

  // ℓ1 merit function with backtracking; bounds hold along the whole step (a convex set).
  // When the full step is refused, a second-order correction is tried first (Nocedal–Wright
  // §18.3): the curvature of the constraints makes the merit refuse good steps near a
  // solution (the Maratos effect; measured: ⅛-steps for a dozen iterations), and the
  // minimum-norm step back onto c = 0 from the trial point repairs that. Accepted, it
  // replaces `step` (alpha = 1).
  bool LineSearch(Eigen::VectorXd& step, const Eigen::VectorXd& mu_new, double& alpha) {
    penalty_ = std::max(penalty_, 1.1 * mu_new.cwiseAbs().maxCoeff() + 1e-3);
    const double merit = Energy(v_) + penalty_ * c_.lpNorm<1>();
    // The model's decrease along the step (|c + J d| is 0 unless C is rank-deficient).
    const double slope =
        gradient_.dot(step) + penalty_ * ((c_ + jacobian_ * step).lpNorm<1>() - c_.lpNorm<1>());
    Eigen::VectorXd trial_c;  // the constraints at the last trial point
    const auto accepted = [&](const Eigen::VectorXd& trial, double fraction) {
      trial_c = Constraints(trial, FinalPoseOnly(layout_, h_, trial));
      return Energy(trial) + penalty_ * trial_c.lpNorm<1>() <=
             merit + 1e-4 * fraction * std::min(slope, 0.0);
    };
    for (alpha = 1.0; alpha >= 1e-6; alpha *= 0.5) {
      if (accepted(v_ + alpha * step, alpha)) return true;
      if (alpha == 1.0 && !options_.box) {
        const Eigen::VectorXd corrected = step + MinimumNormStep(trial_c);
        if (accepted(v_ + corrected, 1.0)) {
          step = corrected;
          return true;
        }
      }
    }
    return false;
  }

  // The shortest d with C d = −c (C the Jacobian at the current point).
  Eigen::VectorXd MinimumNormStep(const Eigen::VectorXd& c) const {
    return -jacobian_.transpose() *
           (jacobian_ * jacobian_.transpose()).completeOrthogonalDecomposition().solve(c);
  }

  DirectSolution Finish(DirectSolution& result) const {
    const int n = layout_.intervals;
    result.feasible = result.constraint_violation <= options_.constraint_tolerance;
    direct_internal::FillPath(problem_, layout_, v_, result);
    result.on_face = Eigen::MatrixXi::Zero(2, n + 1);
    // With the box, a penalized optimum still outside it (a conflict the penalty cannot
    // resolve by descent, e.g. a diagonal sweep asked for more rotation than fits) is not a
    // solution.
    if (options_.box) {
      for (int j : box_angles_) {
        const double out = std::max(lower_[j] - v_[j], v_[j] - upper_[j]);
        if (out > kOnFace) result.feasible = result.converged = false;
      }
    }
    result.bound_multipliers = Eigen::MatrixXd::Zero(2, n + 1);
    if (options_.box) {
      // The penalty's gradient is the bound multiplier (≥ 0 pushing inward at a lower face).
      Eigen::VectorXd penalty_gradient = Eigen::VectorXd::Zero(size_);
      Eigen::MatrixXd unused = Eigen::MatrixXd::Zero(size_, size_);
      AddBoxPenalty(penalty_gradient, unused);
      for (int k = 0; k <= n; ++k) {
        for (int leg = 0; leg < 2; ++leg) {
          const int j = layout_.theta(k, leg);
          result.on_face(leg, k) = v_[j] <= lower_[j] + kOnFace || v_[j] >= upper_[j] - kOnFace;
          result.bound_multipliers(leg, k) = -penalty_gradient[j];
        }
      }
    }
    return result;
  }

  // An angle within this of a bound (or outside it) counts as resting on it: the last
  // penalty weight leaves resting angles ~1e-6 outside.
  static constexpr double kOnFace = 1e-4;
  static constexpr double kFirstBoxWeight = 1e4, kLastBoxWeight = 1e7, kBoxWeightGrowth = 1e3;

  const ShootingProblem& problem_;
  const DirectOptions& options_;
  Layout layout_;
  int size_;
  double h_;
  const std::vector<BoundaryEquation>& equations_;
  Eigen::VectorXd v_, lower_, upper_, gauge_values_;
  Eigen::MatrixXd gauge_matrix_, energy_hessian_;
  int boundary_rows_ = 0, m_ = 0;
  Eigen::VectorXd mu_, c_, gradient_;
  Eigen::MatrixXd jacobian_, hessian_;
  double penalty_ = kInitialMeritPenalty;
  double box_weight_ = 0.0;      // ρ of the box penalty (0 without the box)
  std::vector<int> box_angles_;  // the unknowns the box bounds
  DerivativeWorkspace work_;
  FinalPoseDerivatives pose_;
};

}  // namespace

const char* DirectTerminationName(DirectTermination termination) {
  switch (termination) {
    case DirectTermination::kConverged:
      return "converged";
    case DirectTermination::kMaxIterations:
      return "iteration limit";
    case DirectTermination::kLineSearchFailure:
      return "line search failure";
    case DirectTermination::kStalled:
      return "stalled";
    case DirectTermination::kAbandoned:
      return "abandoned";
    case DirectTermination::kStopped:
      return "stopped";
    case DirectTermination::kSolverFailure:
      return "interior-point failure";
  }
  return "unknown";
}

DirectSolution SolveDirect(const ShootingProblem& problem, const Eigen::MatrixXd& theta_guess,
                           const Eigen::Vector3d& pose_guess, const DirectOptions& options) {
  problem.Validate();
  const int n = options.intervals;
  if (n < 2 || n > kMaxDirectIntervals || theta_guess.rows() != 2 || theta_guess.cols() != n + 1) {
    throw core::InputError(fmt::format(
        "direct guess must be 2 × (intervals + 1), 2 ≤ intervals ≤ {}", kMaxDirectIntervals));
  }
  if (!theta_guess.allFinite() || !pose_guess.allFinite()) {
    throw core::InputError("direct guess is not finite");
  }
  if (options.method == DirectMethod::kInteriorPoint) {
    return direct_internal::SolveStagewiseInteriorPoint(problem, theta_guess, pose_guess, options);
  }
  if (options.method == DirectMethod::kIpopt) {
    return direct_internal::SolveInteriorPoint(problem, theta_guess, pose_guess, options);
  }
  DirectSqp sqp(problem, options, theta_guess, pose_guess);
  return sqp.Run();
}

DirectSolution RefineDirect(const ShootingProblem& problem, const DirectSolution& coarse,
                            DirectOptions options) {
  const int n = 2 * static_cast<int>(coarse.q.cols() - 1);
  if (n < 2) throw core::InputError("refining a direct solution needs one with nodes");
  Eigen::MatrixXd theta(2, n + 1);
  for (int k = 0; k <= n; ++k) {
    const Eigen::Vector2d left = coarse.q.block<2, 1>(3, k / 2);
    theta.col(k) =
        k % 2 == 0 ? left : Eigen::Vector2d(0.5 * (left + coarse.q.block<2, 1>(3, k / 2 + 1)));
  }
  options.intervals = n;
  options.refinement = true;
  if (options.abandon_violation_growth <= 0.0) {
    options.abandon_violation_growth = kRefinementViolationGrowth;
  }
  return SolveDirect(problem, theta, coarse.q.block<3, 1>(0, 0), options);
}

namespace {

// The costate propagator along a direct path: dp/dt = −A(t)ᵀ p with A = Σ u_i ∂F_i/∂q is
// linear, p(t) = M(t) p(0); M and the state at grid points and interval midpoints, by two RK4
// half steps per interval.
struct CostatePropagator {
  using Matrix5 = Eigen::Matrix<double, 5, 5>;
  std::vector<Matrix5> m_grid, m_mid;
  std::vector<Eigen::Matrix<double, 5, 1>> q_mid;
};

CostatePropagator PropagateCostate(const ShootingProblem& problem, const DirectSolution& direct) {
  using Matrix5 = CostatePropagator::Matrix5;
  const int n = static_cast<int>(direct.u.cols());
  const double h = problem.horizon / n;
  CostatePropagator out;
  out.m_grid.resize(n + 1);
  out.m_mid.resize(n);
  out.q_mid.resize(n);
  Matrix5 m = Matrix5::Identity();
  out.m_grid[0] = m;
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
    out.q_mid[k] << pose, theta0 + h / 2 * Eigen::Vector2d(u[0], u[1]);
    out.m_mid[k] = m;
    rk4(h / 2, h / 2);
    out.m_grid[k + 1] = m;
  }
  return out;
}

// The boundary arcs of a structure as (leg, entry, exit).
struct RestingLeg {
  int leg;
  double entry, exit;
};
std::vector<RestingLeg> RestingLegs(const ArcStructure& structure, double horizon) {
  std::vector<RestingLeg> out;
  for (int a = 0; a < structure.arc_count(); ++a) {
    if (structure.arcs[a].kind != ArcKind::kBoundary) continue;
    out.push_back({structure.arcs[a].face.leg, structure.arc_start(a, horizon),
                   structure.arc_end(a, horizon)});
  }
  return out;
}

// Legs pinned at an end (an end face, or a boundary arc at that end): (leg, at_end).
bool PinnedAt(const ArcStructure& structure, int leg, bool at_end) {
  for (const EndFace& e : structure.end_faces) {
    if (e.face.leg == leg && e.at_end == at_end) return true;
  }
  const Arc& arc = at_end ? structure.arcs.back() : structure.arcs.front();
  return arc.kind == ArcKind::kBoundary && arc.face.leg == leg;
}

// The costate map at t: p(t) = C(t) (p0, δ) (see EstimateShootingNodes).
Eigen::MatrixXd CostateMap(const Eigen::Matrix<double, 5, 5>& m, double t,
                           const std::vector<RestingLeg>& resting) {
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(5, 5 + Eigen::Index(resting.size()));
  c.leftCols(5) = m;
  for (std::size_t b = 0; b < resting.size(); ++b) {
    if (resting[b].exit <= t) c(3 + resting[b].leg, 5 + Eigen::Index(b)) = 1.0;
  }
  return c;
}

Nodes NodesAlong(const ShootingProblem& problem, const ArcStructure& structure,
                 const DirectSolution& direct, const CostatePropagator& path,
                 const std::vector<RestingLeg>& resting, const Eigen::VectorXd& x);

}  // namespace

Nodes EstimateShootingNodes(const ShootingProblem& problem, const DirectSolution& direct,
                            double* fit_residual) {
  return EstimateShootingNodes(problem, ArcStructure::SingleInterior(problem.segments), direct,
                               fit_residual);
}

// Least squares for (p0, δ_1..δ_B): F_i(q_mid)ᵀ p(t_mid) = u_i where leg i is free, with
// p(t) = M(t) p0 + Σ_{exit_b ≤ t} δ_b e_θ(leg_b) — the θ components of p never feed back into
// the costate equation, so the multiplier η of a boundary arc (docs/box.md, eq. B3) shifts
// p_θi by a constant from the arc's exit on — plus the transversality rows (weighted) of legs
// not pinned to a face.
Nodes EstimateShootingNodes(const ShootingProblem& problem, const ArcStructure& structure,
                            const DirectSolution& direct, double* fit_residual) {
  const int n = static_cast<int>(direct.u.cols());
  const double h = problem.horizon / n;
  const CostatePropagator path = PropagateCostate(problem, direct);
  const std::vector<RestingLeg> resting = RestingLegs(structure, problem.horizon);
  const int unknowns = 5 + static_cast<int>(resting.size());
  auto resting_leg = [&](double t) {
    for (const RestingLeg& r : resting) {
      if (t >= r.entry && t <= r.exit) return r.leg;
    }
    return -1;
  };
  auto costate_map = [&](const Eigen::Matrix<double, 5, 5>& m, double t) {
    return CostateMap(m, t, resting);
  };
  const BoundarySystem system = problem.bc.System();
  std::vector<Eigen::RowVectorXd> rows;
  std::vector<double> rhs;
  for (int k = 0; k < n; ++k) {
    const double t = (k + 0.5) * h;
    const Eigen::MatrixXd fields = core::ControlFields(kModel, path.q_mid[k]);
    const Eigen::MatrixXd c = costate_map(path.m_mid[k], t);
    for (int leg = 0; leg < 2; ++leg) {
      if (resting_leg(t) == leg) continue;
      rows.push_back(fields.col(leg).transpose() * c);
      rhs.push_back(direct.u(leg, k));
    }
  }
  const int fitted = static_cast<int>(rows.size());
  const double weight = std::sqrt(double(n));
  const Eigen::MatrixXd c_end = costate_map(path.m_grid[n], problem.horizon);
  for (int r = 0; r < 10; ++r) {
    if (!system.transversality[r]) continue;
    bool pinned = false;
    for (int leg = 0; leg < 2; ++leg) {
      pinned |= (system.start(r, 8 + leg) != 0.0 && PinnedAt(structure, leg, false)) ||
                (system.end(r, 8 + leg) != 0.0 && PinnedAt(structure, leg, true));
    }
    if (pinned) continue;
    Eigen::RowVectorXd row = system.end.block<1, 5>(r, 5) * c_end;
    row.head(5) += system.start.block<1, 5>(r, 5);
    rows.push_back(weight * row);
    rhs.push_back(0.0);
  }
  Eigen::MatrixXd a(Eigen::Index(rows.size()), unknowns);
  for (std::size_t i = 0; i < rows.size(); ++i) a.row(Eigen::Index(i)) = rows[i];
  const Eigen::VectorXd b = Eigen::Map<const Eigen::VectorXd>(rhs.data(), Eigen::Index(rhs.size()));
  const Eigen::VectorXd x = a.colPivHouseholderQr().solve(b);
  if (fit_residual) {
    *fit_residual = (a * x - b).head(fitted).norm() / std::max(b.head(fitted).norm(), 1e-12);
  }
  return NodesAlong(problem, structure, direct, path, resting, x);
}

namespace {

// Nodes at the structure's node times (linear interpolation on the direct grid) for the fitted
// (p0, δ); where a leg rests, θ_i on its face and the true p_θi, the one that makes P_i = 0
// (docs/box.md, eq. B5).
Nodes NodesAlong(const ShootingProblem& problem, const ArcStructure& structure,
                 const DirectSolution& direct, const CostatePropagator& path,
                 const std::vector<RestingLeg>& resting, const Eigen::VectorXd& x) {
  const int n = static_cast<int>(direct.u.cols());
  const double h = problem.horizon / n;
  auto costate_map = [&](const Eigen::Matrix<double, 5, 5>& m, double t) {
    return CostateMap(m, t, resting);
  };
  const std::vector<double> times = structure.NodeTimes(problem.horizon);
  Nodes nodes(10, Eigen::Index(times.size()));
  for (std::size_t j = 0; j < times.size(); ++j) {
    const double t = times[j];
    const double position = std::clamp(t / h, 0.0, double(n));
    const int k = std::min(static_cast<int>(std::floor(position)), n - 1);
    const double w = position - k;
    Eigen::Matrix<double, 5, 1> q = (1 - w) * direct.q.col(k) + w * direct.q.col(k + 1);
    Eigen::Matrix<double, 5, 1> p =
        costate_map((1 - w) * path.m_grid[k] + w * path.m_grid[k + 1], t) * x;
    for (int a_index = 0; a_index < structure.arc_count(); ++a_index) {
      const Arc& arc = structure.arcs[a_index];
      if (arc.kind != ArcKind::kBoundary || t < structure.arc_start(a_index, problem.horizon) ||
          t > structure.arc_end(a_index, problem.horizon)) {
        continue;
      }
      const int leg = arc.face.leg;
      q[3 + leg] = arc.face.bound();
      const Eigen::MatrixXd fields = core::ControlFields(kModel, q);
      p[3 + leg] -= fields.col(leg).dot(p) / fields(3 + leg, leg);
    }
    nodes.col(Eigen::Index(j)) << q, p;
  }
  return nodes;
}

}  // namespace

namespace direct_internal {

Eigen::VectorXd InitialUnknowns(const ShootingProblem& problem, const Layout& layout,
                                const Eigen::MatrixXd& theta_guess,
                                const Eigen::Vector3d& pose_guess) {
  Eigen::VectorXd v(layout.size());
  for (int k = 0; k <= layout.intervals; ++k) v.segment<2>(layout.theta(k, 0)) = theta_guess.col(k);
  for (int r = 0; r < 3; ++r) v[layout.pose(r)] = pose_guess[r];
  for (const auto& e : problem.bc.equations()) {
    if (e.at_start != 0.0 && e.at_end == 0.0) v[layout.start(e.component)] = e.value / e.at_start;
  }
  return v;
}

double BoundaryValue(const Layout& layout, const BoundaryEquation& e, const Eigen::VectorXd& v,
                     const Eigen::Vector3d& final_pose) {
  const int c = e.component;
  const double end = c < 3 ? final_pose[c] : v[layout.theta(layout.intervals, c - 3)];
  return e.at_start * v[layout.start(c)] + e.at_end * end - e.value;
}

Eigen::VectorXd BoundaryGradient(const Layout& layout, const BoundaryEquation& e,
                                 const Eigen::MatrixXd& pose_jacobian) {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(layout.size());
  g[layout.start(e.component)] += e.at_start;
  if (e.component < 3) {
    g += e.at_end * pose_jacobian.row(e.component).transpose();
  } else {
    g[layout.theta(layout.intervals, e.component - 3)] += e.at_end;
  }
  return g;
}

Eigen::Vector3d PoseMultiplierWeights(const std::vector<BoundaryEquation>& equations,
                                      const double* mu) {
  Eigen::Vector3d nu = Eigen::Vector3d::Zero();
  for (std::size_t j = 0; j < equations.size(); ++j) {
    if (equations[j].component < 3) nu[equations[j].component] += mu[j] * equations[j].at_end;
  }
  return nu;
}

// The shooting's symmetry gauges (the same continuous symmetries make the direct problem's
// Hessian singular), and for periodic problems a phase condition orthogonal to the guess's
// time derivative (time shifts are a near-symmetry of the discretization, exact in the limit,
// which leaves the reduced Hessian nearly singular). With the box, the body-label shift moves
// the legs off the faces: not a symmetry.
Eigen::MatrixXd GaugeRows(const ShootingProblem& problem, const DirectOptions& options,
                          const Layout& layout, const Eigen::MatrixXd& theta_guess) {
  const int size = layout.size();
  const double h = problem.horizon / layout.intervals;
  std::vector<Eigen::VectorXd> rows;
  const Gauges gauges = ChooseGauges(problem.bc, options.box, options.box);
  for (int index : gauges.held) {
    Eigen::VectorXd g = Eigen::VectorXd::Zero(size);
    g[layout.start(index)] = 1.0;
    rows.push_back(g);
  }
  const int n = layout.intervals;
  const bool near_symmetric =
      !options.box && problem.bc.time_shift_defect() < options.phase_gauge_below;
  if (gauges.time_shift_phase || near_symmetric) {
    Eigen::VectorXd g = Eigen::VectorXd::Zero(size);
    for (int k = 0; k <= n; ++k) {
      const int previous = k == 0 ? 0 : k - 1, next = k == n ? n : k + 1;
      g.segment<2>(layout.theta(k, 0)) =
          (theta_guess.col(next) - theta_guess.col(previous)) / ((next - previous) * h);
    }
    if (g.norm() > 0.0) rows.push_back(g / g.norm());
  }
  Eigen::MatrixXd matrix(Eigen::Index(rows.size()), size);
  for (std::size_t j = 0; j < rows.size(); ++j) matrix.row(Eigen::Index(j)) = rows[j].transpose();
  return matrix;
}

Eigen::MatrixXd EnergyHessian(const Layout& layout, double h) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(layout.size(), layout.size());
  for (int k = 0; k < layout.intervals; ++k) {
    for (int leg = 0; leg < 2; ++leg) {
      const int i = layout.theta(k, leg), j = layout.theta(k + 1, leg);
      a(i, i) += 2 / h;
      a(j, j) += 2 / h;
      a(i, j) -= 2 / h;
      a(j, i) -= 2 / h;
    }
  }
  return a;
}

void FillPath(const ShootingProblem& problem, const Layout& layout, const Eigen::VectorXd& v,
              DirectSolution& result) {
  const int n = layout.intervals;
  const double h = problem.horizon / n;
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
}

}  // namespace direct_internal

}  // namespace nauplius::shooting
