// A normal-extremal boundary-value problem for multiple shooting (MODEL.md §3, §6): the
// boundary conditions, the horizon T and K equal segments; the node values z(t_k), k = 0..K,
// that are its unknowns; guesses for them; the symmetry gauges the solver imposes; and the
// body-label/2π shifts that fit a solution into the leg box (§1, §2).
#pragma once

#include <Eigen/Core>
#include <numbers>
#include <vector>

#include "nauplius/shooting/problem/boundary_conditions.h"

namespace nauplius::shooting {

// Default number of segments. An independent prototype needed K ≥ 10 on stroke problems (the
// elastica flow amplifies perturbations ~1e7 over one period). Measured here from six 1e-3
// perturbations of each reference extremal: K = 1 and 5 fail on the elastica, K = 10 and 12
// need up to 56 and 40 LM iterations there, K = 20 at most 10 (median 35 ms), while the easy
// problems stay at 3–4 iterations for every K (README, "Shooting").
inline constexpr int kDefaultSegments = 20;

struct ShootingProblem {
  BoundaryConditions bc;
  double horizon = 2.0 * std::numbers::pi;  // T
  int segments = kDefaultSegments;          // K ≥ 1

  double node_time(int k) const { return horizon * k / segments; }
  // Throws std::invalid_argument for T ≤ 0 or non-finite, or K < 1.
  void Validate() const;
};

// z(t_k) as the columns of a 10 × (K+1) matrix.
using Nodes = Eigen::Matrix<double, 10, Eigen::Dynamic>;

// Row scaling of residuals (solve and verification): an equation on quantities z_i is divided
// by max(1, max_k |z_i(t_k)|), so "residual" is a relative error for large quantities and an
// absolute one for O(1) quantities.
Eigen::Matrix<double, 10, 1> ResidualScales(const Nodes& nodes);
// The same for the 10 boundary rows: the largest scale of the quantities a row involves.
Eigen::Matrix<double, 10, 1> BoundaryRowScales(const BoundarySystem& system,
                                               const Eigen::Matrix<double, 10, 1>& scales);

// Guesses. From z(0) by integrating the flow to every node time (single-shooting guess), or
// from a sampled trajectory (times increasing from 0, states as columns): each node is
// propagated from the last sample at or before it when `propagate`, else interpolated
// linearly. Throw std::invalid_argument when the samples do not cover [0, T] or an
// integration fails.
Nodes NodesFromInitialState(const ShootingProblem& problem, const Eigen::Matrix<double, 10, 1>& z0);
Nodes NodesFromTrajectory(const ShootingProblem& problem, const std::vector<double>& times,
                          const std::vector<Eigen::Matrix<double, 10, 1>>& states, bool propagate);

// A basis of the symmetries {B^c R^τ} (boundary_conditions.h) the BC leaves unbroken, as
// (c, τ) pairs; 0, 1 or 2 of them.
struct Symmetry {
  double body_label = 0.0;  // c: φ += c, θ −= c
  double rotation = 0.0;    // τ: φ += τ, (x, y), (p_x, p_y) rotated by τ
};
std::vector<Symmetry> ContinuousSymmetries(const BoundaryConditions& bc);

// Applies s (scaled by `amount`) to every node: an exact symmetry of the flow.
void ApplySymmetry(const Symmetry& s, double amount, Nodes& nodes);

// Components of z(0) the solver holds constant: values fixed by the BC, and one gauge per
// continuous symmetry (a component of φ(0), θ1(0), θ2(0) that the symmetry moves, chosen so
// the held set removes every symmetry direction). time_shift_phase: the BC admits time
// shifts along periodic solutions, fixed by the phase condition
// ⟨z(0) − z_ref(0), f(z_ref(0))⟩ = 0 on the (φ, θ, p) components.
struct Gauges {
  std::vector<int> held;           // indices into z(0): BC-fixed values and symmetry gauges
  std::vector<std::string> why;    // one reason per held index
  std::vector<int> symmetry_held;  // the symmetry gauges alone
  bool time_shift_phase = false;
};
Gauges ChooseGauges(const BoundaryConditions& bc);

// Applies the fixed start values of the BC to nodes.col(0) (so the held values are right).
void ApplyFixedStartValues(const BoundaryConditions& bc, Nodes& nodes);

// Shift that moves a solution into the leg box: a symmetry of the BC that moves θ (θ −= c)
// and θ_i ↦ θ_i + 2πk_i for legs whose θ has no fixed value. Chosen from samples of (θ1, θ2)
// along the trajectory.
struct BoxShift {
  Symmetry symmetry;  // applied with amount 1
  int turns[2] = {0, 0};
  bool any() const {
    return symmetry.body_label != 0.0 || symmetry.rotation != 0.0 || turns[0] != 0 || turns[1] != 0;
  }
};
BoxShift FitToBox(const BoundaryConditions& bc, const std::vector<Eigen::Vector2d>& theta_samples);
void ApplyBoxShift(const BoxShift& shift, Nodes& nodes);

}  // namespace nauplius::shooting
