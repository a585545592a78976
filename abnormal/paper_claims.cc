#include "nauplius/abnormal/paper_claims.h"

#include <fmt/format.h>

#include <Eigen/SVD>
#include <cmath>
#include <numbers>
#include <random>

#include "nauplius/abnormal/abnormal_report.h"
#include "nauplius/core/closed_form_fields.h"
#include "nauplius/core/growth_vector.h"
#include "nauplius/core/lie_brackets.h"
#include "nauplius/hamiltonian/prescribed_stroke.h"

namespace nauplius::abnormal {

namespace {

constexpr double kPi = std::numbers::pi;

Eigen::VectorXd State(double phi, double t1, double t2) {
  Eigen::VectorXd q(5);
  q << 0.0, 0.0, phi, t1, t2;
  return q;
}

// Collects claims; every verdict comes from a measurement.
class ClaimList {
 public:
  void Add(std::string section, std::string claim, bool ok, double measured, std::string measure,
           std::string note = "") {
    claims_.push_back({std::move(section), std::move(claim), ok ? "confirmed" : "refuted", measured,
                       std::move(measure), std::move(note)});
  }
  void Add(PaperClaim claim) { claims_.push_back(std::move(claim)); }
  std::vector<PaperClaim> Take() { return std::move(claims_); }

