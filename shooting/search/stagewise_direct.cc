// The direct transcription of direct_transcription.h (docs/box.md, eq. B8) as a stage-wise
// program (docs/interior_point.md, eq. IP1) solved by the library's own interior point
// (core/optimal_control/interior_point.h): states x_k = (x, y, φ, θ1, θ2) at the nodes, controls
// u_k = θ_{k+1} − θ_k, dynamics F_k = (s_k + Δ(φ_k, θ_k, θ_k + u_k), θ_k + u_k) with the RK4
// increment Δ of the reduced form, cost Σ |u_k|²/h, the BC's equations and the gauge rows as
// linear rows, the box as bounds on θ. The same discrete problem as the lifted form Ipopt solves
// (interior_point_direct.cc): the increments are a linear change of the unknowns.
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "nauplius/core/optimal_control/interior_point.h"
#include "nauplius/core/thread_pool.h"
#include "nauplius/shooting/search/direct_transcription_internal.h"

namespace nauplius::shooting::direct_internal {

namespace {

constexpr int kStates = 5, kControls = 2, kStage = kStates + kControls;
// An angle this close to a bound (radians) rests on it (as in interior_point_direct.cc).
constexpr double kOnFace = 1e-5;
// DirectOptions::abandon_above_energy applies from this iteration on, once the iterate is this
// feasible and this close to stationary (the scaled KKT error, docs/interior_point.md IP9): its
// energy then changes by a few per cent at most. (The adaptive barrier parameter is small long
// before that: measured on the rotation's one-lap start of radius 0.8, μ ≤ 1e-6 at an energy of
// 375 that fell to 262.)
constexpr int kAbandonFromIteration = 30;
constexpr double kAbandonViolation = 1e-6;
constexpr double kAbandonError = 1e-2;
constexpr double kLeftBasinViolationFloor = 1e-4;
// A refinement starts at a solution on a coarser grid: a small barrier and bound push keep the
// iterates in its basin (the defaults, μ = 0.1 and 1e-2, first push them away from the faces).
constexpr double kRefinementBarrier = 1e-5;
constexpr double kRefinementBoundPush = 1e-6;

class Transcription : public core::StagewiseProblem {
 public:
  Transcription(const ShootingProblem& problem, const DirectOptions& options,
                const Eigen::MatrixXd& theta_guess, const Eigen::Vector3d& pose_guess)
      : problem_(problem),
        options_(options),
        layout_{options.intervals},
        h_(problem.horizon / options.intervals),
        start_(InitialUnknowns(problem, layout_, theta_guess, pose_guess)) {
    BuildRows(theta_guess);
  }

  core::StagewiseDimensions dimensions() const override { return {N(), kStates, kControls}; }
  std::vector<core::LinearRow> linear_rows() const override { return rows_; }

  core::StagewiseTrajectory lower_bounds() const override { return Bounds(false); }
  core::StagewiseTrajectory upper_bounds() const override { return Bounds(true); }

  bool Evaluate(const core::StagewiseTrajectory& y, double& cost,
                Eigen::MatrixXd& next) const override {
    cost = y.U.squaredNorm() / h_;
    next.resize(kStates, N());
    for (int k = 0; k < N(); ++k) {
      const double ta[2] = {y.X(3, k), y.X(4, k)};
      const double tb[2] = {ta[0] + y.U(0, k), ta[1] + y.U(1, k)};
      next.col(k).head<3>() = y.X.col(k).head<3>() + StepIncrementValue(h_, y.X(2, k), ta, tb);
      next.col(k).tail<2>() = Eigen::Vector2d(tb[0], tb[1]);
    }
    return std::isfinite(cost) && next.allFinite();
  }

  bool Differentiate(const core::StagewiseTrajectory& y, const Eigen::MatrixXd& lambda,
                     std::vector<core::StageDerivatives>& out) const override {
    out.resize(N() + 1);
    core::ParallelForChunks(N(), options_.threads, [&](int, int begin, int end) {
      for (int k = begin; k < end; ++k) DifferentiateStage(y, lambda, k, out[k]);
    });
    out[N()].cost = 0.0;
    out[N()].gradient = Eigen::VectorXd::Zero(kStates);
    out[N()].hessian = Eigen::MatrixXd::Zero(kStates, kStates);
    for (int k = 0; k < N(); ++k) {
      if (!out[k].hessian.allFinite() || !out[k].jacobian.allFinite()) return false;
    }
    return true;
  }

  // The start: the reduced unknowns' angles, their increments, and the pose integrated.
  core::StagewiseTrajectory Start() const {
    core::StagewiseTrajectory y{Eigen::MatrixXd(kStates, N() + 1), Eigen::MatrixXd(kControls, N())};
    Eigen::MatrixXd theta(2, N() + 1);
    for (int k = 0; k <= N(); ++k) theta.col(k) = start_.segment<2>(layout_.theta(k, 0));
    const Eigen::Vector3d pose0(start_[layout_.pose(0)], start_[layout_.pose(1)],
                                start_[layout_.pose(2)]);
    y.X.topRows(3) = IntegratePose(theta, pose0, problem_.horizon);
    y.X.bottomRows(2) = theta;
    for (int k = 0; k < N(); ++k) y.U.col(k) = theta.col(k + 1) - theta.col(k);
    return y;
  }

