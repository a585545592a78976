// The leg box of docs/model.md §1: 0 ≤ θ1 ≤ … ≤ θ_m ≤ π ≤ θ_{m+1} ≤ … ≤ θ_n ≤ 2π, m = ⌊n/2⌋
// (two legs: 0 ≤ θ1 ≤ π ≤ θ2 ≤ 2π). Membership and the Euclidean distance outside it.
#pragma once

#include <Eigen/Core>

namespace nauplius::core {

// Euclidean distance from the leg angles theta (size n) to the box; 0 inside. Each half is an
// ordered set with bounds, whose projection is the isotonic regression clipped to the bounds.
double LegBoxDistance(const Eigen::Ref<const Eigen::VectorXd>& theta);

// True when LegBoxDistance(theta) ≤ tolerance.
bool InLegBox(const Eigen::Ref<const Eigen::VectorXd>& theta, double tolerance = 0.0);

}  // namespace nauplius::core
