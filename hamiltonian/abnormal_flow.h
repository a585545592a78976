// The reduced abnormal Hamiltonian of docs/model.md §5, H̃_a = ⟨p,F1⟩⟨p,F5⟩ − ⟨p,F2⟩⟨p,F4⟩ (two
// legs), its vector field by automatic differentiation (F4, F5 are brackets, so this needs
// third derivatives of F, done by nested duals), and its flow. Abnormal curves off the
// singular set solve this flow started on {⟨p,F1⟩ = ⟨p,F2⟩ = ⟨p,F3⟩ = 0}; on that set the
// controls are u = (⟨p,F5⟩, −⟨p,F4⟩), which satisfy u1⟨p,F4⟩ + u2⟨p,F5⟩ = 0.
#pragma once

#include <Eigen/Core>
#include <array>

#include "nauplius/core/swimmer_model.h"
#include "nauplius/hamiltonian/ode_solver.h"

namespace nauplius::hamiltonian {

class ReducedAbnormalFlow {
 public:
  // Throws std::invalid_argument unless the model has two legs, or for invalid options.
  explicit ReducedAbnormalFlow(const core::SwimmerModel& model,
                               const IntegratorOptions& options = {});
  ~ReducedAbnormalFlow();
  ReducedAbnormalFlow(ReducedAbnormalFlow&&) noexcept;

  static constexpr int kDim = 10;

  // H̃_a(z) and its vector field (∂H̃/∂p, −∂H̃/∂q). z, f: 10 values.
  double Value(const double* z) const;
  void VectorField(const double* z, double* f) const;

  // (⟨p,F1⟩, ⟨p,F2⟩, ⟨p,F3⟩, ⟨p,F4⟩, ⟨p,F5⟩) at z.
  std::array<double, 5> Momenta(const double* z) const;

  // Integrates z from t0 to t1 (in/out) with optional dense output.
  IntegrationStatus Trace(double t0, double t1, double* z, const OutputRequest* output = nullptr);

 private:
  struct Problem;
  core::SwimmerModel model_;
  OdeSolver solver_;
  std::unique_ptr<Problem> problem_;
};

}  // namespace nauplius::hamiltonian
