#include "nauplius/abnormal/abnormal_report.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <random>

#include "nauplius/abnormal/reduced_flow_run.h"
#include "nauplius/core/growth_vector.h"
#include "nauplius/hamiltonian/abnormal_flow.h"

namespace nauplius::abnormal {

namespace {

// Parameter sets: c1 alone, c2 alone, both nonzero with both signs; k ≠ 0; φ0, x0, y0 ≠ 0.
std::vector<CurveParameters> ParameterSets() {
  CurveParameters a, b, c;
  a.c1 = 1.0, a.c2 = 0.0, a.c = 0.0;
  b.k = 0, b.phi0 = 0.7, b.x0 = 0.3, b.y0 = -0.2, b.c1 = 0.0, b.c2 = 1.0, b.c = 3.0;
  c.k = 1, c.phi0 = -1.1, c.x0 = -0.5, c.y0 = 0.4, c.c1 = 0.8, c.c2 = -1.3, c.c = 6.0;
  return {a, b, c};
}

std::string NameOf(CurveFamily family, CostateFormula formula) {
  if (family == CurveFamily::kQ2 && formula == CostateFormula::kCorrected) return "general";
  return FormulaName(formula);
}

ReducedFlowVerdict RunReducedFlow() {
  ReducedFlowVerdict verdict;
  const core::SwimmerModel model{2};
  hamiltonian::IntegratorOptions options;
  options.rtol = 1e-12;
  options.atol = 1e-14;
  hamiltonian::ReducedAbnormalFlow flow(model, options);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(0.3, 2.8), mix(-1.0, 1.0);
  verdict.control_min = std::numeric_limits<double>::infinity();
  for (int run = 0; run < 3; ++run) {
    Eigen::VectorXd q(5);
    q << 0.0, 0.0, angle(rng), angle(rng), angle(rng) + 3.14159;
    const Eigen::Matrix<double, 3, 5> constraints = AbnormalConstraintRows(q);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(constraints, Eigen::ComputeFullV);
    const Eigen::VectorXd sigma = svd.singularValues();
    const int rank = core::NumericalRank(sigma);
    verdict.annihilator_dimension = 5 - rank;
    Eigen::VectorXd p = Eigen::VectorXd::Zero(5);
    for (int j = rank; j < 5; ++j) p += mix(rng) * svd.matrixV().col(j);
    p.normalize();
    const Eigen::VectorXd off = svd.matrixV().col(0);  // a direction off the annihilator
    for (double epsilon : {0.0, verdict.off_annihilator_epsilon}) {
      double z[10];
      for (int i = 0; i < 5; ++i) z[i] = q[i], z[5 + i] = p[i] + epsilon * off[i];
      const ReducedFlowRun r = TraceReducedFlow(flow, 20.0, z);
      if (!r.status.ok())
        throw std::runtime_error("reduced abnormal flow failed: " + r.status.message);
      if (epsilon == 0.0) {
        verdict.constraint_drift = std::max(verdict.constraint_drift, r.constraint_drift);
        verdict.hamiltonian_drift = std::max(verdict.hamiltonian_drift, r.hamiltonian_drift);
        verdict.control_min = std::min(verdict.control_min, r.control_min);
        verdict.control_max = std::max(verdict.control_max, r.control_max);
        verdict.a_control_vanishes_identically |= r.u1_max < 1e-10 || r.u2_max < 1e-10;
      } else {
        verdict.off_annihilator_growth =
            std::max(verdict.off_annihilator_growth, r.constraint_drift / epsilon);
      }
    }
    ++verdict.runs;
  }
  return verdict;
}

}  // namespace

AbnormalReport VerifyAbnormalClaims() {
  AbnormalReport report;
  const auto sets = ParameterSets();
  for (CurveFamily family : {CurveFamily::kQ2, CurveFamily::kQ1Plus, CurveFamily::kQ1Minus}) {
    bool printed_holds = true;
    for (CostateFormula formula : {CostateFormula::kPrinted, CostateFormula::kCorrected}) {
      // A corrected entry only where the printed formula fails; q² gets its general form.
      if (formula == CostateFormula::kCorrected && printed_holds && family != CurveFamily::kQ2)
        break;
      for (const CurveParameters& params : sets) {
        CurveVerdict v{family, formula, NameOf(family, formula), params, {}};
        v.checks = CheckCurve(ClosedForm(family, formula, params), PrintedRadius(family),
                              PrintedRate(family));
        if (formula == CostateFormula::kPrinted) printed_holds &= v.checks.holds();
        report.curves.push_back(v);
      }
    }
    // Covector space along the curve of the last parameter set, and what each formula spans.
    const CurveParameters& base = sets.back();
    CovectorSpaceVerdict space{family};
    auto members = [&](CostateFormula formula) {
      std::vector<CurveFunction> list;
      for (auto [c1, c2, c] :
           {std::tuple{1.0, 0.0, 0.0}, std::tuple{0.0, 1.0, 0.0}, std::tuple{0.0, 0.0, 6.0}}) {
        CurveParameters m = base;
        m.c1 = c1, m.c2 = c2, m.c = c;
        list.push_back(ClosedForm(family, formula, m));
      }
      return list;
    };
    const CurveFunction curve = ClosedForm(family, CostateFormula::kCorrected, base);
    const CovectorSpace printed = AbnormalCovectorSpace(curve, members(CostateFormula::kPrinted));
    const CovectorSpace corrected =
        AbnormalCovectorSpace(curve, members(CostateFormula::kCorrected));
    space.dimension = printed.dimension;
    space.printed_span = printed.spanned_by_formula;
    space.corrected_span = corrected.spanned_by_formula;
    report.spaces.push_back(space);
  }
  report.reduced_flow = RunReducedFlow();
  report.singular_stroke_net_motion = SingularStrokeNetMotion();
  return report;
}

}  // namespace nauplius::abnormal
