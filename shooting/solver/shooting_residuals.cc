#include "nauplius/shooting/solver/shooting_residuals.h"

namespace nauplius::shooting {

ShootingEquations ShootingEquations::For(const ShootingProblem& problem, const Nodes& reference) {
  ShootingEquations e;
  e.system = problem.bc.System();
  e.gauges = ChooseGauges(problem.bc);
  const Vector10 scales = ResidualScales(reference);
  e.weights = scales.cwiseInverse();
  e.row_weights = BoundaryRowScales(e.system, scales).cwiseInverse();
  e.reference = reference.col(0);
  if (e.gauges.time_shift_phase) {
    hamiltonian::NormalHamiltonian h(core::SwimmerModel{2});
    Vector10 g;
    h.VectorField(e.reference.data(), g.data());
    g[core::kX] = g[core::kY] = 0.0;
    for (int index : e.gauges.held) g[index] = 0.0;
    const double norm = g.cwiseProduct(e.weights).norm();
    if (norm > 0.0) {
      e.phase_direction = g.cwiseProduct(e.weights).cwiseProduct(e.weights) / norm;
      e.phase = true;
    }
  }
  return e;
}

hamiltonian::IntegrationStatus SegmentMismatch(hamiltonian::NormalFlow& flow, double t0, double t1,
                                               const double* z, const double* z_next,
                                               const Vector10& w, double* r, double* stm) {
  double end[10];
  std::copy(z, z + 10, end);
  const hamiltonian::IntegrationStatus status = flow.Propagate(t0, t1, end, stm);
  for (int i = 0; i < 10; ++i) r[i] = w[i] * (z_next[i] - end[i]);
  return status;
}

void BoundaryMismatch(const ShootingEquations& equations, const Vector10& z0, const Vector10& zT,
                      double* r) {
  const auto& s = equations.system;
  const Vector10 rows = equations.row_weights.asDiagonal() * (s.start * z0 + s.end * zT - s.rhs);
  for (int i = 0; i < 10; ++i) r[i] = rows[i];
  if (equations.phase) r[10] = equations.phase_direction.dot(z0 - equations.reference);
}

Eigen::MatrixXd BoundaryJacobian(const ShootingEquations& equations, bool end) {
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(equations.boundary_rows(), 10);
  d.topRows(10) =
      equations.row_weights.asDiagonal() * (end ? equations.system.end : equations.system.start);
  if (equations.phase && !end) d.row(10) = equations.phase_direction.transpose();
  return d;
}

}  // namespace nauplius::shooting
