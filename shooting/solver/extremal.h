// One verified normal extremal from a guess (docs/methods.md §M5): multiple shooting
// (multiple_shooting.h), then — for an unconstrained extremal — the member of its symmetry
// family that fits the leg box (symmetries.h, FitToBox), then the independent
// re-verification (verification.h). This is what `shoot`, the global search and the sweeps
// report.
#pragma once

#include "nauplius/shooting/problem/arc_structure.h"
#include "nauplius/shooting/problem/shooting_problem.h"
#include "nauplius/shooting/problem/symmetries.h"
#include "nauplius/shooting/solver/multiple_shooting.h"
#include "nauplius/shooting/solver/verification.h"

namespace nauplius::shooting {

// Adaptive refinement (docs/methods.md §M5): an unconstrained solve that reached its residual
// target but whose re-verification missed (H drift, residual: segments too long for the
// flow's amplification) is solved again from its own trajectory with twice the segments, up
// to max_segments. The tolerances themselves never change.
inline constexpr int kDefaultMaxSegments = 160;

struct ExtremalOptions {
  ShootingOptions shooting;
  VerificationOptions verification;  // verification.require_box: impose the leg box
  bool refine = true;
  int max_segments = kDefaultMaxSegments;

  // Solve at `integrator`'s tolerances, verify 100× tighter (VerificationOptions::TighterThan),
  // with or without the box. The one place where that rule lives.
  static ExtremalOptions ForIntegrator(const hamiltonian::IntegratorOptions& integrator,
                                       bool require_box);
  // The run's deadline and cancellation for the solve and the verification.
  void set_stop(const core::StopToken& stop);
  // Throws core::InputError for invalid options.
  void Validate() const;
};

struct Extremal {
  Nodes nodes;
  ArcStructure structure = ArcStructure::SingleInterior(kDefaultSegments);
  ShootingSummary solve;
  Verification verification;
  BoxShift box_shift;
  Gauges gauges;
  bool converged() const { return verification.converged; }
  double energy() const { return verification.energy; }
};

// guess: 10 × (K+1) nodes for problem.segments = K. Throws core::InputError for bad sizes.
Extremal SolveExtremal(const ShootingProblem& problem, Nodes guess,
                       const ExtremalOptions& options = {});
// A multi-arc extremal of the box-constrained problem (docs/box.md): guess nodes for
// structure.total_segments() segments, the structure's junction times as their guess.
Extremal SolveExtremal(const ShootingProblem& problem, ArcStructure structure, Nodes guess,
                       const ExtremalOptions& options);

// Verification of given nodes without solving (e.g. a result read back from JSON).
Extremal VerifyNodes(const ShootingProblem& problem, const Nodes& nodes,
                     const ExtremalOptions& options = {});
Extremal VerifyNodes(const ShootingProblem& problem, const ArcStructure& structure,
                     const Nodes& nodes, const ExtremalOptions& options);

}  // namespace nauplius::shooting
