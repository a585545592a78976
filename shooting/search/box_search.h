// The box stage of the global search (docs/box.md B9, B10): when the unconstrained extremals
// leave the leg box, the lowest verified multi-arc extremal inside it, by three routes —
//   multistart: interior-point direct solutions from the starts of box_starts.h, solved in
//     parallel batches until the last `patience` starts brought no lower one; the distinct
//     solutions within the energy window refined and their arc structures shot (B9);
//   neighbouring structures: from each verified extremal, the structures next to its own
//     (box_structure.h, NeighbouringStructures), shot from the same direct path;
//   box homotopy: the lowest unconstrained extremal in a box enlarged until it fits, the box
//     shrunk to the real one by direct solves, each from the last, then shot as in B9.
// Every extremal returned is verified with the box (η ≥ 0, endpoint multipliers ≥ 0).
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "nauplius/core/stop_token.h"
#include "nauplius/shooting/search/box_starts.h"
#include "nauplius/shooting/search/box_structure.h"
#include "nauplius/shooting/solver/extremal.h"

namespace nauplius::shooting {

// The box search's tuning, each value measured on the box search-quality benchmark
// (benchmarks/README.md, "box_quality") unless its comment says otherwise.
struct BoxSearchSettings {
  // N of the starts' direct solves; the distinct lowest are refined to twice that before their
  // structures are shot (measured on one stroke: the basin found lowest at N = 100 is found at
  // N = 50, not at N = 40).
  int screening_intervals = 50;
  int screening_iterations = 500;
  int max_starts = 60;  // starts solved at most
  int patience = 24;    // starts after tier 0 without a lower direct solution before stopping
  // Screening solutions within this of the lowest (relative; the grid's discretization error is
  // ~5 % at N = 50) are refined, at most max_refined of them.
  double refine_window = 0.1;
  int max_refined = 6;
  // A direct solution counts as lower when below the lowest so far by this much (relative).
  double improvement = 1e-3;
  // Direct energies closer than this (relative) are the same solution: Ipopt and this method
  // converge that tightly, and different structures were measured 0.3 % apart.
  double same_direct_energy = 1e-6;
  int max_shot = 6;  // distinct direct solutions whose structures are shot, lowest first
  // A direct solution more than this above the lowest verified extremal cannot lead lower: the
  // direct energies at N = 100 exceed the exact ones by at most ~2.5 % (measured on the
  // corner stroke 231.59 against 226.18).
  double discretization_margin = 0.03;
  int refined_intervals = 400;     // the finest grid a chain is refined to
  int finest_abandon_after = 100;  // shooting iterations of patience on that grid
  // Shooting iterations of each structure once the search has a verified extremal.
  int verified_max_iterations = 40;
  // A converged extremal counts as its chain's limit when at most this far above the
  // Richardson extrapolation from N and 2N intervals.
  double limit_slack = 1e-4;
  // A start heading above max(this, 1 + window) times the lowest direct solution so far is
  // given up (DirectOptions::abandon_above_energy). Off: on seed 1 of the benchmark the rule at
  // 1.25 changed no answer and saved no time (median 2.94 s with it, 2.89 s without), and this
  // interior point passes nearly stationary points well above where it ends.
  double abandon_above_lowest = std::numeric_limits<double>::infinity();
  bool neighbours = true;
  int max_neighbours = 10;  // neighbouring structures tried per extremal
  bool homotopy = true;
  int homotopy_steps = 8;  // box scales from the fitting one down to 1
};

// Which route produced an extremal.
enum class BoxRoute { kMultistart, kNeighbour, kHomotopy };
const char* BoxRouteName(BoxRoute route);  // "multistart", "neighbour structure", "box homotopy"

// What the box stage made of one of the direct solutions it shot: the interior-point energies
// along its refinement chain and every multi-arc structure tried, so that a box stage which
// verified nothing still says how close it came.
struct BoxCandidate {
  std::string label;  // its start ("centre loop 2 laps + ...")
  BoxRoute route = BoxRoute::kMultistart;
  std::vector<int> intervals;             // N of each direct solution of the chain, in order
  std::vector<double> direct_energies;    // their energies
  std::vector<BoxSolveAttempt> attempts;  // every structure shot, in order
  bool converged = false;                 // a multi-arc extremal was verified from it
  double energy = 0.0;                    // that extremal's energy
};

struct BoxSearchRequest {
  ExtremalOptions extremal;  // with verification.require_box; its stop token is the run's
  double energy_window = 0.05;
  unsigned seed = 1;
  int threads = 2;
  bool auto_segments = true;
  core::StopToken stop;
  UnconstrainedPaths unconstrained;  // for tier 1 of the starts and the box homotopy
  std::function<void(const std::string&)> trace;
  std::function<void(int done, int total)> progress;  // a start solved
};

struct BoxFinding {
  Extremal extremal;  // verified
  BoxRoute route = BoxRoute::kMultistart;
  std::string label;
};

struct BoxSearchResult {
  std::vector<BoxFinding> found;  // in the order found
  std::vector<BoxCandidate> candidates;
  int starts = 0, direct_converged = 0;
  double direct_seconds = 0.0;  // spent in direct solves
};

BoxSearchResult SearchInsideTheBox(const ShootingProblem& problem, const BoxSearchRequest& request,
                                   const BoxSearchSettings& settings = {});

}  // namespace nauplius::shooting
