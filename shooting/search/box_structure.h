// From a direct solution with the leg box to a multi-arc extremal (docs/box.md, eq. B9): the
// angles resting on a face over consecutive direct nodes become boundary arcs, faces touched
// at an end node end faces, the first and last resting node the junction guesses; the costate
// is fitted arc by arc (EstimateShootingNodes with the structure), then the multi-arc shooting
// makes it exact. When the solve or a sign check fails, the structure is repaired — boundary
// arcs of one direct interval dropped, arcs that shrank to nothing removed, end faces with a
// wrong-signed multiplier released — and solved again; what was done is reported.
#pragma once

#include <string>
#include <vector>

#include "nauplius/shooting/problem/arc_structure.h"
#include "nauplius/shooting/search/direct_transcription.h"
#include "nauplius/shooting/solver/extremal.h"

namespace nauplius::shooting {

// The arc structure a direct solution with the box shows (direct.on_face), with about
// `segments` shooting segments spread over its arcs by length (at least one per arc).
ArcStructure ArcStructureFromDirect(const ShootingProblem& problem, const DirectSolution& direct,
                                    int segments);

struct BoxSolveAttempt {
  std::string structure;  // ArcStructure::Describe() of the attempt
  std::string outcome;    // "converged", or what failed
};

struct BoxExtremal {
  Extremal extremal;                      // the last attempt (converged or not)
  std::vector<BoxSolveAttempt> attempts;  // every structure tried, in order
  bool converged() const { return extremal.converged(); }
};

// Structural repairs SolveBoxExtremal tries at most (docs/box.md B9, step 4).
inline constexpr int kMaxBoxRepairs = 6;

// The multi-arc extremal from a direct solution: structure, costate fit, multi-arc solve and
// verification (options.verification.require_box should be set), with up to `max_repairs`
// repairs as above (0: the structure read off the direct solution only; refining the segments
// of a solve that only missed the verification is not a repair).
BoxExtremal SolveBoxExtremal(const ShootingProblem& problem, const DirectSolution& direct,
                             int segments, const ExtremalOptions& options,
                             int max_repairs = kMaxBoxRepairs);

}  // namespace nauplius::shooting
