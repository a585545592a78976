// One verified normal extremal from a guess: multiple shooting (multiple_shooting.h), then the
// member of the symmetry family that fits the leg box (shooting_problem.h, FitToBox), then the
// independent re-verification (verification.h). This is what `shoot`, the global search and
// the sweeps report.
#pragma once

#include "nauplius/shooting/solver/multiple_shooting.h"
#include "nauplius/shooting/problem/shooting_problem.h"
#include "nauplius/shooting/solver/verification.h"

namespace nauplius::shooting {

struct ExtremalOptions {
  ShootingOptions shooting;
  VerificationOptions verification;  // verification.require_box: impose the leg box
};

struct Extremal {
  Nodes nodes;
  ShootingSummary solve;
  Verification verification;
  BoxShift box_shift;
  Gauges gauges;
  bool converged() const { return verification.converged; }
  double energy() const { return verification.energy; }
};

// guess: 10 × (K+1) nodes for problem.segments = K. Throws std::invalid_argument for bad sizes.
Extremal SolveExtremal(const ShootingProblem& problem, Nodes guess,
                       const ExtremalOptions& options = {});

// Verification of given nodes without solving (e.g. a result read back from JSON).
Extremal VerifyNodes(const ShootingProblem& problem, const Nodes& nodes,
                     const ExtremalOptions& options = {});

}  // namespace nauplius::shooting
