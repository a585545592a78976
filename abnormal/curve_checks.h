// Numerical verification of the abnormal curves of docs/model.md §5 (abnormal_curves.h), each
// check a number with a stated tolerance:
//   horizontality  max_t |dq/dt − (F1+F2)(q)|           (d/dt of the closed form by AD)
//   costate        max_t |dp/dt + ∂_q⟨p, F1+F2⟩|
//   constraints    max_t max(|⟨p,F1⟩|, |⟨p,F2⟩|, |⟨p,F3⟩|, |u1⟨p,F4⟩ + u2⟨p,F5⟩|)
//   integration    max_t |z_CVODES(t) − z_closed(t)| from the closed form's z(0), t ∈ [0, 10]
//   radius, rate   the integrated xy path's fitted circle against the printed radius and
//                  angular rate
// plus the dimension of the space of abnormal covectors along a curve and whether a formula
// family spans it, and the corollary that strokes inside S give no net motion.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "nauplius/abnormal/abnormal_curves.h"

namespace nauplius::abnormal {

// Tolerances. The closed forms and their AD derivatives are exact up to rounding (~1e-15);
// CVODES at rtol 1e-12 over t ≤ 10 keeps the integration error below ~1e-10; the circle fit
// inherits it.
inline constexpr double kExactTolerance = 1e-10;       // horizontality, costate, constraints
inline constexpr double kIntegrationTolerance = 1e-8;  // integration, radius, rate
inline constexpr double kCheckHorizon = 10.0;
inline constexpr int kCheckSamples = 200;

struct CurveChecks {
  double horizontality = 0.0, costate = 0.0, constraints = 0.0;
  double integration = 0.0, radius = 0.0, rate = 0.0;
  double fitted_radius = 0.0, fitted_rate = 0.0;
  bool holds() const;
};

// The closed form as a function of t: q, p (5 each). Lets tests feed deliberately wrong
// curves through the same checks.
using CurveFunction = std::function<void(double t, double* q, double* p, double* dq, double* dp)>;

// The family's closed form (with exact time derivatives).
CurveFunction ClosedForm(CurveFamily family, CostateFormula formula, const CurveParameters& a);

// All checks for `curve`, whose xy projection should be a circle of printed radius and rate.
// Throws std::runtime_error if the integration fails.
CurveChecks CheckCurve(const CurveFunction& curve, double printed_radius, double printed_rate);

// Dimension of the space of costates p(0) for which the costate solution along the curve
// (started at q(0) of `curve`) satisfies the four abnormal constraints at every sample time,
// and the dimension of the span of `family_members` (p(0) of formula instances) inside it.
struct CovectorSpace {
  int dimension = 0;
  int spanned_by_formula = 0;
};
CovectorSpace AbnormalCovectorSpace(const CurveFunction& curve,
                                    const std::vector<CurveFunction>& family_members);

// The corollary of docs/model.md §5: a stroke inside S (forth and back along a singular line, in
// several legs of different lengths) gives no net rotation or displacement. Returns the
// largest |net rotation| or |net displacement| over both sets (S1 both signs, S2).
double SingularStrokeNetMotion();

}  // namespace nauplius::abnormal
