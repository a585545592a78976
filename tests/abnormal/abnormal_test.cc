// Checks of the abnormal curves (docs/model.md §5): every check can fail on a deliberately wrong
// curve, and the program's verdicts agree with an independent derivation done here — the
// annihilator of F1, F2, F3 along each curve, with F1, F2 from the paper's closed forms and
// F3 = [F1, F2] by central differences of them (no AD, no bracket code).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "nauplius/abnormal/abnormal_report.h"
#include "nauplius/core/closed_form_fields.h"

namespace nauplius::abnormal {
namespace {

using Vector5 = Eigen::Matrix<double, 5, 1>;

// F3 = [F1, F2] = DF2·F1 − DF1·F2 from central differences (h = 1e-5, error ~1e-10).
Eigen::Matrix<double, 5, 3> IndependentFields(const Vector5& q) {
  const auto f = core::ClosedFormTwoLegFields(q);
  Eigen::Matrix<double, 5, 5> d1, d2;
  for (int j = 0; j < 5; ++j) {
    Vector5 qp = q, qm = q;
    qp[j] += 1e-5;
    qm[j] -= 1e-5;
    const auto fp = core::ClosedFormTwoLegFields(qp), fm = core::ClosedFormTwoLegFields(qm);
    d1.col(j) = (fp.col(0) - fm.col(0)) / 2e-5;
    d2.col(j) = (fp.col(1) - fm.col(1)) / 2e-5;
  }
  Eigen::Matrix<double, 5, 3> out;
  out << f.col(0), f.col(1), d2 * f.col(0) - d1 * f.col(1);
  return out;
}

// Does the formula's p(t) satisfy ⟨p,F1⟩ = ⟨p,F2⟩ = ⟨p,F3⟩ = 0 along its curve (to the
// accuracy of the differences)?
bool IndependentlyAbnormal(CurveFamily family, CostateFormula formula, const CurveParameters& a) {
  for (double t : {0.0, 0.9, 2.3, 5.1}) {
    double q[5], p[5];
    EvaluateCurve(family, formula, a, t, q, p);
    const Eigen::Matrix<double, 5, 3> f = IndependentFields(Eigen::Map<const Vector5>(q));
    const Eigen::Map<const Vector5> pv(p);
    if ((f.transpose() * pv).cwiseAbs().maxCoeff() > 1e-6) return false;
  }
  return true;
}

TEST(AbnormalCurvesTest, VerdictsAgreeWithIndependentDerivation) {
  const AbnormalReport report = VerifyAbnormalClaims();
  ASSERT_EQ(report.curves.size(), 18u);  // q2 printed+general, q1± printed+corrected, 3 sets
  for (const auto& v : report.curves) {
    const bool expected = IndependentlyAbnormal(v.family, v.formula, v.params);
    EXPECT_EQ(v.checks.holds(), expected) << CurveName(v.family) << " " << v.formula_name
                                          << " c = (" << v.params.c1 << ", " << v.params.c2 << ")";
    // The curves themselves (horizontality, radius, rate) hold for every family.
    EXPECT_LE(v.checks.horizontality, kExactTolerance);
    EXPECT_LE(v.checks.radius, kIntegrationTolerance);
    EXPECT_LE(v.checks.rate, kIntegrationTolerance);
  }
}

TEST(AbnormalCurvesTest, PrintedFirstOrderCostateFailsExactlyWhereTheDerivationSays) {
  // Independent derivation: on the "+" branch the printed p¹ is abnormal only for c2 = 0
  // (its p_θ2 coefficient −102c2 should be −10c2); on the "−" branch never.
  CurveParameters only_c1, with_c2;
  only_c1.c1 = 1.0;
  with_c2.c1 = 0.3, with_c2.c2 = 1.0, with_c2.phi0 = 0.4;
  EXPECT_TRUE(IndependentlyAbnormal(CurveFamily::kQ1Plus, CostateFormula::kPrinted, only_c1));
  EXPECT_FALSE(IndependentlyAbnormal(CurveFamily::kQ1Plus, CostateFormula::kPrinted, with_c2));
  EXPECT_FALSE(IndependentlyAbnormal(CurveFamily::kQ1Minus, CostateFormula::kPrinted, only_c1));
  EXPECT_TRUE(IndependentlyAbnormal(CurveFamily::kQ1Minus, CostateFormula::kCorrected, with_c2));
  EXPECT_TRUE(IndependentlyAbnormal(CurveFamily::kQ2, CostateFormula::kPrinted, with_c2));
}

TEST(AbnormalCurvesTest, CovectorSpaceDimensions) {
  // Independent argument: on S2, F3 ≡ 0 and F4 = −F5, so only ⟨p,F1⟩ = ⟨p,F2⟩ = 0 constrain
  // p(0) (they are then preserved), leaving 5 − 2 = 3 dimensions; on S1, F1, F2, F3 are
  // independent and ⟨p, F4 + F5⟩ = 0 holds automatically, leaving 2.
  const AbnormalReport report = VerifyAbnormalClaims();
  ASSERT_EQ(report.spaces.size(), 3u);
  EXPECT_EQ(report.spaces[0].dimension, 3);
  EXPECT_EQ(report.spaces[0].printed_span, 1);  // p² = (0, 0, 6, 1, 1) only
  EXPECT_EQ(report.spaces[0].corrected_span, 3);
  EXPECT_EQ(report.spaces[1].dimension, 2);
  EXPECT_EQ(report.spaces[2].dimension, 2);
  EXPECT_EQ(report.spaces[1].corrected_span, 2);
  EXPECT_EQ(report.spaces[2].corrected_span, 2);
  EXPECT_EQ(report.reduced_flow.annihilator_dimension, 2);
  EXPECT_LE(report.reduced_flow.constraint_drift, 1e-9);
  EXPECT_FALSE(report.reduced_flow.a_control_vanishes_identically);
  EXPECT_LE(report.singular_stroke_net_motion, 1e-9);
}

TEST(CurveChecksTest, EveryCheckCanFail) {
  CurveParameters a;
  a.phi0 = 0.4, a.c1 = 1.0;
  const CurveFunction good = ClosedForm(CurveFamily::kQ1Plus, CostateFormula::kCorrected, a);
  const CurveChecks ok =
      CheckCurve(good, PrintedRadius(CurveFamily::kQ1Plus), PrintedRate(CurveFamily::kQ1Plus));
  ASSERT_TRUE(ok.holds());
  // Wrong radius (the xy circle 2% larger): not horizontal, does not match the integration.
  const CurveFunction wide = [&](double t, double* q, double* p, double* dq, double* dp) {
    good(t, q, p, dq, dp);
    double q0[5], p0[5];
    good(0.0, q0, p0, nullptr, nullptr);
    for (int i = 0; i < 2; ++i) {
      q[i] = q0[i] + 1.02 * (q[i] - q0[i]);
      if (dq) dq[i] *= 1.02;
    }
  };
  const CurveChecks w =
      CheckCurve(wide, PrintedRadius(CurveFamily::kQ1Plus), PrintedRate(CurveFamily::kQ1Plus));
  EXPECT_FALSE(w.holds());
  EXPECT_GT(w.horizontality, kExactTolerance);
  EXPECT_GT(w.integration, kIntegrationTolerance);
  // A wrong printed radius or rate is caught by the circle fit of the true curve.
  EXPECT_GT(CheckCurve(good, 1.01 * PrintedRadius(CurveFamily::kQ1Plus), 0.4).radius,
            kIntegrationTolerance);
  EXPECT_GT(CheckCurve(good, PrintedRadius(CurveFamily::kQ1Plus), 0.41).rate,
            kIntegrationTolerance);
  // A costate with one perturbed coefficient.
  const CurveFunction perturbed = [&](double t, double* q, double* p, double* dq, double* dp) {
    good(t, q, p, dq, dp);
    const double u = 0.4 * t + a.phi0;
    p[3] += 1e-3 * std::cos(u);
    if (dp) dp[3] -= 0.4e-3 * std::sin(u);
  };
  const CurveChecks c =
      CheckCurve(perturbed, PrintedRadius(CurveFamily::kQ1Plus), PrintedRate(CurveFamily::kQ1Plus));
  EXPECT_FALSE(c.holds());
  EXPECT_GT(c.constraints, kExactTolerance);
  EXPECT_GT(c.costate, kExactTolerance);
}

}  // namespace
}  // namespace nauplius::abnormal