 private:
  std::vector<PaperClaim> claims_;
};

// §2: the closed forms of the control fields against M⁻¹K.
void FieldClaims(std::mt19937& rng, ClaimList& claims) {
  const core::SwimmerModel model{2};
  std::uniform_real_distribution<double> angle(-kPi, 3 * kPi);
  double worst = 0.0;
  for (int i = 0; i < 1000; ++i) {
    // Sequenced draws (arguments of one call are evaluated in a compiler-dependent order;
    // gcc's, right to left, is kept).
    const double theta2 = angle(rng), theta1 = angle(rng), phi = angle(rng);
    const Eigen::VectorXd q = State(phi, theta1, theta2);
    worst = std::max(
        worst,
        (core::ControlFields(model, q) - core::ClosedFormTwoLegFields(q)).cwiseAbs().maxCoeff());
  }
  claims.Add("2", "two-leg closed forms of F1, F2 equal M^-1 K", worst <= 1e-13, worst,
             "max abs difference at 1000 random states (tolerance 1e-13)");
  worst = 0.0;
  for (int i = 0; i < 200; ++i) {
    Eigen::VectorXd q(4);
    q << 0.0, 0.0, angle(rng), angle(rng);
    worst = std::max(worst, (core::ControlFields(core::SwimmerModel{1}, q).col(0).head<3>() -
                             core::ClosedFormOneLegVelocity(q[2], q[3]))
                                .cwiseAbs()
                                .maxCoeff());
  }
  claims.Add("2", "one leg: M^-1 K = (4/9 sin a, -4/9 cos a, -1/9)", worst <= 1e-13, worst,
             "max abs difference at 200 random states (tolerance 1e-13)");
}

// §4: the determinant, growth vectors and the identities on S1, S2.
void BracketClaims(std::mt19937& rng, ClaimList& claims) {
  const core::SwimmerModel model{2};
  std::uniform_real_distribution<double> angle(-kPi, 3 * kPi);
  std::vector<double> kappa;
  for (int i = 1; i < 60; ++i) {
    const double psi = -2 * kPi + 4 * kPi * i / 60.0 + 0.01;
    const double factor = core::PaperDeterminantFactor(psi);
    if (std::abs(factor) < 1e-3) continue;
    const double t1 = angle(rng);
    kappa.push_back(core::FrameDeterminant(model, State(angle(rng), t1, t1 - psi)) / factor *
                    std::pow(std::cos(psi) - 3.0, 3));
  }
  double spread = 0.0;
  for (double k : kappa) spread = std::max(spread, std::abs(k / (-1.0 / 648.0) - 1.0));
  claims.Add("4", "det[F1..F5] = g * sin^4(psi/2)(25 cos 2psi + 120 cos psi + 79), g nonzero",
             spread <= 1e-9, spread,
             "max relative deviation from g = -1/(648 (cos psi - 3)^3) over 50+ values of psi",
             "the omitted nonzero factor is -1/(648 (cos psi - 3)^3)");

  // §4: growth vectors and identities.
  const double s1 = 2.0 * std::atan(2.0);
  int regular = 0, on_s1 = 0, on_s2 = 0;
  double s1_identity = 0.0, s2_identity = 0.0, s1_independence = 1e300, s2_independence = 1e300;
  for (int i = 0; i < 50; ++i) {
    const double phi = angle(rng), t1 = angle(rng);
    regular += core::SmallGrowthVector(model, State(phi, t1, angle(rng))).dims ==
               std::vector<int>{2, 3, 5};
    const Eigen::VectorXd q1 = State(phi, t1, t1 - (i % 2 ? s1 : -s1));
    on_s1 += core::SmallGrowthVector(model, q1).dims == std::vector<int>{2, 3, 4, 5};
    const auto f1 = core::PaperFields(model, q1);
    s1_identity = std::max(s1_identity, (f1.col(3) + f1.col(4)).cwiseAbs().maxCoeff());
    Eigen::MatrixXd frame1(5, 5);
    frame1 << f1.col(0), f1.col(1), f1.col(2), f1.col(3), f1.col(5);
    s1_independence = std::min(
        s1_independence, Eigen::JacobiSVD<Eigen::MatrixXd>(frame1).singularValues().minCoeff());
    const Eigen::VectorXd q2 = State(phi, t1, t1 + 2 * kPi * (i % 3));
    on_s2 += core::SmallGrowthVector(model, q2).dims == std::vector<int>{2, 2, 3, 4, 5};
    const auto f2 = core::PaperFields(model, q2);
    s2_identity =
        std::max({s2_identity, f2.col(2).cwiseAbs().maxCoeff(), f2.col(6).cwiseAbs().maxCoeff(),
                  f2.col(7).cwiseAbs().maxCoeff(), (f2.col(3) + f2.col(4)).cwiseAbs().maxCoeff(),
                  (f2.col(5) + f2.col(8)).cwiseAbs().maxCoeff()});
    Eigen::MatrixXd frame2(5, 5);
    frame2 << f2.col(0), f2.col(1), f2.col(3), f2.col(5), f2.col(9);
    s2_independence = std::min(
        s2_independence, Eigen::JacobiSVD<Eigen::MatrixXd>(frame2).singularValues().minCoeff());
  }
  claims.Add("4", "growth vector (2,3,5) at regular points", regular == 50, regular,
             "random points out of 50");
  claims.Add("4", "growth vector (2,3,4,5) on S1 (psi = 2 pi k +- 2 arctan 2)", on_s1 == 50, on_s1,
             "points out of 50");
  claims.Add("4", "growth vector (2,2,3,4,5) on S2 (psi = 2 pi k)", on_s2 == 50, on_s2,
             "points out of 50");
  claims.Add("4", "on S1: F4 = -F5", s1_identity <= 1e-13, s1_identity, "max |F4 + F5|");
  claims.Add("4", "on S1: F1, F2, F3, F4, F6 independent", s1_independence > 1e-3, s1_independence,
             "smallest singular value");
  claims.Add("4", "on S2: F3 = F7 = F8 = 0, F4 = -F5, F6 = -F9", s2_identity <= 1e-13, s2_identity,
             "max violation");
  claims.Add("4", "on S2: F1, F2, F4, F6, F10 independent", s2_independence > 1e-3, s2_independence,
             "smallest singular value");
}

// §5: the abnormal curves, printed and corrected costates.
void AbnormalClaims(ClaimList& claims) {
  const AbnormalReport report = VerifyAbnormalClaims();
  auto worst_of = [&](CurveFamily family, CostateFormula formula, bool curve_only) {
    double w = 0.0;
    bool ok = true;
    for (const auto& v : report.curves) {
      if (v.family != family || v.formula != formula) continue;
      const auto& c = v.checks;
      if (curve_only) {
        w = std::max({w, c.horizontality, c.radius, c.rate});
        ok &= c.horizontality <= kExactTolerance && c.radius <= kIntegrationTolerance &&
              c.rate <= kIntegrationTolerance;
      } else {
        w = std::max({w, c.costate, c.constraints, c.integration});
        ok &= c.holds();
      }
    }
    return std::pair{ok, w};
  };
  using F = CurveFamily;
  using C = CostateFormula;
  auto [q2_ok, q2_err] = worst_of(F::kQ2, C::kPrinted, true);
  claims.Add("5", "q2(t) on S2 is an integral curve of F1+F2, circle radius 1/2, rate 2/3", q2_ok,
             q2_err, "max check error");
  auto [p2_ok, p2_err] = worst_of(F::kQ2, C::kPrinted, false);
  claims.Add(
      "5", "p2 = (0, 0, 6, 1, 1) is an abnormal covector along q2", p2_ok, p2_err,
      "max check error",
      fmt::format("but the abnormal covectors along q2 form a {}-dimensional space; the general "
                  "form is in abnormal/abnormal_curves.h",
                  report.spaces[0].dimension));
  for (F family : {F::kQ1Plus, F::kQ1Minus}) {
    auto [ok, err] = worst_of(family, C::kPrinted, true);
    claims.Add(
        "5",
        CurveName(family) + "(t) on S1 is an integral curve of F1+F2, radius sqrt5/6, rate 2/5", ok,
        err, "max check error");
    auto [pok, perr] = worst_of(family, C::kPrinted, false);
    auto [cok, cerr] = worst_of(family, C::kCorrected, false);
    PaperClaim claim{
        "5",
        "printed p1 (section 5.1) is an abnormal covector along " + CurveName(family),
        pok ? "confirmed" : (cok ? "corrected" : "refuted"),
        perr,
        "max check error",
        family == F::kQ1Plus
            ? "holds only for c2 = 0: in p_theta2 the coefficient -102 c2 must read -10 c2"
            : "wrong on this branch: the corrected formula carries the sign sigma = -1 "
              "(abnormal/abnormal_curves.h)"};
    if (cok)
      claim.note +=
          fmt::format("; the corrected formula passes every check (max error {:.1e})", cerr);
    claims.Add(claim);
  }
  claims.Add("5", "abnormal strokes inside S give no net rotation or displacement",
             report.singular_stroke_net_motion <= 1e-9, report.singular_stroke_net_motion,
             "max |net motion|");
}

// §7: the triangle stroke.
void TriangleClaims(ClaimList& claims) {
  const core::SwimmerModel model{2};
  hamiltonian::IntegratorOptions tight;
  tight.rtol = 1e-13;
  tight.atol = 1e-16;
  const auto triangle = hamiltonian::SimulateStroke(model, hamiltonian::TriangleStroke(),
                                                    Eigen::Vector3d::Zero(), tight);
  claims.Add("7", "triangle stroke: net rotation -pi/6",
             std::abs(triangle.net_rotation + kPi / 6) <= 1e-10,
             std::abs(triangle.net_rotation + kPi / 6), "abs error");
  claims.Add("7", "triangle stroke: energy 6 pi", std::abs(triangle.energy - 6 * kPi) <= 1e-12,
             std::abs(triangle.energy - 6 * kPi), "abs error");
  const Eigen::Vector2d printed(0.0071, 0.0019);
  const double gap = (triangle.net_displacement - printed).cwiseAbs().maxCoeff();
  claims.Add("7", "triangle stroke: final position (0.0071, 0.0019)", gap <= 5e-5, gap,
             "max abs difference to the printed digits (rounding allows 5e-5)",
             fmt::format("computed ({:.10f}, {:.10f})", triangle.net_displacement[0],
                         triangle.net_displacement[1]));
}

}  // namespace

std::vector<PaperClaim> MeasurePaperClaims() {
  ClaimList claims;
  std::mt19937 rng(2026);
  FieldClaims(rng, claims);
  BracketClaims(rng, claims);
  AbnormalClaims(claims);
  TriangleClaims(claims);
  return claims.Take();
}

}  // namespace nauplius::abnormal
