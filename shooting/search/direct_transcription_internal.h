// Pieces of the direct transcription (direct_transcription.h) shared by its two solvers — the
// SQP of direct_transcription.cc and the interior-point method of interior_point_direct.cc —
// so that both solve exactly the same discrete problem: the unknown layout, the boundary
// equations, the gauge rows, the energy and the path read back from the unknowns.
// Not installed (library-internal).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "nauplius/shooting/problem/shooting_problem.h"
#include "nauplius/shooting/search/direct_transcription.h"

namespace nauplius::shooting::direct_internal {

// Unknown vector layout: θ1_0, θ2_0, …, θ1_N, θ2_N, x0, y0, φ0.
struct Layout {
  int intervals;
  int size() const { return 2 * (intervals + 1) + 3; }
  int theta(int k, int leg) const { return 2 * k + leg; }
  int pose(int r) const { return 2 * (intervals + 1) + r; }
  // Index in v of state component c (0..4) at t = 0.
  int start(int c) const { return c < 3 ? pose(c) : theta(0, c - 3); }
};

// The unknowns from the guess, with the start values the BC fixes written in.
Eigen::VectorXd InitialUnknowns(const ShootingProblem& problem, const Layout& layout,
                                const Eigen::MatrixXd& theta_guess,
                                const Eigen::Vector3d& pose_guess);

// The boundary equation c_j = a·q_c(0) + b·q_c(T) − v_j, with q(T) = (s_N, θ_N).
double BoundaryValue(const Layout& layout, const BoundaryEquation& e, const Eigen::VectorXd& v,
                     const Eigen::Vector3d& final_pose);
// Its gradient in v given ∂s_N/∂v (3 × size).
Eigen::VectorXd BoundaryGradient(const Layout& layout, const BoundaryEquation& e,
                                 const Eigen::MatrixXd& pose_jacobian);
// ν = Σ_j μ_j b_j e_{c_j} over the pose equations: ∇²(Σ μ_j c_j) = ∇²(νᵀ s_N).
Eigen::Vector3d PoseMultiplierWeights(const std::vector<BoundaryEquation>& equations,
                                      const double* mu);

// Linear gauge rows G v = G v_guess (docs/methods.md §M6): the symmetry gauges the BC leaves,
// and for periodic (or nearly periodic) problems a phase condition orthogonal to the guess's
// time derivative.
Eigen::MatrixXd GaugeRows(const ShootingProblem& problem, const DirectOptions& options,
                          const Layout& layout, const Eigen::MatrixXd& theta_guess);

// E = Σ_k Σ_i (θ_{k+1,i} − θ_{k,i})² / h = ½ vᵀ A v: the constant banded A.
Eigen::MatrixXd EnergyHessian(const Layout& layout, double h);

// The path of the unknowns: times, q (pose by RK4), u and the energy of `result`.
void FillPath(const ShootingProblem& problem, const Layout& layout, const Eigen::VectorXd& v,
              DirectSolution& result);

// The final pose s_N(v) with its Jacobian and, on demand, ∇²(νᵀ s_N) (the second-order adjoint
// of FinalPoseWithDerivatives). The forward pass — the costly second-order jets of every RK4
// step — is kept for the last v, so a Jacobian and a Hessian at the same point (Ipopt asks for
// both every iteration) compute it once.
class FinalPoseEvaluator {
 public:
  explicit FinalPoseEvaluator(double horizon);
  ~FinalPoseEvaluator();
  FinalPoseEvaluator(const FinalPoseEvaluator&) = delete;
  FinalPoseEvaluator& operator=(const FinalPoseEvaluator&) = delete;
  // Pose and Jacobian at v (the hessian member is not meaningful here).
  const FinalPoseDerivatives& At(const Eigen::VectorXd& v);
  const Eigen::MatrixXd& Hessian(const Eigen::VectorXd& v, const Eigen::Vector3d& nu);

 private:
  struct Workspace;
  double horizon_;
  std::unique_ptr<Workspace> work_;
  Eigen::VectorXd v_;
  bool forward_done_ = false;
  FinalPoseDerivatives out_;
};

// The transcription solved by Ipopt's interior-point method (interior_point_direct.cc); sizes
// already checked by SolveDirect.
DirectSolution SolveInteriorPoint(const ShootingProblem& problem,
                                  const Eigen::MatrixXd& theta_guess,
                                  const Eigen::Vector3d& pose_guess, const DirectOptions& options);

}  // namespace nauplius::shooting::direct_internal
