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

// A structure next to a verified multi-arc extremal's (docs/box.md B10): one boundary arc
// dropped, one end face released, two boundary arcs on one face joined across a short interior
// arc, a boundary arc added where a leg on an interior arc comes within kNearFace of a face
// without resting on it, or an end face added where a free end value does. The extremal's
// junction times are kept; about `segments` shooting segments are spread over the arcs.
inline constexpr double kNearFace = 0.05;  // radians
struct NeighbourStructure {
  std::string change;  // "dropped boundary arc 3 (theta1=pi)", ...
  ArcStructure structure;
};
std::vector<NeighbourStructure> NeighbouringStructures(const ShootingProblem& problem,
                                                       const Extremal& extremal, int segments);

}  // namespace nauplius::shooting