  // The reduced unknowns (angles at the nodes, start pose) of a trajectory.
  Eigen::VectorXd Reduced(const core::StagewiseTrajectory& y) const {
    Eigen::VectorXd v(layout_.size());
    for (int k = 0; k <= N(); ++k) v.segment<2>(layout_.theta(k, 0)) = y.X.col(k).tail<2>();
    for (int r = 0; r < 3; ++r) v[layout_.pose(r)] = y.X(r, 0);
    return v;
  }

 private:
  int N() const { return layout_.intervals; }

  // Stage k over z = (x, y, φ, θ1, θ2, u1, u2): Δ depends on l = (φ, θ_k, θ_k + u) = T z, so
  // ∂Δ/∂z = J T and ∇²(λᵀΔ) = Tᵀ(Σ_r λ_r ∇²Δ_r)T.
  void DifferentiateStage(const core::StagewiseTrajectory& y, const Eigen::MatrixXd& lambda, int k,
                          core::StageDerivatives& s) const {
    const double ta[2] = {y.X(3, k), y.X(4, k)};
    const double tb[2] = {ta[0] + y.U(0, k), ta[1] + y.U(1, k)};
    StepDerivatives step;
    StepWithDerivatives(h_, y.X(2, k), ta, tb, step);
    s.cost = y.U.col(k).squaredNorm() / h_;
    s.gradient = Eigen::VectorXd::Zero(kStage);
    s.gradient.tail<2>() = 2 * y.U.col(k) / h_;
    s.next.resize(kStates);
    s.jacobian = Eigen::MatrixXd::Zero(kStates, kStage);
    // l's columns in z: φ → 2, θ_k → 3, 4, θ_{k+1} → 3 + 5, 4 + 6.
    constexpr std::array<std::array<int, 2>, 5> kColumns = {
        {{2, -1}, {3, -1}, {4, -1}, {3, 5}, {4, 6}}};
    for (int r = 0; r < 3; ++r) {
      s.next[r] = y.X(r, k) + step.delta[r];
      s.jacobian(r, r) = 1.0;
      for (int i = 0; i < 5; ++i) {
        for (int c : kColumns[i]) {
          if (c >= 0) s.jacobian(r, c) += step.jacobian[r][i];
        }
      }
    }
    s.next.tail<2>() = Eigen::Vector2d(tb[0], tb[1]);
    s.jacobian(3, 3) = s.jacobian(3, 5) = s.jacobian(4, 4) = s.jacobian(4, 6) = 1.0;
    s.hessian = Eigen::MatrixXd::Zero(kStage, kStage);
    for (int a = 0; a < 5; ++a) {
      for (int b = 0; b < 5; ++b) {
        double weighted = 0.0;
        for (int r = 0; r < 3; ++r) weighted += lambda(r, k) * step.hessian[r][a][b];
        for (int ca : kColumns[a]) {
          for (int cb : kColumns[b]) {
            if (ca >= 0 && cb >= 0) s.hessian(ca, cb) += weighted;
          }
        }
      }
    }
    s.hessian(5, 5) += 2 / h_;
    s.hessian(6, 6) += 2 / h_;
  }

  // The BC's equations a·c(0) + b·c(T) = v over x_0 and x_N, then the gauge rows of the
  // reduced layout (angles at the nodes, start pose) held at the guess's values.
  void BuildRows(const Eigen::MatrixXd& theta_guess) {
    for (const BoundaryEquation& e : problem_.bc.equations()) {
      core::LinearRow row;
      if (e.at_start != 0.0) row.terms.push_back({0, e.component, e.at_start});
      if (e.at_end != 0.0) row.terms.push_back({N(), e.component, e.at_end});
      row.value = e.value;
      rows_.push_back(row);
    }
    const Eigen::MatrixXd gauges = GaugeRows(problem_, options_, layout_, theta_guess);
    for (Eigen::Index j = 0; j < gauges.rows(); ++j) {
      core::LinearRow row;
      for (int k = 0; k <= N(); ++k) {
        for (int leg = 0; leg < 2; ++leg) {
          const double g = gauges(j, layout_.theta(k, leg));
          if (g != 0.0) row.terms.push_back({k, 3 + leg, g});
        }
      }
      for (int r = 0; r < 3; ++r) {
        if (gauges(j, layout_.pose(r)) != 0.0)
          row.terms.push_back({0, r, gauges(j, layout_.pose(r))});
      }
      row.value = gauges.row(j).dot(start_);
      rows_.push_back(row);
    }
  }

