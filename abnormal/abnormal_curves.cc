#include "nauplius/abnormal/abnormal_curves.h"

namespace nauplius::abnormal {

std::string CurveName(CurveFamily family) {
  switch (family) {
    case CurveFamily::kQ2:
      return "q2";
    case CurveFamily::kQ1Plus:
      return "q1+";
    case CurveFamily::kQ1Minus:
      return "q1-";
  }
  return "?";
}

std::string FormulaName(CostateFormula formula) {
  return formula == CostateFormula::kPrinted ? "printed" : "corrected";
}

double PrintedRadius(CurveFamily family) {
  return family == CurveFamily::kQ2 ? 0.5 : std::sqrt(5.0) / 6.0;
}

double PrintedRate(CurveFamily family) { return family == CurveFamily::kQ2 ? 2.0 / 3.0 : 0.4; }

}  // namespace nauplius::abnormal
