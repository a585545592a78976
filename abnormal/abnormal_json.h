// The JSON document of `nauplius abnormal verify` (docs/json.md) and its one-line findings,
// built from the measured verdicts (nothing hard-coded), shared by the command line and the
// Python module.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "nauplius/abnormal/abnormal_report.h"

namespace nauplius::abnormal {

// One line per curve family and per covector space, each naming what was measured.
std::vector<std::string> Findings(const AbnormalReport& report);

// {"curves", "general_curves", "reduced_flow", "covector_spaces", "singular_stroke_net_motion",
// "tolerances", "findings"}.
nlohmann::json AbnormalReportJson(const AbnormalReport& report);

// True when every corrected formula holds (the verdict behind the exit status).
bool CorrectedFormulasHold(const AbnormalReport& report);

}  // namespace nauplius::abnormal
