// A coarse direct method for the energy problem of docs/model.md §3 (the global search's first
// stage): the leg angles θ at N+1 equally spaced times are the unknowns (piecewise-linear θ,
// so u is constant on each interval), the body pose (x, y, φ) follows from the dynamics of
// §2 by one RK4 step per interval, so the dynamics hold by construction and only the
// boundary equations of the BC remain as constraints (≤ 10).
//
// min Σ h|u_k|² subject to them is solved by SQP with the exact Hessian of the Lagrangian:
// only φ feeds back into the dynamics, so the Hessian of the final pose is a sum of
// interval terms Φ_kᵀ Q_k Φ_k (second-order adjoint; local Hessians by nested duals). Why not
// augmented-Lagrangian least squares on Ceres: measured on the elastica, Gauss–Newton
// ignores the constraint curvature λ∇²c, which dominates here (λ ≈ the costates, up to
// ~70), and needed ~600 LM iterations (0.3–0.7 s) per candidate; solved loosely instead, the
// following shooting failed on every candidate.
//
// Then costates: along the direct path the costate equation dp/dt = −(∂(u·F)/∂q)ᵀ p is
// linear, p(t) = M(t) p(0), and p(0) is fitted by least squares to u_i = ⟨p, F_i(q)⟩ at the
// interval midpoints together with the transversality conditions.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "nauplius/core/stop_token.h"
#include "nauplius/shooting/problem/arc_structure.h"
#include "nauplius/shooting/problem/shooting_problem.h"

