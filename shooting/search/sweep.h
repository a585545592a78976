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
  bool second_order = true;  // verdicts (docs/methods.md §M8) at every grid and path point
};

// A located verdict event's bracket is at most this fraction of its step (chord or value)
// wide: 20 bisections.
inline constexpr double kVerdictEventWidth = 1e-6;

// Where the second-order verdict changes between consecutive points of the branch path (a
// conjugate time reaching T, the margin crossing zero — generically at a fold): an event like
// a fold, narrowed by bisection along the branch (docs/methods.md §M7, "Verdict events").
struct VerdictEvent {
  double from_value = 0.0, to_value = 0.0;  // the points of the path around it
  SecondOrderVerdict before = SecondOrderVerdict::kNotAnalyzed;
  SecondOrderVerdict after = SecondOrderVerdict::kNotAnalyzed;
  bool at_fold = false, at_branch_point = false;  // one lies between the same two points
  // Narrowed along one branch to a bracket kVerdictEventWidth of the step: the extremal at
  // value lo has the verdict `before`, the one at hi another, and their energies join.
  bool located = false;
  double lo = 0.0, hi = 0.0;
  double value = 0.0;   // (lo + hi) / 2
  double energy = 0.0;  // of the extremal at lo
  std::string note;     // why not located (a jump between branches, no converged point, stop)
};

struct SweepOutcome {
  bool started = false;  // a converged start extremal was found
  std::string reason;    // why not, when !started
  Extremal start;
  ContinuationResult result;
  std::vector<SecondOrder> grid_second_order;   // one per result.grid point (if requested)
  std::vector<SecondOrder> point_second_order;  // one per result.points point (if requested)
  std::vector<VerdictEvent> verdict_events;
  bool all_converged() const;
};

// Throws core::InputError for invalid options.
SweepOutcome RunSweep(const ShootingProblem& problem, const SweepRequest& request);

}  // namespace nauplius::shooting
