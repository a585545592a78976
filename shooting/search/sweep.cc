#include "nauplius/shooting/search/sweep.h"

#include <fmt/format.h>

#include "nauplius/core/errors.h"

namespace nauplius::shooting {

bool SweepOutcome::all_converged() const {
  if (!started || result.points.empty()) return false;
  for (const auto& p : result.points) {
    if (!p.extremal.converged()) return false;
  }
  for (const auto& p : result.grid) {
    if (!p.extremal.converged()) return false;
  }
  return true;
}

SweepOutcome RunSweep(const ShootingProblem& problem, const SweepRequest& request) {
  request.continuation.Validate();
  ShootingProblem at_start = problem;
  at_start.bc.SetValue(request.equation, request.continuation.from);
  ContinuationOptions c = request.continuation;
  c.verification.require_box = request.box;
  GlobalSearchOptions search = request.search;
  search.extremal.verification = c.verification;
  search.extremal.set_stop(c.flow.integrator.stop);
  auto global = [search](const ShootingProblem& at) -> std::optional<Extremal> {
    GlobalSearchResult found = FindExtremals(at, search);
    if (found.extremals.empty()) return std::nullopt;
    return found.extremals.front();
  };
  if (c.probe_every > 0) c.probe = global;

  SweepOutcome outcome;
  if (request.start) {
    ExtremalOptions local;
    local.shooting.flow = c.flow;
    local.shooting.threads = c.threads;
    local.verification = c.verification;
    outcome.start = request.start_structure
                        ? SolveExtremal(at_start, *request.start_structure, *request.start, local)
                        : SolveExtremal(at_start, *request.start, local);
  } else if (std::optional<Extremal> found = global(at_start)) {
    outcome.start = std::move(*found);
  }
  if (!outcome.start.converged()) {
    outcome.reason = fmt::format("no converged start extremal at {} = {:g}",
                                 problem.bc.equations()[request.equation].lhs(), c.from);
    return outcome;
  }
  outcome.started = true;
  outcome.result = Continue(at_start, request.equation, outcome.start, c);
  return outcome;
}

}  // namespace nauplius::shooting
