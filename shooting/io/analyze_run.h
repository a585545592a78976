// `analyze` as every front end performs it (docs/cli.md "analyze"): a `shoot` JSON read back,
// its extremal re-verified on the problem the file names (its "bc", "T", "box" and nodes), the
// second-order verdict (docs/methods.md §M8) and the Euler-elastica fit of its path, as the
// JSON document of docs/json.md "analyze".
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "nauplius/core/stop_token.h"
#include "nauplius/shooting/solver/extremal.h"

namespace nauplius::shooting {

struct AnalyzeSettings {
  double scan_horizon = 0.0;  // conjugate times listed up to this (default T)
  core::StopToken stop;
};

struct AnalyzeOutcome {
  nlohmann::json document;  // {"bc", "T", "converged", "energy", "residual", "second_order",
                            //  "elastica_fit", "unmet"}
  bool converged = false;   // the extremal re-verified
};

// The extremal of a shoot JSON re-verified on the problem the file names, from its saved nodes
// and arc structure as they are (no solve), at the verification tolerance of a shoot. Throws
// core::InputError for a file that is not a shoot JSON with nodes.
Extremal ReverifyShootJson(const std::string& text, const std::string& where,
                           const core::StopToken& stop);

// text: the contents of a shoot JSON; where: how messages name it. Throws core::InputError for
// a file that is not a shoot JSON with nodes, or bad settings.
AnalyzeOutcome AnalyzeShootJson(const std::string& text, const std::string& where,
                                const AnalyzeSettings& settings);

}  // namespace nauplius::shooting
