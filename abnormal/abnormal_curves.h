// The explicit abnormal curves of docs/model.md §5 and §5.1: integral curves of F1 + F2
// (u1 = u2 = 1) inside the singular sets, q²(t) on S2 and q¹(t) on S1 (both signs of
// ±2 arctan 2), with the paper's printed costates p², p¹ and the costates this program
// derived where the printed ones fail or are not general:
//   q¹, branch σ = ±1 (θ2 = t + σ·2 arctan 2 − 2πk), u = 2t/5 + φ0:
//     p_φ  = (1/6) [(−2σc1 + c2) cos u − (c1 + 2σc2) sin u]
//     p_θ1 = (1/36)[(−2σc1 + 11c2) cos u − (11c1 + 2σc2) sin u]
//     p_θ2 = (1/36)[(−10σc1 − 5c2) cos u + (5c1 − 10σc2) sin u]
//   (the paper prints σ = +1 only, with −102c2 in p_θ2 where −10c2 is right);
//   q², α = 2t/3 + φ0, any (c1, c2, C):
//     p = (c1, c2, C − (c1 sin α − c2 cos α)/2, C/6 − (c1 sin α − c2 cos α)/4, same),
//   of which the printed p² = (0, 0, 6, 1, 1) is the case c1 = c2 = 0, C = 6.
// Both were obtained as the annihilator of F1, F2, F3 along the curve (transported by the
// costate equation because ⟨p, F4 + F5⟩ = 0 on S) and are verified like the printed ones.
#pragma once

#include <cmath>
#include <numbers>
#include <string>

namespace nauplius::abnormal {

enum class CurveFamily { kQ2, kQ1Plus, kQ1Minus };
enum class CostateFormula { kPrinted, kCorrected };

std::string CurveName(CurveFamily family);        // "q2", "q1+", "q1-"
std::string FormulaName(CostateFormula formula);  // "printed", "corrected"

struct CurveParameters {
  int k = 0;
  double phi0 = 0.0, x0 = 0.0, y0 = 0.0;
  double c1 = 0.0, c2 = 0.0;  // p_x, p_y (q¹ and the general q² costate)
  double c = 6.0;             // C of the general q² costate (6 gives the printed p²)
};

// The xy circle as printed: radius and angular rate (q²: 1/2, 2/3; q¹: √5/6, 2/5).
double PrintedRadius(CurveFamily family);
double PrintedRate(CurveFamily family);

// q(t) and p(t) of the closed forms; S is double or a dual number (for exact d/dt).
// q, p: 5 values each.
template <typename S>
void EvaluateCurve(CurveFamily family, CostateFormula formula, const CurveParameters& a, const S& t,
                   S* q, S* p) {
  using std::cos;
  using std::sin;
  constexpr double kPi = std::numbers::pi;
  if (family == CurveFamily::kQ2) {
    const S alpha = (2.0 / 3.0) * t + a.phi0;
    q[0] = -0.5 * cos(alpha) + (a.x0 + 0.5 * std::cos(a.phi0));
    q[1] = -0.5 * sin(alpha) + (a.y0 + 0.5 * std::sin(a.phi0));
    q[2] = a.phi0 - t / 3.0;
    q[3] = t;
    q[4] = t - 2.0 * kPi * a.k;
    if (formula == CostateFormula::kPrinted) {
      p[0] = S(0.0), p[1] = S(0.0), p[2] = S(6.0), p[3] = S(1.0), p[4] = S(1.0);
    } else {
      const S w = a.c1 * sin(alpha) - a.c2 * cos(alpha);
      p[0] = S(a.c1), p[1] = S(a.c2), p[2] = a.c - 0.5 * w;
      p[3] = a.c / 6.0 - 0.25 * w;
      p[4] = p[3];
    }
    return;
  }
  const double sigma = family == CurveFamily::kQ1Plus ? 1.0 : -1.0;
  const double offset = sigma * std::atan(2.0);
  const double radius = std::sqrt(5.0) / 6.0;
  const S s = 0.4 * t + (offset + a.phi0);
  q[0] = -radius * cos(s) + (a.x0 + radius * std::cos(offset + a.phi0));
  q[1] = -radius * sin(s) + (a.y0 + radius * std::sin(offset + a.phi0));
  q[2] = a.phi0 - 0.6 * t;
  q[3] = t;
  q[4] = t + (2.0 * offset - 2.0 * kPi * a.k);
  // The printed p¹ has no σ (it is the σ = +1 formula) and −102c2 in p_θ2.
  const double g = formula == CostateFormula::kPrinted ? 1.0 : sigma;
  const double last = formula == CostateFormula::kPrinted ? -102.0 : -10.0 * sigma;
  const S u = 0.4 * t + a.phi0;
  const double c1 = a.c1, c2 = a.c2;
  p[0] = S(c1);
  p[1] = S(c2);
  p[2] = (1.0 / 6.0) * ((-2 * g * c1 + c2) * cos(u) - (c1 + 2 * g * c2) * sin(u));
  p[3] = (1.0 / 36.0) * ((-2 * g * c1 + 11 * c2) * cos(u) - (11 * c1 + 2 * g * c2) * sin(u));
  p[4] = (1.0 / 36.0) * ((-10 * g * c1 - 5 * c2) * cos(u) + (5 * c1 + last * c2) * sin(u));
}

}  // namespace nauplius::abnormal
