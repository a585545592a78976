// Pieces of the direct transcription (direct_transcription.h) shared by its two solvers — the
// SQP of direct_transcription.cc and the interior-point method of interior_point_direct.cc —
// so that both solve exactly the same discrete problem: the unknown layout, the start values,
// the boundary equations, the gauge rows, the RK4 step and the path read back from the
// unknowns. BoundaryGradient, PoseMultiplierWeights and EnergyHessian serve the SQP's reduced
// form only (the interior-point method's lifted form has linear boundary rows and writes the
// energy's banded entries per interval instead of the dense matrix).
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

// The pose increment Δ_k = s_{k+1} − s_k over one interval of length h with θ linear from ta to
// tb (one RK4 step of d(x, y, φ)/dt = Σ u_i w_i(φ, θ(t)); only φ enters the right-hand side),
// and its first and second derivatives in l = (φ_k, θ_k, θ_{k+1}).
struct StepDerivatives {
  double delta[3];
  double jacobian[3][5];
  double hessian[3][5][5];
};
void StepWithDerivatives(double h, double phi, const double* ta, const double* tb,
                         StepDerivatives& out);
Eigen::Vector3d StepIncrementValue(double h, double phi, const double* ta, const double* tb);

// The transcription solved by the library's interior point (stagewise_direct.cc) or Ipopt's
// (interior_point_direct.cc); sizes already checked by SolveDirect.
DirectSolution SolveStagewiseInteriorPoint(const ShootingProblem& problem,
                                           const Eigen::MatrixXd& theta_guess,
                                           const Eigen::Vector3d& pose_guess,
                                           const DirectOptions& options);
DirectSolution SolveInteriorPoint(const ShootingProblem& problem,
                                  const Eigen::MatrixXd& theta_guess,
                                  const Eigen::Vector3d& pose_guess, const DirectOptions& options);

}  // namespace nauplius::shooting::direct_internal
