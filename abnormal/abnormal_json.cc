#include "nauplius/abnormal/abnormal_json.h"

#include <fmt/format.h>

namespace nauplius::abnormal {

namespace {

nlohmann::json ParamsJson(CurveFamily family, const CurveParameters& p) {
  nlohmann::json j = {{"k", p.k}, {"phi0", p.phi0}, {"x0", p.x0}, {"y0", p.y0}};
  j["c1"] = p.c1;
  j["c2"] = p.c2;
  if (family == CurveFamily::kQ2) j["C"] = p.c;
  return j;
}

}  // namespace

// One-line findings derived from the verdicts (not hard-coded: each names what was measured).
std::vector<std::string> Findings(const AbnormalReport& report) {
  std::vector<std::string> findings;
  for (CurveFamily family : {CurveFamily::kQ2, CurveFamily::kQ1Plus, CurveFamily::kQ1Minus}) {
    int printed = 0, printed_ok = 0, corrected = 0, corrected_ok = 0;
    bool curve_ok = true;
    for (const auto& v : report.curves) {
      if (v.family != family) continue;
      curve_ok &= v.checks.horizontality <= kExactTolerance &&
                  v.checks.radius <= kIntegrationTolerance &&
                  v.checks.rate <= kIntegrationTolerance;
      if (v.formula == CostateFormula::kPrinted) {
        ++printed;
        printed_ok += v.checks.holds();
      } else {
        ++corrected;
        corrected_ok += v.checks.holds();
      }
    }
    std::string line = fmt::format(
        "{}: the curve {} (horizontal, printed radius and rate); printed costate holds for {}/{} "
        "parameter sets",
        CurveName(family), curve_ok ? "holds" : "FAILS", printed_ok, printed);
    if (corrected > 0) {
      line += fmt::format("; {} costate holds for {}/{}",
                          family == CurveFamily::kQ2 ? "general" : "corrected", corrected_ok,
                          corrected);
    }
    findings.push_back(line);
  }
  for (const auto& s : report.spaces) {
    findings.push_back(
        fmt::format("{}: abnormal covectors along the curve form a {}-dimensional space; the "
                    "printed formula spans {}, the {} one {}",
                    CurveName(s.family), s.dimension, s.printed_span,
                    s.family == CurveFamily::kQ2 ? "general" : "corrected", s.corrected_span));
  }
  return findings;
}

nlohmann::json AbnormalReportJson(const AbnormalReport& report) {
  nlohmann::json doc;
  // docs/cli.md allows "printed"|"corrected" in `curves`; the general q² covector (the printed p²
  // holds but is a special case) is an extension and goes to its own list.
  doc["curves"] = nlohmann::json::array();
  doc["general_curves"] = nlohmann::json::array();
  for (const auto& v : report.curves) {
    doc[v.formula_name == "general" ? "general_curves" : "curves"].push_back(
        {{"name", CurveName(v.family)},
         {"formula", v.formula_name},
         {"params", ParamsJson(v.family, v.params)},
         {"checks",
          {{"horizontality", v.checks.horizontality},
           {"costate", v.checks.costate},
           {"constraints", v.checks.constraints},
           {"integration", v.checks.integration},
           {"radius", v.checks.radius},
           {"rate", v.checks.rate}}},
         {"fitted", {{"radius", v.checks.fitted_radius}, {"rate", v.checks.fitted_rate}}},
         {"holds", v.checks.holds()}});
  }
  const auto& f = report.reduced_flow;
  doc["reduced_flow"] = {{"constraint_drift", f.constraint_drift},
                         {"hamiltonian_drift", f.hamiltonian_drift},
                         {"annihilator_dimension", f.annihilator_dimension},
                         {"control_norm_range", {f.control_min, f.control_max}},
                         {"a_control_vanishes_identically", f.a_control_vanishes_identically},
                         {"off_annihilator_epsilon", f.off_annihilator_epsilon},
                         {"off_annihilator_growth", f.off_annihilator_growth},
                         {"horizon", 20.0},
                         {"runs", f.runs}};
  doc["covector_spaces"] = nlohmann::json::array();
  for (const auto& s : report.spaces) {
    doc["covector_spaces"].push_back({{"name", CurveName(s.family)},
                                      {"dimension", s.dimension},
                                      {"printed_span", s.printed_span},
                                      {"corrected_span", s.corrected_span}});
  }
  doc["singular_stroke_net_motion"] = report.singular_stroke_net_motion;
  doc["tolerances"] = {{"horizontality", kExactTolerance}, {"costate", kExactTolerance},
                       {"constraints", kExactTolerance},   {"integration", kIntegrationTolerance},
                       {"radius", kIntegrationTolerance},  {"rate", kIntegrationTolerance},
                       {"horizon", kCheckHorizon}};
  doc["findings"] = Findings(report);
  return doc;
}

bool CorrectedFormulasHold(const AbnormalReport& report) {
  bool hold = true;
  for (const auto& v : report.curves) {
    if (v.formula == CostateFormula::kCorrected) hold &= v.checks.holds();
  }
  return hold;
}

}  // namespace nauplius::abnormal
