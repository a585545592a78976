#include "nauplius/shooting/io/shoot_run.h"

#include <fmt/format.h>

#include <algorithm>

#include "nauplius/core/errors.h"
#include "nauplius/shooting/io/guess_file.h"

namespace nauplius::shooting {

ExtremalOptions ShootExtremalOptions(const ShootSettings& settings, bool box) {
  ExtremalOptions extremal = ExtremalOptions::ForIntegrator(settings.integrator, box);
  extremal.set_stop(settings.stop);
  extremal.shooting.max_iterations = settings.max_iterations;
  extremal.shooting.threads = settings.search.threads;
  extremal.verification.threads = settings.search.threads;
  extremal.shooting.progress = settings.lm_progress;
  // K given: exactly K segments, as asked.
  extremal.refine = !settings.segments_given;
  extremal.Validate();
  return extremal;
}

namespace {

// The verdicts of docs/methods.md §M8 and, with require_local_min, the choice of the best.
void AddSecondOrder(const ProblemSpec& spec, const ShootSettings& settings, ShootReport& report) {
  if (!settings.second_order) return;
  SecondOrderOptions options;
  options.stop = settings.stop;
  options.scan_horizon = settings.conjugate_scan_horizon;
  options.threads = settings.search.threads;
  std::vector<const Extremal*> analyzed = report.extremals;
  if (report.best && report.best->converged() &&
      std::find(analyzed.begin(), analyzed.end(), report.best) == analyzed.end()) {
    analyzed.push_back(report.best);
  }
  for (const Extremal* e : analyzed) {
    report.second_order.emplace(e, AnalyzeSecondOrder(spec.problem, *e, options));
  }
  if (!settings.require_local_min || report.status != ShootStatus::kConverged) return;
  for (const Extremal* e : report.extremals) {
    if (report.SecondOrderOf(e)->verdict != SecondOrderVerdict::kLocalMin) continue;
    if (e != report.best) {
      report.reason +=
          fmt::format("; best: the lowest certified local minimum (E = {:.10g})", e->energy());
      report.best = e;
    }
    return;
  }
  report.status = ShootStatus::kNoLocalMin;
  report.reason = fmt::format(
      "none of the {} verified extremals is certified a local minimum "
      "(lowest: {})",
      report.extremals.size(), report.SecondOrderOf(report.extremals.front())->reason);
}

}  // namespace

std::unique_ptr<ShootRun> RunShoot(const ProblemSpec& spec, const ShootSettings& settings,
                                   const std::optional<std::string>& guess_text,
                                   const std::string& guess_name) {
  const ExtremalOptions extremal = ShootExtremalOptions(settings, spec.box);
  GlobalSearchOptions search = settings.search;
  search.extremal = extremal;
  search.extremal.shooting.progress = nullptr;
  search.stop = settings.stop;
  search.max_seconds = 0.0;  // the deadline is in the stop token, for the whole run
  search.auto_segments = !settings.segments_given;
  search.Validate();
  auto run = std::make_unique<ShootRun>();
  if (guess_text) {
    Guess guess;
    try {
      guess = ParseGuess(
          *guess_text, guess_name, spec.problem,
          settings.segments_given ? GuessGrid::kProblemSegments : GuessGrid::kSavedWhenEqual);
    } catch (const core::NumericalError& e) {
      run->report.status = ShootStatus::kNotConverged;
      run->report.reason = e.what();
      return run;
    }
    run->local = SolveExtremal(spec.problem, guess.structure, guess.nodes, extremal);
    run->report = LocalSolveReport(*run->local);
    AddSecondOrder(spec, settings, run->report);
    return run;
  }
  run->found = FindExtremals(spec.problem, search);
  run->report = SearchReport(*run->found, settings.search.seed);
  AddSecondOrder(spec, settings, run->report);
  return run;
}

}  // namespace nauplius::shooting
