// The peers' direct transcription with Ipopt, written the way a user of Ipopt would write it and
// independent of the library's direct stage (shooting/search): it shares with nauplius only the
// problem — the swimmer's control fields (core/swimmer_model.h, docs/model.md §2) and the BC
// grammar (shooting/problem/boundary_conditions.h, docs/cli.md).
//
// Nodes t_k = kT/N, k = 0..N, variables (q_k, u_k) ∈ R⁵ × R² per node; trapezoidal defects
// q_{k+1} − q_k − h/2 (f(q_k, u_k) + f(q_{k+1}, u_{k+1})) = 0 with f(q, u) = Σ u_i F_i(q) and cost
// the trapezoidal quadrature of |u|² (the peer), or with u_k constant on interval k (the box
// benchmark's reference: f(q_k, u_k) + f(q_{k+1}, u_k), cost Σ h|u_k|²); the BC's equations a·c(0)
// + b·c(T) = v as linear constraints; the leg box 0 ≤ θ1 ≤ π ≤ θ2 ≤ 2π as bounds on θ (optional).
// Exact sparse Jacobian and Hessian of the Lagrangian (dual numbers, core/dual.h). Used by
// ipopt_peer (compare.sh) and by the box search-quality benchmark's reference multistart.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "nauplius/shooting/problem/boundary_conditions.h"

namespace nauplius::peers {

inline constexpr int kNodeVariables = 7;  // x, y, φ, θ1, θ2, u1, u2

struct TrapezoidalOptions {
  double horizon = 6.283185307179586;
  int intervals = 200;  // N
  bool box = false;
  int max_iterations = 3000;
  // The start is a solution on a coarser grid (Resample): a small initial barrier parameter and
  // bound push keep the iterates in its basin (Ipopt's default μ = 0.1 pushes them away first).
  bool warm = false;
  // Controls constant on each interval (the box benchmark's reference) instead of at the nodes
  // (the peer as a user writes it); see IntervalControlNlp in trapezoidal_nlp.cc.
  bool interval_controls = false;
};

struct TrapezoidalSolution {
  int status = -1;  // Ipopt's ApplicationReturnStatus
  bool converged = false;
  int iterations = 0;
  double seconds = 0.0;
  double energy = 0.0;    // the transcription's objective
  std::vector<double> x;  // kNodeVariables per node
  // With the box: some angle within 1e-5 of a bound with a bound multiplier above 1e-4.
  bool touches_box = false;
  Eigen::MatrixXd theta() const;  // 2 × (N+1) leg angles at the nodes
};

// A starting point from leg angles at N+1 equal times (2 × (N+1)) and the start pose: the
// poses zero but for φ = pose[2] (Ipopt makes the defects hold), u by differences.
std::vector<double> StartFromLegPath(const Eigen::MatrixXd& theta, const Eigen::Vector3d& pose,
                                     double horizon);
// A solution on `from` intervals interpolated linearly onto `to` intervals (a warm start for a
// finer grid).
std::vector<double> Resample(const std::vector<double>& x, int from, int to);

// One Ipopt solve from `start` (kNodeVariables × (N+1) values).
TrapezoidalSolution SolveTrapezoidal(const shooting::BoundaryConditions& bc,
                                     const TrapezoidalOptions& options,
                                     const std::vector<double>& start);

// A sweep as a user of Ipopt would run one: the BC's equation `equation` takes each of `values`
// in turn, each solve started from the previous solution in one Ipopt application.
struct TrapezoidalSweep {
  double seconds = 0.0;  // the solves only
  int converged = 0;
  std::vector<std::vector<shooting::BoundaryEquation>> problems;
  std::vector<TrapezoidalSolution> solutions;
};
TrapezoidalSweep SweepTrapezoidal(const shooting::BoundaryConditions& bc,
                                  const TrapezoidalOptions& options, std::size_t equation,
                                  const std::vector<double>& values,
                                  const std::vector<double>& start);

}  // namespace nauplius::peers