  core::StagewiseTrajectory Bounds(bool upper) const {
    constexpr double kInfinity = std::numeric_limits<double>::infinity();
    constexpr double kPi = std::numbers::pi;
    core::StagewiseTrajectory b{
        Eigen::MatrixXd::Constant(kStates, N() + 1, upper ? kInfinity : -kInfinity),
        Eigen::MatrixXd::Constant(kControls, N(), upper ? kInfinity : -kInfinity)};
    if (options_.box) {
      const double half = options_.box_scale * kPi / 2;
      b.X.row(3).setConstant(kPi / 2 + (upper ? half : -half));
      b.X.row(4).setConstant(3 * kPi / 2 + (upper ? half : -half));
    }
    return b;
  }

  const ShootingProblem& problem_;
  const DirectOptions& options_;
  Layout layout_;
  double h_;
  Eigen::VectorXd start_;  // reduced unknowns of the guess, fixed start values written in
  std::vector<core::LinearRow> rows_;
};

DirectTermination TerminationOf(core::InteriorPointStatus status, bool abandoned,
                                const core::StopToken& stop) {
  switch (status) {
    case core::InteriorPointStatus::kConverged:
      return DirectTermination::kConverged;
    case core::InteriorPointStatus::kMaxIterations:
      return DirectTermination::kMaxIterations;
    case core::InteriorPointStatus::kLineSearchFailure:
      return DirectTermination::kLineSearchFailure;
    case core::InteriorPointStatus::kStoppedByCallback:
      if (abandoned) return DirectTermination::kAbandoned;
      return stop.stop_requested() ? DirectTermination::kStopped : DirectTermination::kAbandoned;
    case core::InteriorPointStatus::kEvaluationFailure:
    case core::InteriorPointStatus::kFactorizationFailure:
      return DirectTermination::kSolverFailure;
  }
  return DirectTermination::kSolverFailure;
}

// The angles resting on a face and their bound multipliers z_L − z_U (as ReadFaces of
// interior_point_direct.cc).
void ReadFaces(const core::InteriorPointResult& r, const DirectOptions& options,
               DirectSolution& result) {
  const int nodes = static_cast<int>(r.y.X.cols());
  result.on_face = Eigen::MatrixXi::Zero(2, nodes);
  result.bound_multipliers = Eigen::MatrixXd::Zero(2, nodes);
  if (!options.box) return;
  constexpr double kPi = std::numbers::pi;
  const double half = options.box_scale * kPi / 2;
  for (int k = 0; k < nodes; ++k) {
    for (int leg = 0; leg < 2; ++leg) {
      const double theta = r.y.X(3 + leg, k);
      const double lower = kPi / 2 + leg * kPi - half, upper = lower + 2 * half;
      result.on_face(leg, k) = theta <= lower + kOnFace || theta >= upper - kOnFace;
      result.bound_multipliers(leg, k) = r.z_lower.X(3 + leg, k) - r.z_upper.X(3 + leg, k);
    }
  }
}

}  // namespace

DirectSolution SolveStagewiseInteriorPoint(const ShootingProblem& problem,
                                           const Eigen::MatrixXd& theta_guess,
                                           const Eigen::Vector3d& pose_guess,
                                           const DirectOptions& options) {
  const Transcription transcription(problem, options, theta_guess, pose_guess);
  core::InteriorPointOptions ip;
  ip.max_iterations = options.max_iterations;
  ip.tolerance = options.optimality_tolerance;
  ip.constraint_tolerance = options.constraint_tolerance;
  if (options.refinement) {
    ip.mu_init = kRefinementBarrier;
    ip.bound_push = kRefinementBoundPush;
    ip.mu_based_bound_multipliers = true;
  }
  ip.trace = options.trace;
  ip.adaptive_barrier = !options.monotone_barrier;
  double start_violation = 0.0;
  bool abandoned = false;
  ip.callback = [&](const core::InteriorPointOptions::Iteration& it) {
    if (it.iteration == 0) start_violation = it.violation;
    const bool crawling = it.iteration >= kAbandonFromIteration &&
                          it.violation <= kAbandonViolation && it.error <= kAbandonError &&
                          it.objective > options.abandon_above_energy;
    const bool left_basin = options.abandon_violation_growth > 0.0 &&
                            it.violation > options.abandon_violation_growth *
                                               std::max(start_violation, kLeftBasinViolationFloor);
    abandoned = crawling || left_basin;
    return !abandoned && !options.stop.stop_requested();
  };
  const core::InteriorPointResult r =
      core::SolveStagewise(transcription, transcription.Start(), ip);
  DirectSolution result;
  FillPath(problem, Layout{options.intervals}, transcription.Reduced(r.y), result);
  result.iterations = r.iterations;
  result.constraint_violation = r.violation;
  result.optimality = r.error;
  result.feasible = r.violation <= options.constraint_tolerance;
  result.converged = result.feasible && r.converged();
  result.termination = result.converged ? DirectTermination::kConverged
                                        : TerminationOf(r.status, abandoned, options.stop);
  ReadFaces(r, options, result);
  return result;
}

}  // namespace nauplius::shooting::direct_internal
