// A stage-wise nonlinear program (docs/interior_point.md, eq. IP1): states x_k ∈ Rⁿ at stages
// k = 0 … N, controls u_k ∈ Rᵐ at k < N, a cost Σ ℓ_k(x_k, u_k) + ℓ_N(x_N), dynamics
// x_{k+1} = F_k(x_k, u_k), a few linear equality rows over any stage variables, and bounds.
// The interior point of interior_point.h solves it; the problem supplies values and exact
// derivatives stage by stage.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace nauplius::core {

struct StagewiseDimensions {
  int stages = 1;    // N ≥ 1 (stages 0 … N)
  int states = 1;    // n ≥ 1
  int controls = 1;  // m ≥ 1
  int stage_size() const { return states + controls; }
};

// Every stage variable: X is n × (N+1), U is m × N.
struct StagewiseTrajectory {
  Eigen::MatrixXd X, U;
};

// One term g·v of a linear row: the variable is state `index` of stage `stage`
// (index < n), or control index − n of that stage.
struct LinearTerm {
  int stage = 0;
  int index = 0;
  double coefficient = 0.0;
};
// Σ terms = value.
struct LinearRow {
  std::vector<LinearTerm> terms;
  double value = 0.0;
};

// The derivatives of stage k < N over z = (x_k, u_k): the cost ℓ_k, its gradient, the next
// state F_k and its Jacobian [A_k B_k], and the Hessian of ℓ_k + λ_{k+1}ᵀF_k. Stage N holds
// ℓ_N(x_N) in `cost`, `gradient` (n) and `hessian` (n × n) only.
struct StageDerivatives {
  double cost = 0.0;
  Eigen::VectorXd gradient;
  Eigen::VectorXd next;
  Eigen::MatrixXd jacobian;  // n × (n + m)
  Eigen::MatrixXd hessian;   // (n + m)², symmetric
};

class StagewiseProblem {
 public:
  virtual ~StagewiseProblem() = default;
  virtual StagewiseDimensions dimensions() const = 0;
  virtual std::vector<LinearRow> linear_rows() const = 0;
  // Bounds of every variable (−∞/+∞ where there is none), shaped like a trajectory.
  virtual StagewiseTrajectory lower_bounds() const = 0;
  virtual StagewiseTrajectory upper_bounds() const = 0;
  // The total cost and every F_k(x_k, u_k) (columns of `next`, n × N) at y; false when they
  // cannot be evaluated (not finite).
  virtual bool Evaluate(const StagewiseTrajectory& y, double& cost,
                        Eigen::MatrixXd& next) const = 0;
  // The derivatives of every stage at y with dynamics multipliers λ (column k − 1 is λ_k, the
  // multiplier of x_k = F_{k−1}, n × N); `out` has N + 1 entries. false when not finite.
  virtual bool Differentiate(const StagewiseTrajectory& y, const Eigen::MatrixXd& lambda,
                             std::vector<StageDerivatives>& out) const = 0;
};

}  // namespace nauplius::core
