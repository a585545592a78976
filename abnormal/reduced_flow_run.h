// One run of the reduced abnormal flow H̃_a = ⟨p,F1⟩⟨p,F5⟩ − ⟨p,F2⟩⟨p,F4⟩ (docs/model.md §5) with
// the quantities both `nauplius abnormal verify` and `nauplius abnormal flow` report: the drift
// of the abnormal constraints ⟨p,F1⟩ = ⟨p,F2⟩ = ⟨p,F3⟩ = 0 and of H̃_a, and the range of the
// implied controls u = (⟨p,F5⟩, −⟨p,F4⟩). Also the annihilator of F1, F2, F3 at a state, where
// abnormal covectors start.
#pragma once

#include <Eigen/Core>
#include <array>

#include "nauplius/hamiltonian/abnormal_flow.h"

namespace nauplius::abnormal {

struct ReducedFlowRun {
  hamiltonian::IntegrationStatus status;
  std::array<double, 3> initial_constraints{};  // ⟨p,F1⟩, ⟨p,F2⟩, ⟨p,F3⟩ at t = 0
  double hamiltonian = 0.0;                     // H̃_a(0)
  double constraint_drift = 0.0;  // max over the accepted steps of |⟨p,F1⟩|, |⟨p,F2⟩|, |⟨p,F3⟩|
  double hamiltonian_drift = 0.0;               // max |H̃_a(t) − H̃_a(0)|
  double control_min = 0.0, control_max = 0.0;  // range of |u|
  double u1_max = 0.0, u2_max = 0.0;            // max |u1| = |⟨p,F5⟩|, max |u2| = |⟨p,F4⟩|
};

// Integrates z = (q, p) (10 values) from t = 0 to t1 in place, observing every step.
ReducedFlowRun TraceReducedFlow(hamiltonian::ReducedAbnormalFlow& flow, double t1, double* z);

// Rows F1ᵀ, F2ᵀ, F3ᵀ at the two-leg state q: abnormal covectors p satisfy C p = 0.
Eigen::Matrix<double, 3, 5> AbnormalConstraintRows(const Eigen::Matrix<double, 5, 1>& q);

}  // namespace nauplius::abnormal
