// A sweep as users ask for it (docs/methods.md §M7): the start extremal at `from` (a given
// guess solved again, or the global search), then the continuation with probes — global
// searches at grid values and at folds and branch points, jumping to lower extremals — so
// that the sweep follows the lowest branch it can find. `nauplius sweep` and
// `nauplius.sweep()` are this function.
#pragma once

#include <optional>
#include <string>

#include "nauplius/shooting/analysis/second_order.h"
#include "nauplius/shooting/continuation/continuation.h"
#include "nauplius/shooting/search/global_search.h"

namespace nauplius::shooting {

struct SweepRequest {
  int equation = 0;  // index of the swept BC equation (BoundaryConditions::FindEquation)
  ContinuationOptions continuation;
  GlobalSearchOptions search;  // for the start and the probes (seed, threads, budget)
  std::optional<Nodes> start;  // a guess at `from` instead of the global search
  std::optional<ArcStructure> start_structure;
  bool box = false;          // impose the leg box on every point
  bool second_order = true;  // verdicts (docs/methods.md §M8) at every grid point
};

// Where the second-order verdict changes between consecutive grid points (a conjugate time
// reaching T, the margin crossing zero): an event like a fold.
struct VerdictEvent {
  double from_value = 0.0, to_value = 0.0;
  SecondOrderVerdict before = SecondOrderVerdict::kNotAnalyzed;
  SecondOrderVerdict after = SecondOrderVerdict::kNotAnalyzed;
};

struct SweepOutcome {
  bool started = false;  // a converged start extremal was found
  std::string reason;    // why not, when !started
  Extremal start;
  ContinuationResult result;
  std::vector<SecondOrder> grid_second_order;  // one per result.grid point (if requested)
  std::vector<VerdictEvent> verdict_events;
  bool all_converged() const;
};

// Throws core::InputError for invalid options.
SweepOutcome RunSweep(const ShootingProblem& problem, const SweepRequest& request);

}  // namespace nauplius::shooting
