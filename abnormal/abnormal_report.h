// Everything `nauplius abnormal verify` reports (docs/model.md §4, §5, §9): every printed abnormal
// curve checked over several parameter sets, corrected/general formulas where printed ones
// fail or are special cases, the dimension of the abnormal covector space along each curve,
// runs of the reduced abnormal flow on and slightly off the annihilator of F1, F2, F3, and the
// no-net-motion corollary for strokes inside S.
#pragma once

#include <string>
#include <vector>

#include "nauplius/abnormal/abnormal_curves.h"
#include "nauplius/abnormal/curve_checks.h"

namespace nauplius::abnormal {

struct CurveVerdict {
  CurveFamily family;
  CostateFormula formula;
  std::string formula_name;  // "printed", "corrected", or "general" (q², a superset of p²)
  CurveParameters params;
  CurveChecks checks;
};

struct CovectorSpaceVerdict {
  CurveFamily family;
  int dimension = 0;
  int printed_span = 0;    // dimension spanned by the printed formula's instances
  int corrected_span = 0;  // by the corrected/general formula's instances
};

struct ReducedFlowVerdict {
  int annihilator_dimension = 0;  // of span{F1, F2, F3} off S
  double constraint_drift = 0.0;  // max |⟨p,F1⟩|, |⟨p,F2⟩|, |⟨p,F3⟩| over t ∈ [0, 20]
  double hamiltonian_drift = 0.0;               // max |H̃_a(t) − H̃_a(0)|
  double control_min = 0.0, control_max = 0.0;  // range of |u| = |(⟨p,F5⟩, −⟨p,F4⟩)|
  bool a_control_vanishes_identically = false;
  double off_annihilator_epsilon = 1e-6;
  double off_annihilator_growth = 0.0;  // max over t of constraint / ε when started ε off
  int runs = 0;
};

struct AbnormalReport {
  std::vector<CurveVerdict> curves;
  std::vector<CovectorSpaceVerdict> spaces;
  ReducedFlowVerdict reduced_flow;
  double singular_stroke_net_motion = 0.0;
};

// Runs all checks (about a second). Throws std::runtime_error if an integration fails.
AbnormalReport VerifyAbnormalClaims();

}  // namespace nauplius::abnormal
