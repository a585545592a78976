// Multiple shooting for normal extremals (MODEL.md §3, §6) solved by Levenberg–Marquardt on
// Ceres: unknowns are the node values z(t_k), k = 0..K; residuals are the continuity
// conditions z(t_{k+1}) − Φ_{t_k→t_{k+1}}(z(t_k)), the boundary and transversality equations
// on (z(0), z(T)), and the phase condition when the BC admits time shifts. Jacobians are
// analytic (the state-transition matrices of the flow). Symmetry gauges hold components of
// z(0) constant (shooting_problem.h); the system is then overdetermined but consistent, so
// every equation (also the one a symmetry makes redundant) stays enforced and is checked at
// the solution by the verification. Ceres is used only in the implementation.
#pragma once

#include <functional>
#include <string>

#include "nauplius/hamiltonian/normal_flow.h"
#include "nauplius/shooting/problem/shooting_problem.h"

namespace nauplius::shooting {

// Integration tolerance inside the solve: 1e-11 keeps the integration error of a segment
// (≈ rtol·|z|·amplification) below the 1e-8 acceptance level of the verification even for
// costates of size ~100, at ~20 % more steps than 1e-10.
inline constexpr double kShootingRtol = 1e-11;
inline constexpr double kShootingAtol = 1e-13;

struct ShootingOptions {
  hamiltonian::FlowOptions flow = [] {
    hamiltonian::FlowOptions f;
    f.integrator.rtol = kShootingRtol;
    f.integrator.atol = kShootingAtol;
    return f;
  }();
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
  // Called after each LM iteration with (iteration, max scaled residual); may be empty.
  std::function<void(int, double)> progress;
};

struct ShootingSummary {
  bool solved = false;  // the target residual was reached
  int iterations = 0;
  long integrations = 0;          // segment integrations (with or without Φ)
  double initial_residual = 0.0;  // max scaled residual before / after
  double final_residual = 0.0;
  double seconds = 0.0;
  std::string message;  // Ceres' termination message or the failure
};

// Solves in place. nodes: 10 × (K+1), the guess on entry (K = problem.segments), the
// solution on exit (also when not solved: the last iterate). Throws std::invalid_argument on
// a size mismatch or invalid problem.
ShootingSummary SolveShooting(const ShootingProblem& problem, Nodes& nodes,
                              const ShootingOptions& options = {});

}  // namespace nauplius::shooting
