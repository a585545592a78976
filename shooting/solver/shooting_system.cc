#include "nauplius/shooting/solver/shooting_system.h"

#include <algorithm>
#include <atomic>
#include <stdexcept>

#include "nauplius/shooting/solver/flow_pool.h"
#include "nauplius/core/parallel_for.h"

namespace nauplius::shooting {

ShootingSystem::ShootingSystem(const ShootingProblem& problem, int parameter_equation,
                               const Nodes& reference, const hamiltonian::FlowOptions& flow,
                               int threads)
    : problem_(problem),
      parameter_equation_(parameter_equation),
      equations_(ShootingEquations::For(problem, reference)),
      held_values_(reference.col(0)),
      pool_(std::make_unique<FlowPool>(core::SwimmerModel{2}, flow)),
      threads_(threads) {
  problem.Validate();
  if (reference.cols() != problem.segments + 1) {
    throw std::invalid_argument("continuation start has the wrong number of nodes");
  }
  if (parameter_equation >= static_cast<int>(problem.bc.equations().size())) {
    throw std::invalid_argument("parameter equation index out of range");
  }
  // Only the symmetry gauges are held: values fixed by the BC stay unknowns with their
  // equations, since λ may be one of them.
  const std::vector<int>& held = equations_.gauges.symmetry_held;
  for (int i = 0; i < 10 * (problem.segments + 1); ++i) {
    if (i < 10 && std::find(held.begin(), held.end(), i) != held.end()) continue;
    free_.push_back(i);
  }
}

ShootingSystem::~ShootingSystem() = default;

Eigen::VectorXd ShootingSystem::Pack(const Nodes& nodes) const {
  Eigen::VectorXd y(unknowns());
  for (int j = 0; j < unknowns(); ++j) y[j] = nodes.data()[free_[j]];
  return y;
}

Nodes ShootingSystem::Unpack(const Eigen::VectorXd& y) const {
  Nodes nodes(10, problem_.segments + 1);
  nodes.col(0) = held_values_;
  for (int j = 0; j < unknowns(); ++j) nodes.data()[free_[j]] = y[j];
  return nodes;
}

ShootingProblem ShootingSystem::ProblemAt(double lambda) const {
  ShootingProblem p = problem_;
  if (parameter_equation_ >= 0) p.bc.SetValue(parameter_equation_, lambda);
  return p;
}

bool ShootingSystem::Evaluate(const Eigen::VectorXd& y, double lambda, Eigen::VectorXd& residual,
                              Eigen::MatrixXd* jacobian,
                              Eigen::VectorXd* parameter_derivative) const {
  const Nodes nodes = Unpack(y);
  const int segments = problem_.segments;
  residual.resize(equations());
  // Full Jacobian over all 10(K+1) node values, then the free columns.
  Eigen::MatrixXd full;
  if (jacobian) full.setZero(equations(), 10 * (segments + 1));
  std::atomic<bool> ok{true};
  ParallelFor(segments, threads_, [&](int k) {
    double stm[100];
    auto flow = pool_->Acquire();
    const hamiltonian::IntegrationStatus status = SegmentMismatch(
        *flow, problem_.node_time(k), problem_.node_time(k + 1), nodes.col(k).data(),
        nodes.col(k + 1).data(), equations_.weights, residual.data() + 10 * k, stm);
    if (!status.ok()) ok = false;
    if (!jacobian) return;
    for (int i = 0; i < 10; ++i) {
      for (int j = 0; j < 10; ++j)
        full(10 * k + i, 10 * k + j) = -equations_.weights[i] * stm[i + 10 * j];
      full(10 * k + i, 10 * (k + 1) + i) = equations_.weights[i];
    }
  });
  integrations_ += segments;
  if (!ok) return false;
  // Boundary rows at λ: the parameter equation's right side is λ.
  ShootingEquations at = equations_;
  if (parameter_equation_ >= 0) {
    at.system.rhs[at.system.equation_row[parameter_equation_]] = lambda;
  }
  BoundaryMismatch(at, nodes.col(0), nodes.col(segments), residual.data() + 10 * segments);
  if (jacobian) {
    full.block(10 * segments, 0, at.boundary_rows(), 10) = BoundaryJacobian(at, false);
    full.block(10 * segments, 10 * segments, at.boundary_rows(), 10) = BoundaryJacobian(at, true);
    jacobian->resize(equations(), unknowns());
    for (int j = 0; j < unknowns(); ++j) jacobian->col(j) = full.col(free_[j]);
  }
  if (parameter_derivative) {
    parameter_derivative->setZero(equations());
    if (parameter_equation_ >= 0) {
      const int row = at.system.equation_row[parameter_equation_];
      // The equation is a·c(0) + b·c(T) − λ = 0 (weighted).
      (*parameter_derivative)[10 * segments + row] = -at.row_weights[row];
    }
  }
  return true;
}

}  // namespace nauplius::shooting
