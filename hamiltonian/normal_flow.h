// The normal extremal flow (exponential map) of docs/model.md §3: z(t) = (q, p)(t) of
// dz/dt = (∂H_n/∂p, −∂H_n/∂q), optionally with the state-transition matrix
// Φ(t) = ∂z(t)/∂z(t0) (variational equations dΦ/dt = J(z)Φ, J exact), dense trajectories and
// the energy ∫|u|² dt by quadrature. One NormalFlow reuses its CVODES memory across calls;
// it is not thread-safe (use one per thread). Movable: everything the integrator refers to
// lives on the heap with it.
#pragma once

#include <Eigen/Core>
#include <memory>

#include "nauplius/core/swimmer_model.h"
#include "nauplius/hamiltonian/normal_hamiltonian.h"
#include "nauplius/hamiltonian/ode_solver.h"

namespace nauplius::hamiltonian {

// How Φ is integrated. kAugmented: (z, Φ) as one plain ODE of size d + d² (faster here, see
// benchmarks/README.md). kStaggered: CVODES forward sensitivities, staggered corrector, with
// the exact sensitivity right-hand side J·s_j, inside the error control.
enum class SensitivityMethod { kAugmented, kStaggered };

struct FlowOptions {
  IntegratorOptions integrator;
  SensitivityMethod sensitivity_method = SensitivityMethod::kAugmented;
  // The legs that take part in H (normal_hamiltonian.h): all of them on interior arcs.
  unsigned active_legs = kAllLegs;
};

class NormalFlow {
 public:
  // Throws std::invalid_argument for an invalid model or options.
  explicit NormalFlow(const core::SwimmerModel& model, const FlowOptions& options = {});
  ~NormalFlow();
  NormalFlow(NormalFlow&&) noexcept;
  NormalFlow& operator=(NormalFlow&&) noexcept;

  const NormalHamiltonian& hamiltonian() const;
  int dim() const { return hamiltonian().dim(); }
  const FlowOptions& options() const { return options_; }
  void set_options(const FlowOptions& options);

  // z(t1) from z(t0). z: dim() values, in/out. stm: nullptr, or dim()×dim() column-major
  // output Φ(t1) = ∂z(t1)/∂z(t0) (row i, column j = ∂z_i(t1)/∂z_j(t0)).
  IntegrationStatus Propagate(double t0, double t1, double* z, double* stm = nullptr);
  IntegrationStatus Propagate(double t0, double t1, Eigen::VectorXd& z,
                              Eigen::MatrixXd* stm = nullptr);

  // z(t1) from z(t0) with dense output (see OutputRequest) and, if energy is non-null, the
  // quadrature ∫_{t0}^{t1} Σ u_i² dt with u_i = ⟨p, F_i⟩.
  IntegrationStatus Trace(double t0, double t1, double* z, const OutputRequest& output,
                          double* energy = nullptr);

 private:
  struct Problems;
  FlowOptions options_;
  OdeSolver solver_;
  std::unique_ptr<Problems> problems_;
};

}  // namespace nauplius::hamiltonian
