// One `shoot` run as every front end performs it (docs/cli.md "shoot"): a local solve from a
// guess, or the global search, with the solve/verify tolerance rule of
// ExtremalOptions::ForIntegrator, one stop token for the whole run, and the report (status,
// reason, best and distinct extremals) that ShootJson turns into the documented JSON.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "nauplius/hamiltonian/ode_solver.h"
#include "nauplius/shooting/io/problem_spec.h"
#include "nauplius/shooting/io/result_json.h"
#include "nauplius/shooting/search/global_search.h"

namespace nauplius::shooting {

struct ShootSettings {
  hamiltonian::IntegratorOptions integrator;  // the solve's tolerances (verified 100× tighter)
  GlobalSearchOptions search;   // starts, seed, threads, ...; `extremal` is filled in here
  int max_iterations = 100;     // Levenberg–Marquardt iterations per local solve
  bool segments_given = false;  // the user fixed K: no automatic or adaptive segments
  core::StopToken stop;         // deadline and cancellation for the whole run
  std::function<void(int iteration, double residual)> lm_progress;  // local solves only
  // Second-order verdicts (docs/methods.md §M8) on the best and every listed extremal.
  bool second_order = true;
  // Report as best the lowest extremal certified a local minimum (status no_local_min if none).
  bool require_local_min = false;
  double conjugate_scan_horizon = 0.0;  // conjugate times listed up to this (default T)
};

// The result owns what its report points to, so it is neither copied nor moved.
// The report points into `found` or `local`: a run stays where RunShoot made it.
struct ShootRun {
  ShootRun() = default;
  ShootRun(const ShootRun&) = delete;
  ShootRun& operator=(const ShootRun&) = delete;
  ShootRun(ShootRun&&) = delete;
  ShootRun& operator=(ShootRun&&) = delete;
  std::optional<GlobalSearchResult> found;  // the global search (no guess)
  std::optional<Extremal> local;            // the local solve (guess)
  ShootReport report;
};

// The extremal options of a run (throws core::InputError for invalid settings).
ExtremalOptions ShootExtremalOptions(const ShootSettings& settings, bool box);

// Runs the local solve from `guess_text` (the contents of a guess file; `guess_name` names it
// in messages) when given, else the global search. Throws core::InputError for bad input;
// numerical failures are in the report's status.
std::unique_ptr<ShootRun> RunShoot(const ProblemSpec& spec, const ShootSettings& settings,
                                   const std::optional<std::string>& guess_text,
                                   const std::string& guess_name = "--guess");

}  // namespace nauplius::shooting
