// The equations of multiple shooting (MODEL.md §3, §6), shared by every solver that works on
// them — Levenberg–Marquardt on Ceres (multiple_shooting.h) and the continuation's
// Gauss–Newton corrector (shooting_system.h): the row weights, the boundary and
// transversality rows, the phase condition for time-shift symmetric problems, and the
// continuity mismatch of one segment with its state-transition matrix.
#pragma once

#include <Eigen/Core>

#include "nauplius/hamiltonian/normal_flow.h"
#include "nauplius/shooting/problem/shooting_problem.h"

namespace nauplius::shooting {

using Vector10 = Eigen::Matrix<double, 10, 1>;

struct ShootingEquations {
  BoundarySystem system;
  Gauges gauges;
  Vector10 weights;      // continuity rows: 1 / ResidualScales
  Vector10 row_weights;  // boundary rows: 1 / BoundaryRowScales
  bool phase = false;    // the phase condition is present
  Vector10 reference = Vector10::Zero();
  Vector10 phase_direction = Vector10::Zero();

  int boundary_rows() const { return 10 + (phase ? 1 : 0); }

  // Weights from `reference` nodes (fixed for a whole solve), the phase condition
  // ⟨z(0) − z_ref(0), g⟩ = 0 with g = f(z_ref(0)) on (φ, θ, p) in scaled coordinates.
  static ShootingEquations For(const ShootingProblem& problem, const Nodes& reference);
};

// r = w ⊙ (z_next − Φ_{t0→t1}(z)); stm (if non-null) receives Φ' = ∂Φ/∂z (10×10,
// column-major), so ∂r/∂z = −diag(w)·Φ' and ∂r/∂z_next = diag(w).
hamiltonian::IntegrationStatus SegmentMismatch(hamiltonian::NormalFlow& flow, double t0, double t1,
                                               const double* z, const double* z_next,
                                               const Vector10& w, double* r, double* stm);

// The boundary rows W(A0·z(0) + AT·z(T) − b) and the phase row: r has boundary_rows()
// entries; d_start, d_end (boundary_rows() × 10) are its constant Jacobians.
void BoundaryMismatch(const ShootingEquations& equations, const Vector10& z0, const Vector10& zT,
                      double* r);
Eigen::MatrixXd BoundaryJacobian(const ShootingEquations& equations, bool end);

}  // namespace nauplius::shooting