namespace nauplius::shooting {

// 60 intervals: the prototype's choice; resolves two laps of the elastica ellipse with RK4.
inline constexpr int kDirectIntervals = 60;
// Dense linear algebra on ~2N unknowns: beyond this an SQP iteration takes seconds.
inline constexpr int kMaxDirectIntervals = 2000;

// Which solver runs the transcription: the SQP of this file (with the box as an exterior
// penalty), or a primal-dual interior-point method, which keeps every iterate strictly inside
// the box and so cannot slide onto motions that need more leg travel than the box allows
// (docs/box.md, eq. B8): the library's own, whose stage-wise factorization is thread-safe and
// O(N) per iteration (docs/interior_point.md), or Ipopt's (interior_point_direct.cc), whose
// Debian build solves one problem at a time per process (kept for comparison:
// benchmarks/README.md, "interior point").
enum class DirectMethod { kSqp, kInteriorPoint, kIpopt };

struct DirectOptions {
  int intervals = kDirectIntervals;
  // Impose the leg box 0 ≤ θ1 ≤ π ≤ θ2 ≤ 2π as bounds on the unknown angles (docs/box.md §B8);
  // the QP steps then keep an active set of angles resting on faces.
  bool box = false;
  // The library's interior point only: the box scaled about its centre (π/2, 3π/2), each leg's
  // range θ_i ∈ [c_i − s π/2, c_i + s π/2] (the box homotopy of docs/box.md B10 shrinks s to 1).
  double box_scale = 1.0;
  int max_iterations = 30;  // SQP iterations (measured: converging candidates take 38–174)
  // The result only seeds the shooting, whose own tolerances decide; these sit well above
  // the rounding level of the merit function (where the line search stalls, ~1e-9).
  double constraint_tolerance = 1e-8;  // max |boundary equation| to call it feasible
  double optimality_tolerance = 1e-6;  // max |∇L| relative to max(1, |∇E|)
  core::StopToken stop;                // checked every SQP iteration
  // Give up on a start that is still far from feasible after `abandon_after` iterations
  // (0: never); the global search tries many and most such starts end at the iteration limit.
  int abandon_after = 0;
  double abandon_violation = 1e-2;
  // Interior point only: give up on a start that is feasible (violation ≤ 1e-6) with the
  // barrier parameter spent (μ ≤ 1e-8) but whose energy still lies above this after 30
  // iterations; the box stage passes its lowest energy so far times max(1.25, 1 + window)
  // (global_search.cc). Measured on the rotation with the box: the −2-lap loop is feasible at
  // 118 from iteration 60, then crawls 270 iterations to 118.8 against a best of 75.2
  // (docs/box.md, eq. B9).
  double abandon_above_energy = std::numeric_limits<double>::infinity();
  // Interior point only, when > 0: give up as soon as the violation exceeds this multiple of
  // max(the start's violation, 1e-4). RefineDirect sets it: a refinement starts at a feasible
  // coarse solution, and an iterate that far from feasible has left its basin. Measured on
  // the stroke to (0.8, 0.8): the 400-interval refinement of the lowest far direct solution
  // (violation 5e-8 at the start) jumped to 25 in one step and spent its 1000 iterations, 10.5
  // of the run's 12.7 s, wandering to E = 4e7; healthy refinements stayed below 3e-6 (the far
  // stroke to (0.2, 1.0)) and below their start's 2e-2 (the rotation's box stage).
  double abandon_violation_growth = 0.0;
  // The largest change of any unknown (radians) in one SQP step: far from a solution the
  // linearized boundary equations are poor, and a full step typically shrinks a loop to zero
  // motion, where the displacement (second order in the loop size) has a degenerate Jacobian.
  double max_step = 0.5;
  // Regularize near-symmetric problems: a phase condition also when the BC is only this far
  // from the time-shift symmetry (BoundaryConditions::time_shift_defect). The direct path is
  // then a guess at a nearby phase; the shooting, which has no such condition, finds the
  // extremal. 0: only for exactly symmetric problems.
  double phase_gauge_below = 0.0;
  DirectMethod method = DirectMethod::kSqp;
  // The guess is a solution on a coarser grid (RefineDirect): the interior point starts with a
  // small barrier parameter and bound push so that it stays in that solution's basin.
  bool refinement = false;
  // The library's interior point: the monotone barrier update instead of the adaptive one
  // (docs/interior_point.md IP8). The two take different paths from the same start and end in
  // different local solutions about as often as not (benchmarks/README.md, "box_quality").
  bool monotone_barrier = false;
  // The library's interior point: one line per iteration, for studying a solve (may be empty).
  std::function<void(const std::string&)> trace;
  // The interior-point method evaluates its intervals' step derivatives on up to this many
  // threads (1 ≤ threads ≤ core::kMaxThreads); each interval's are independent of the others,
  // so the solution does not depend on it. (The SQP's reduced form chains the intervals
  // through φ_k: one thread.)
  int threads = 1;
};

// Why the SQP ended.
enum class DirectTermination {
  kConverged,          // feasible and stationary
  kMaxIterations,      // the iteration limit
  kLineSearchFailure,  // no step decreased the merit function
  kStalled,            // steps below the rounding level
  kAbandoned,          // still infeasible after abandon_after iterations, or (interior
                       // point) feasible above abandon_above_energy, or its violation grew
                       // abandon_violation_growth-fold
  kStopped,            // deadline or cancellation
  kSolverFailure,      // the interior-point solver failed (restoration, numerical trouble)
};
const char* DirectTerminationName(DirectTermination termination);

struct DirectSolution {
  Eigen::VectorXd times;  // N+1
  Eigen::MatrixXd q;      // 5 × (N+1): (x, y, φ, θ1, θ2) at the times
  Eigen::MatrixXd u;      // 2 × N: controls on each interval
  double energy = 0.0;    // Σ h|u_k|²
  double constraint_violation = 0.0;
  double optimality = 0.0;  // final max |∇L| (relative)
  bool feasible = false;    // constraints met
  bool converged = false;   // feasible and stationary
  DirectTermination termination = DirectTermination::kMaxIterations;
  int iterations = 0;                     // SQP iterations
  std::vector<double> violation_history;  // constraint violation at each iteration
  // With the box: which angles rest on a face at the solution (2 × (N+1), 0/1) and their
  // bound multipliers ∂L/∂θ (≥ 0 at lower, ≤ 0 at upper bounds).
  Eigen::MatrixXi on_face;
  Eigen::MatrixXd bound_multipliers;
};

// theta_guess: 2 × (N+1) leg angles at the times (projected into the box with options.box;
// with the interior-point method and the box it must lie strictly inside, e.g. a loop about
// the box centre); pose_guess: (x, y, φ)(0). Runs options.method. Throws core::InputError on
// sizes.
DirectSolution SolveDirect(const ShootingProblem& problem, const Eigen::MatrixXd& theta_guess,
                           const Eigen::Vector3d& pose_guess, const DirectOptions& options = {});

// The same transcription on a grid twice as fine (options.intervals = 2N), started from
// `coarse` (its angles at the old nodes, their means at the new midpoints, its start pose): the
// same local solution, resolved better — short boundary arcs of one or two intervals become
// readable, and the energies of successive refinements converge with order 2 (docs/box.md B8).
// An interior-point refinement whose violation grows kRefinementViolationGrowth-fold has left
// that solution and is abandoned (DirectOptions::abandon_violation_growth, unless set).
inline constexpr double kRefinementViolationGrowth = 100.0;
DirectSolution RefineDirect(const ShootingProblem& problem, const DirectSolution& coarse,
                            DirectOptions options);

// The direct path's pose (x, y, φ) integrated from pose0 for the given θ nodes (RK4 per
// interval): 3 × (N+1). Exposed for tests.
Eigen::MatrixXd IntegratePose(const Eigen::MatrixXd& theta, const Eigen::Vector3d& pose0,
                              double horizon);

// The final pose s_N(v), its gradient-weighted Hessian ∇²(νᵀ s_N) and Jacobian ∂s_N/∂v for
// the unknown vector v = (θ1_0, θ2_0, …, θ1_N, θ2_N, x0, y0, φ0). Exposed for tests.
struct FinalPoseDerivatives {
  Eigen::Vector3d pose;
  Eigen::MatrixXd jacobian;  // 3 × n
  Eigen::MatrixXd hessian;   // n × n, of νᵀ s_N
};
FinalPoseDerivatives FinalPoseWithDerivatives(const Eigen::VectorXd& v, double horizon,
                                              const Eigen::Vector3d& nu);

// Costate estimate p(0) and shooting nodes (at problem's K+1 node times) from a direct path.
// fit_residual: RMS misfit of u − ⟨p, F⟩ relative to RMS |u|.
Nodes EstimateShootingNodes(const ShootingProblem& problem, const DirectSolution& direct,
                            double* fit_residual = nullptr);
// The same for a multi-arc structure of the box-constrained problem (docs/box.md, eq. B9): no
// u_i rows where leg i rests on a face, one unknown offset of p_θi after each boundary arc (the
// integral of its multiplier η), no transversality rows for legs pinned to a face; nodes at the
// structure's node times with θ_i = bound and P_i = 0 where leg i rests.
Nodes EstimateShootingNodes(const ShootingProblem& problem, const ArcStructure& structure,
                            const DirectSolution& direct, double* fit_residual = nullptr);

}  // namespace nauplius::shooting
