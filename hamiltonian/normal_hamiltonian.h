// The normal Hamiltonian of docs/model.md §3, H_n(q, p) = ½ (P1² + … + Pn²) with P_i = ⟨p, F_i(q)⟩,
// its Hamiltonian vector field (∂H/∂p, −∂H/∂q) and the exact Jacobian of that field.
//
// Derivatives: the control fields and their first and second derivatives in (φ, θ) come from
// the one model of core/ evaluated in nested dual numbers (exact); the Hamiltonian's own
// derivatives follow from H = ½ΣP_i² by the product rule (H is quadratic in p). Tests check
// both against a brute-force nested-dual Hessian of H and against finite differences.
#pragma once

#include <Eigen/Core>

#include "nauplius/core/swimmer_model.h"

namespace nauplius::hamiltonian {

// Every leg takes part (bit i of a leg set = leg i).
inline constexpr unsigned kAllLegs = ~0u;

// z = (q, p) ∈ R^{2(3+n)}; q = (x, y, φ, θ1..θn).
//
// With a leg set `active_legs` that omits some legs, H = ½ Σ_{i active} P_i²: the Hamiltonian
// of a boundary arc, where the omitted legs rest on a face of the box (docs/box.md, eq. B2);
// their angles then stay constant along the flow.
class NormalHamiltonian {
 public:
  // Throws core::InputError for an invalid model (legs outside 1..6).
  explicit NormalHamiltonian(const core::SwimmerModel& model, unsigned active_legs = kAllLegs);

  const core::SwimmerModel& model() const { return model_; }
  int state_dim() const { return model_.state_dim(); }
  int dim() const { return 2 * model_.state_dim(); }

  unsigned active_legs() const { return active_legs_; }

  // H_n(z). z: dim() values.
  double Value(const double* z) const;

  // The extremal controls u_i = P_i(z) = ⟨p, F_i(q)⟩ for active legs, 0 for the others.
  // u: n values.
  void Controls(const double* z, double* u) const;

  // P_leg(z) = ⟨p, F_leg(q)⟩ whether or not the leg is active, and its gradient ∂P/∂z
  // (dim() values).
  double Momentum(const double* z, int leg) const;
  void MomentumGradient(const double* z, int leg, double* gradient) const;

  // f(z) = (∂H/∂p, −∂H/∂q). z, f: dim() values. Allocation-free.
  void VectorField(const double* z, double* f) const;

  // f(z) and its Jacobian J = ∂f/∂z (dim()×dim(), column-major, J[i + dim*j] = ∂f_i/∂z_j).
  // Allocation-free.
  void VectorFieldAndJacobian(const double* z, double* f, double* jacobian) const;

 private:
  core::SwimmerModel model_;
  unsigned active_legs_ = kAllLegs;
};

// Convenience wrappers for tests and the CLI (allocate; not for hot paths).
Eigen::VectorXd HamiltonianVectorField(const NormalHamiltonian& h, const Eigen::VectorXd& z);
Eigen::MatrixXd HamiltonianJacobian(const NormalHamiltonian& h, const Eigen::VectorXd& z);

}  // namespace nauplius::hamiltonian
