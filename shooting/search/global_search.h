// The global search (cold start) for normal extremals, docs/methods.md §M6: candidate leg
// motions in priority order (candidates.h) are solved by the coarse direct method in batches
// (direct_transcription.h), the costates fitted along them; the promising distinct direct
// solutions are shot (extremal.h, with the number of nodes chosen from the energy), and for
// open legs random costate starts as well. The search stops when the last
// kNoImprovementCandidates candidates (after the seed-independent tier 0) brought no lower
// verified extremal, when the candidate budget is spent, or at the deadline. It returns the
// distinct converged extremals (one per energy level), lowest first, and how the best was
// reached. Work runs on a fixed number of threads; results do not depend on timing (unless the
// deadline cuts the search).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "nauplius/core/stop_token.h"
#include "nauplius/shooting/search/box_search.h"
#include "nauplius/shooting/search/box_structure.h"
#include "nauplius/shooting/search/segments_for_energy.h"
#include "nauplius/shooting/solver/extremal.h"

namespace nauplius::shooting {

// Defaults, measured on the benchmark of random targets (benchmarks/README.md,
// "search_quality"): the largest number of candidate leg motions, how many distinct direct
// solutions of one batch are shot at most, and the energy window (relative to the best
// energy so far) a direct solution must be in to be shot.
inline constexpr int kDefaultStarts = 128;
inline constexpr int kDefaultShootBest = 4;
inline constexpr double kDefaultEnergyWindow = 0.05;
inline constexpr int kMaxStarts = 100000;  // bound on --starts, --shoot-best, --random-starts
// The stopping rule: no new lower extremal in this many candidates after tier 0.
inline constexpr int kNoImprovementCandidates = 16;
// Two verified energies closer than this (relative) are the same extremal for the search.
inline constexpr double kSameEnergy = 1e-7;

// One progress model for every front end (the CLI's line, Python's callback): the stage, its
// counts, the best converged energy and the time. `total` is what the stage may do at most
// (the stop rule often ends the search earlier); `done` counts the stage's items over the
// whole search (stages alternate batch by batch); `stage_eta` is the time left if the stage
// went through its total at the search's rate so far (an upper bound, −1 before the first).
struct SearchProgress {
  // "direct", "shooting", "box", "far direct", "target homotopy" (its continuation pieces),
  // "scaled target: <stage>" (the search at the scaled-down far target, whose counts these
  // are; best_energy and converged stay this search's: the smaller target's energies are of
  // another problem).
  std::string stage;
  int done = 0, total = 0;
  double best_energy = 0.0;  // 0 while none converged (of this problem only)
  int converged = 0;
  double elapsed = 0.0;     // seconds since the search began
  double stage_eta = -1.0;  // seconds, see above
};

struct GlobalSearchOptions {
  int starts = kDefaultStarts;         // most candidate leg motions
  int shoot_best = kDefaultShootBest;  // distinct direct solutions shot per batch
  double energy_window = kDefaultEnergyWindow;
  int random_costate_starts = -1;  // −1: automatic (some when legs are not periodic)
  unsigned seed = 1;
  double max_seconds = 0.0;  // 0: no limit; a hard deadline for the whole search
  core::StopToken stop;      // the caller's deadline and cancellation (Ctrl-C)
  int threads = 2;
  // Choose the shooting segments from each start's energy (more for faster extremals, up to
  // kMaxAutoSegments) instead of problem.segments.
  bool auto_segments = true;
  // Solve the direct stage again on a finer grid for the starts that are shot.
  bool refine_direct = true;
  // Near-symmetric starts reach the actual φ offset in steps (slower, for hard cases).
  bool near_symmetric_homotopy = false;
  ExtremalOptions extremal;
  BoxSearchSettings box;  // the box stage's tuning (box_search.h)
  std::function<void(const SearchProgress&)> progress;
  // A line per direct solution and shooting run, for studying the search (may be empty).
  std::function<void(const std::string&)> trace;

  // Throws core::InputError for limits out of range (docs/guarantees.md, "Limits").
  void Validate() const;
};

// The stage of the search a start came from (docs/methods.md §M6).
enum class SearchStage {
  kDirect,          // a candidate leg motion through the direct stage
  kRandomCostate,   // a random initial costate
  kNearSymmetric,   // a start from the nearest time-shift-symmetric problem
  kTargetHomotopy,  // continuation from a scaled target (far targets)
  kFarDirect,       // far targets: an interior-point direct solution on a finer grid
  kBox,             // the box stage (interior-point direct solution and its arc structure)
  kRestState,       // the legs at rest (u = 0, p = 0): it meets every boundary equation
};
const char* SearchStageName(SearchStage stage);  // "direct", "random costate", ...

// Why the search stopped.
enum class SearchStop {
  kBudgetSpent,    // every candidate of the budget was tried
  kNoImprovement,  // the stopping rule: no lower extremal in the last N candidates
  kBoxActive,      // with the box: unconstrained extremals leave it, the box stage decides
  kStopped,        // the deadline or a cancellation
  kRestState,      // the rest state meets the BCs: energy 0, the global minimum (E ≥ 0)
};
const char* SearchStopName(SearchStop stop);  // "budget_spent", "no_improvement", ...

// Where the best extremal came from.
struct SearchOrigin {
  SearchStage stage = SearchStage::kDirect;
  int candidate = -1;  // index in candidate order (direct) or of the random start
  int tier = -1;
  std::string label;
  std::optional<BoxRoute> box_route;  // the box stage's route (box_search.h)
};

struct GlobalSearchResult {
  std::vector<Extremal> extremals;           // distinct and converged, lowest energy first
  std::vector<Extremal> outside_box;         // converged except for the leg box (with --box)
  Extremal best_failed;                      // the lowest-residual attempt when none converged
  std::vector<BoxCandidate> box_candidates;  // the box stage's, in the order shot
  bool any_attempt = false;
  SearchOrigin best_origin;
  int candidates = 0, direct_converged = 0, shooting_runs = 0, converged_runs = 0;
  SearchStop stop = SearchStop::kBudgetSpent;
  std::string stop_message;  // the stop in words ("no lower extremal in the last 24 candidates")
  // Total, and of the direct stage: the wall time the search spent waiting for direct solves
  // (a batch begun early on idle cores counts from when the search needed it).
  double seconds = 0.0, direct_seconds = 0.0;
  bool time_limited = false;
};

// Throws core::InputError for an invalid problem or options.
GlobalSearchResult FindExtremals(const ShootingProblem& problem,
                                 const GlobalSearchOptions& options);

// True when two verified extremals of the same problem count as one: energies equal to
// kSameEnergy (relative). Symmetric images (body-label and 2π shifts, rotations, time shifts,
// mirror images) have the same energy; so do the members of a degenerate family (a leg
// angle the problem leaves undetermined), which are listed once.
bool SameExtremal(const Extremal& a, const Extremal& b);

}  // namespace nauplius::shooting
