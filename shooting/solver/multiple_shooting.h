// Multiple shooting for normal extremals (docs/methods.md §M1–M3) solved by
// Levenberg–Marquardt on Ceres: the unknowns and rows of shooting_system.h (node values,
// junction times of a multi-arc structure), analytic Jacobians from the state-transition
// matrices. Symmetry gauges hold components of z(0) constant; the system is then
// overdetermined but consistent, so every equation (also the one a symmetry makes redundant)
// stays enforced and is checked at the solution by the verification. Ceres is used only in
// the implementation, single-threaded: segments are integrated on the process's thread pool
// (core/thread_pool.h) before Ceres reads them.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "nauplius/hamiltonian/normal_flow.h"
#include "nauplius/shooting/problem/arc_structure.h"
#include "nauplius/shooting/problem/shooting_problem.h"

namespace nauplius::shooting {

// Integration tolerance inside the solve: 1e-11 keeps the integration error of a segment
// (≈ rtol·|z|·amplification) below the 1e-8 acceptance level of the verification even for
// costates of size ~100, at ~20 % more steps than 1e-10.
inline constexpr double kShootingRtol = 1e-11;
inline constexpr double kShootingAtol = 1e-13;
inline constexpr int kMaxLmIterations = 10000;  // a bound on --max-iterations

struct ShootingOptions {
  hamiltonian::FlowOptions flow = [] {
    hamiltonian::FlowOptions f;
    f.integrator.rtol = kShootingRtol;
    f.integrator.atol = kShootingAtol;
    return f;
  }();  // flow.integrator.stop: the run's deadline and cancellation
  int max_iterations = 100;
  // Stop as soon as every scaled residual is below this. The integration noise of the solve
  // itself (rtol 1e-11, and the map without Φ integrated on other steps than with Φ) is
  // ~1e-10, so asking for less makes LM chase noise; the verification at 100× tighter
  // tolerance then measures the true residual.
  double target_residual = 1e-9;
  // Then a few iterations on one consistent map (every evaluation with Φ) aim at this.
  double polish_residual = 1e-12;
  int threads = 2;
  // Give up early on hopeless starts (the global search tries many): stop after
  // `abandon_after` iterations if the residual is still above `abandon_above`. 0 = never.
  int abandon_after = 0;
  double abandon_above = 1e-3;
  // When LM stalls between the target and 1e-2, dense Gauss–Newton on the consistent map (up to
  // 30 factorizations of the whole system: seconds for 60 segments, a minute for 120). The box
  // search turns it off once it has a verified extremal.
  bool dense_fallback = true;
  // Called after each LM iteration with (iteration, max scaled residual); may be empty.
  std::function<void(int, double)> progress;

  // Throws core::InputError for limits out of range (iterations 1..kMaxLmIterations, threads
  // 1..core::kMaxThreads, residual targets positive).
  void Validate() const;
};

// Why a solve ended (like Ceres' termination_type).
enum class ShootingTermination {
  kConverged,           // the target residual was reached
  kNoConvergence,       // the iteration limit, or Ceres found no further decrease
  kAbandoned,           // the abandon rule of ShootingOptions
  kIntegrationFailure,  // a segment could not be integrated at the final iterate
  kStopped,             // the run's deadline passed or it was cancelled
};
const char* TerminationName(ShootingTermination termination);  // "converged", ...

struct ShootingSummary {
  ShootingTermination termination = ShootingTermination::kNoConvergence;
  std::string message;  // what happened, readable (Ceres' message or the failure)
  int iterations = 0;
  long integrations = 0;          // segment integrations (with or without Φ)
  double initial_residual = 0.0;  // max scaled residual before / after
  double final_residual = 0.0;
  double seconds = 0.0;
  bool solved() const { return termination == ShootingTermination::kConverged; }
};

// Solves in place: nodes (10 × (K+1), K = structure.total_segments()) and the structure's
// junction times hold the guess on entry and the last iterate on exit. Throws core::InputError
// for a size mismatch, an invalid problem or structure, or invalid options.
ShootingSummary SolveShooting(const ShootingProblem& problem, ArcStructure& structure, Nodes& nodes,
                              const ShootingOptions& options = {});
// The unconstrained case: one interior arc of problem.segments segments.
ShootingSummary SolveShooting(const ShootingProblem& problem, Nodes& nodes,
                              const ShootingOptions& options = {});

}  // namespace nauplius::shooting
