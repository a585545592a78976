// One run of the normal flow from z0 over [0, T] as `nauplius flow` and `nauplius.flow()`
// report it (docs/model.md (3.3)–(3.5)): the end point, the drift of H over every internal
// step, the energy by both routes (2·H·T and the quadrature of |u|²), optional samples of
// the trajectory at equal times and the state-transition matrix.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "nauplius/hamiltonian/normal_flow.h"

namespace nauplius::hamiltonian {

struct FlowRun {
  IntegrationStatus status;      // of the trajectory pass
  IntegrationStatus stm_status;  // of the sensitivity pass (when requested)
  Eigen::VectorXd z_end;         // z(T)
  double h0 = 0.0;
  double h_drift = 0.0;  // max |H(t) − H(0)| over the steps
  double energy = 0.0;   // 2·H(0)·T
  double energy_quadrature = 0.0;
  Eigen::MatrixXd stm;  // ∂z(T)/∂z(0), 10 × 10, when requested
  // Rows t, z (10 values), u1, u2, H at samples + 1 equal times (none when samples = 0).
  std::vector<std::vector<double>> samples;
  bool ok() const { return status.ok() && stm_status.ok(); }
};

// Throws core::InputError for a z0 of the wrong size, a horizon outside (0, 10⁴] or a
// negative sample count; integration failures are in the statuses.
FlowRun RunNormalFlow(const FlowOptions& options, const Eigen::VectorXd& z0, double horizon,
                      int samples, bool sensitivities);

// The same with each sample row (t, z, u1, u2, H: kFlowSampleColumns values) handed to
// `sink` as it is computed instead of kept in FlowRun::samples (memory independent of the
// sample count).
inline constexpr int kFlowSampleColumns = 14;
using FlowSampleSink = std::function<void(const double* row)>;
FlowRun RunNormalFlow(const FlowOptions& options, const Eigen::VectorXd& z0, double horizon,
                      int samples, bool sensitivities, const FlowSampleSink& sink);

}  // namespace nauplius::hamiltonian
