// A normal-extremal boundary-value problem for multiple shooting (docs/model.md §3, §6): the
// boundary conditions, the horizon T and K equal segments, and the node values z(t_k),
// k = 0..K, that are its unknowns, with the row scaling every residual uses
// (docs/methods.md, "Residuals").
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

// Limits (docs/guarantees.md, "Limits"): beyond them the work or memory of one solve is out
// of proportion (10 000 segments: ~10⁵ unknowns in one sparse factorization) or the flow over
// the horizon is meaningless in double precision.
inline constexpr int kMaxSegments = 2000;
inline constexpr double kMaxHorizon = 10000.0;

struct ShootingProblem {
  BoundaryConditions bc;
  double horizon = 2.0 * std::numbers::pi;  // T
  int segments = kDefaultSegments;          // K ≥ 1

  double node_time(int k) const { return horizon * k / segments; }
  // Throws core::InputError for T outside (0, kMaxHorizon] or K outside 1..kMaxSegments.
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

}  // namespace nauplius::shooting
