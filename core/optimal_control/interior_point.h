// A primal-dual interior-point method with a filter line search for stage-wise programs
// (docs/interior_point.md, eqs. IP2–IP9): the barrier problem's Newton steps from the Riccati
// factorization of riccati_kkt.h with inertia correction, the fraction-to-the-boundary rule, a
// backtracking filter line search with second-order corrections, and a monotone barrier
// parameter, as in Ipopt (Wächter and Biegler, Math. Program. 106, 2006). Every solve touches
// only its own workspace: solves run in parallel on any threads.
#pragma once

#include <functional>
#include <string>

#include "nauplius/core/optimal_control/stagewise_problem.h"

namespace nauplius::core {

struct InteriorPointOptions {
  int max_iterations = 3000;
  double tolerance = 1e-8;             // the scaled error E_0 (IP9)
  double constraint_tolerance = 1e-8;  // max |c| to call a point feasible
  double mu_init = 0.1;                // the first barrier parameter
  // The start is moved at least this far inside its bounds (relative, Ipopt's bound_push and
  // bound_frac): small values for a start that is already a solution on a coarser grid.
  double bound_push = 1e-2;
  // Bound multipliers start at μ/s (Ipopt's mu-based initialization) instead of 1: consistent
  // with a small mu_init at a start near a solution.
  bool mu_based_bound_multipliers = false;
  // The barrier update (docs/interior_point.md IP8): adaptive (Mehrotra's probing in free mode,
  // monotone when the KKT error stalls; Ipopt's mu_strategy adaptive) or monotone.
  bool adaptive_barrier = true;
  // Linear rows carried by the Schur complement become elastic (docs/interior_point.md IP10):
  // G v − b = p − n with p, n ≥ 0 and ρ(p + n) added to the cost, so every iterate is
  // feasible for them and the line search never stalls on a start that violates them; ρ grows
  // tenfold whenever the penalized problem converges with a row still violated.
  bool elastic_rows = false;
  double elastic_penalty = 1e3;
  // A line search that finds no acceptable step enters the restoration phase (IP8); off for
  // the restoration phase's own solve.
  bool restoration = true;
  // One line per iteration (and per restoration), for studying a solve (may be empty).
  std::function<void(const std::string&)> trace;
  // Called after every iteration's convergence test; returning false ends the solve.
  struct Iteration {
    int iteration = 0;
    double objective = 0.0, violation = 0.0, error = 0.0, mu = 0.0;
    const StagewiseTrajectory* y = nullptr;  // the iterate
  };
  std::function<bool(const Iteration&)> callback;
};

enum class InteriorPointStatus {
  kConverged,
  kMaxIterations,
  kLineSearchFailure,  // no acceptable step (there is no restoration phase)
  kStoppedByCallback,
  kEvaluationFailure,     // the problem could not be evaluated at the start
  kFactorizationFailure,  // no regularization gave the right inertia
};
const char* InteriorPointStatusName(InteriorPointStatus status);

struct InteriorPointResult {
  InteriorPointStatus status = InteriorPointStatus::kMaxIterations;
  int iterations = 0;
  StagewiseTrajectory y;
  StagewiseTrajectory z_lower, z_upper;  // bound multipliers (0 where a bound is infinite)
  Eigen::MatrixXd lambda;                // dynamics multipliers (n × N)
  Eigen::VectorXd nu;                    // linear-row multipliers
  double objective = 0.0;
  double violation = 0.0;  // max |c|
  double error = 0.0;      // E_0 at y
  bool converged() const { return status == InteriorPointStatus::kConverged; }
};

// Solves `problem` from `start` (shapes as problem.dimensions(); moved inside the bounds).
// Throws std::invalid_argument for a start of the wrong shape or inconsistent bounds.
InteriorPointResult SolveStagewise(const StagewiseProblem& problem,
                                   const StagewiseTrajectory& start,
                                   const InteriorPointOptions& options = {});

}  // namespace nauplius::core
