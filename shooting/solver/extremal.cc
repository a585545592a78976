#include "nauplius/shooting/solver/extremal.h"

namespace nauplius::shooting {

Extremal SolveExtremal(const ShootingProblem& problem, Nodes guess,
                       const ExtremalOptions& options) {
  Extremal extremal;
  extremal.gauges = ChooseGauges(problem.bc);
  extremal.solve = SolveShooting(problem, guess, options.shooting);
  extremal.nodes = std::move(guess);
  if (extremal.nodes.allFinite()) {
    // Exact symmetries: they move the solution within its family, never off it.
    extremal.box_shift = FitToBox(problem.bc, SampleLegAngles(problem, extremal.nodes));
    if (extremal.box_shift.any()) ApplyBoxShift(extremal.box_shift, extremal.nodes);
  }
  extremal.verification = VerifyExtremal(problem, extremal.nodes, options.verification);
  return extremal;
}

Extremal VerifyNodes(const ShootingProblem& problem, const Nodes& nodes,
                     const ExtremalOptions& options) {
  Extremal extremal;
  extremal.gauges = ChooseGauges(problem.bc);
  extremal.nodes = nodes;
  extremal.verification = VerifyExtremal(problem, nodes, options.verification);
  return extremal;
}

}  // namespace nauplius::shooting
