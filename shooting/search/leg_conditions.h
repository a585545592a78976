// What the boundary conditions say about each leg angle θ_i (docs/model.md §6): fixed start and
// end values and a coupling θ_i(T) = θ_i(0) + offset. Candidate leg motions (candidates.h,
// box_starts.h) are built to satisfy these exactly.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "nauplius/shooting/problem/boundary_conditions.h"

namespace nauplius::shooting {

struct LegConditions {
  bool start_fixed = false, end_fixed = false, coupled = false;
  double start = 0.0, end = 0.0, offset = 0.0;  // θ(0), θ(T), θ(T) − θ(0) when given
};

// Leg `leg` (0 or 1) of `bc`.
LegConditions ConditionsOf(const BoundaryConditions& bc, int leg);

// Both legs coupled with a whole number of turns: a stroke.
bool LegsPeriodic(const LegConditions legs[2]);

// The displacement (x, y)(T) − (x, y)(0) the BC fixes, if it fixes both ends of x and y.
std::optional<Eigen::Vector2d> TargetDisplacementOf(const BoundaryConditions& bc);

}  // namespace nauplius::shooting
