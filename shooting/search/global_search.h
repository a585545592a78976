// The global search (cold start) for normal extremals, MODEL.md §6, §8: seeded candidate leg
// motions (search_candidates.h) → the coarse direct method (direct_transcription.h) → costate
// fit → multiple shooting and verification (extremal.h) for the most promising distinct
// direct solutions, plus random costate starts for open (non-periodic) legs; the distinct
// converged extremals, modulo the symmetries of §2, sorted by energy. Work runs on a fixed
// number of threads; results do not depend on timing (unless max_seconds cuts the search).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "nauplius/shooting/solver/extremal.h"

namespace nauplius::shooting {

// Defaults, measured on the §8 rows and other BC families (README, "Global search"):
// candidate leg motions, how many distinct direct solutions are shot at most, and the energy
// window (relative to the lowest direct energy) a direct solution must be in to be shot.
inline constexpr int kDefaultStarts = 12;
inline constexpr int kDefaultShootBest = 4;
inline constexpr double kDefaultEnergyWindow = 0.05;
inline constexpr int kMaxStarts = 100000;  // bound on --starts, --shoot-best, --random-starts

struct SearchProgress {
  std::string stage;  // "direct", "shooting"
  int done = 0, total = 0;
  double best_energy = 0.0;  // 0 while none converged
  int converged = 0;
};

struct GlobalSearchOptions {
  int starts = kDefaultStarts;         // candidate leg motions
  int shoot_best = kDefaultShootBest;  // distinct direct solutions passed to shooting
  double energy_window = kDefaultEnergyWindow;
  int random_costate_starts = -1;  // −1: automatic (starts/2 when legs are not periodic)
  unsigned seed = 1;
  double max_seconds = 0.0;  // 0: no limit; a hard deadline for the whole search
  core::StopToken stop;      // the caller's deadline and cancellation (Ctrl-C)
  int threads = 2;
  ExtremalOptions extremal;
  std::function<void(const SearchProgress&)> progress;

  // Throws core::InputError for limits out of range (docs/guarantees.md, "Limits").
  void Validate() const;
};

struct GlobalSearchResult {
  std::vector<Extremal> extremals;    // distinct and converged, lowest energy first
  std::vector<Extremal> outside_box;  // converged except for the leg box (with --box)
  Extremal best_failed;               // the lowest-residual attempt when none converged
  bool any_attempt = false;
  int candidates = 0, direct_converged = 0, shooting_runs = 0, converged_runs = 0;
  double seconds = 0.0, direct_seconds = 0.0;  // total, and of the direct stage
  bool time_limited = false;
};

// Throws core::InputError for an invalid problem or options.
GlobalSearchResult FindExtremals(const ShootingProblem& problem,
                                 const GlobalSearchOptions& options);

// True when two verified extremals of the same problem are the same modulo the continuous and
// discrete symmetries of MODEL.md §2 (equal energy to 1e-6, and equal symmetry-invariant
// features of the path to 1e-3: the range of ψ = θ1 − θ2 modulo 2π and ψ ↦ −ψ, and |net
// rotation|). Mirror images (leg exchange, time reversal) count as the same.
bool SameExtremal(const Extremal& a, const Extremal& b);

}  // namespace nauplius::shooting
