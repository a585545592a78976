// The continuous symmetries of docs/model.md §2 that a boundary-value problem leaves
// unbroken (body-label shift, plane rotation, time shift), the gauges that remove them from
// the shooting system, and the exact symmetry shifts that move a solution into the leg box.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "nauplius/shooting/problem/shooting_problem.h"

namespace nauplius::shooting {

// A basis of the symmetries {B^c R^τ} (boundary_conditions.h) the BC leaves unbroken, as
// (c, τ) pairs; 0, 1 or 2 of them.
struct Symmetry {
  double body_label = 0.0;  // c: φ += c, θ −= c
  double rotation = 0.0;    // τ: φ += τ, (x, y), (p_x, p_y) rotated by τ
};
// theta_pinned: a leg angle is pinned to a face of the box (boundary arcs, end faces), which
// breaks every symmetry that moves θ.
std::vector<Symmetry> ContinuousSymmetries(const BoundaryConditions& bc, bool theta_pinned = false);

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
// theta_pinned as above; time_shift_broken: the arc structure pins an end (arc_structure.h).
Gauges ChooseGauges(const BoundaryConditions& bc, bool theta_pinned = false,
                    bool time_shift_broken = false);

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
// The largest distance of the samples from the box after `shift` (0: it fits).
double BoxDistanceAfter(const BoxShift& shift, const std::vector<Eigen::Vector2d>& theta_samples);
void ApplyBoxShift(const BoxShift& shift, Nodes& nodes);

}  // namespace nauplius::shooting
