// The multiple-shooting equations R(y, λ) = 0 as a plain nonlinear system with a dense
// Jacobian [∂R/∂y, ∂R/∂λ] (shooting_residuals.h), for the continuation (continuation.h): y
// are the node values without the symmetry gauges, λ the value of one boundary equation. The
// rows are the same as in the Levenberg–Marquardt solve, so both solvers agree on what a
// solution is; every evaluation integrates with the state-transition matrices (one
// consistent numerical map for residuals and Jacobians).
#pragma once

#include <Eigen/Core>
#include <memory>

#include "nauplius/shooting/solver/shooting_residuals.h"

namespace nauplius::shooting {

class FlowPool;

class ShootingSystem {
 public:
  // parameter_equation: index into problem.bc.equations() whose value is λ (−1: none).
  // reference: nodes that fix the weights and the phase condition.
  // Throws std::invalid_argument for a bad index or node size.
  ShootingSystem(const ShootingProblem& problem, int parameter_equation, const Nodes& reference,
                 const hamiltonian::FlowOptions& flow, int threads);
  ~ShootingSystem();

  int unknowns() const { return static_cast<int>(free_.size()); }
  int equations() const { return 10 * problem_.segments + equations_.boundary_rows(); }
  const ShootingProblem& problem() const { return problem_; }

  // Node values ↔ unknowns; Unpack needs the held gauge values, taken from `reference`.
  Eigen::VectorXd Pack(const Nodes& nodes) const;
  Nodes Unpack(const Eigen::VectorXd& y) const;

  // The boundary problem at parameter value λ.
  ShootingProblem ProblemAt(double lambda) const;

  // R(y, λ) and, if requested, ∂R/∂y (equations × unknowns) and ∂R/∂λ. Returns false when an
  // integration fails.
  bool Evaluate(const Eigen::VectorXd& y, double lambda, Eigen::VectorXd& residual,
                Eigen::MatrixXd* jacobian, Eigen::VectorXd* parameter_derivative) const;

  long integrations() const { return integrations_; }

 private:
  ShootingProblem problem_;
  int parameter_equation_;
  ShootingEquations equations_;
  Vector10 held_values_;
  std::vector<int> free_;  // indices into the 10(K+1) node values
  std::unique_ptr<FlowPool> pool_;
  int threads_;
  mutable long integrations_ = 0;
};

}  // namespace nauplius::shooting
