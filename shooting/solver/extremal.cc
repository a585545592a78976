#include "nauplius/shooting/solver/extremal.h"

namespace nauplius::shooting {

ExtremalOptions ExtremalOptions::ForIntegrator(const hamiltonian::IntegratorOptions& integrator,
                                               bool require_box) {
  ExtremalOptions options;
  options.shooting.flow.integrator = integrator;
  options.verification =
      VerificationOptions::TighterThan(integrator.rtol, integrator.atol, require_box);
  options.verification.stop = integrator.stop;
  return options;
}

void ExtremalOptions::set_stop(const core::StopToken& stop) {
  shooting.flow.integrator.stop = stop;
  verification.stop = stop;
}

void ExtremalOptions::Validate() const { shooting.Validate(); }

Extremal SolveExtremal(const ShootingProblem& problem, Nodes guess,
                       const ExtremalOptions& options) {
  problem.Validate();
  Extremal extremal;
  extremal.structure = ArcStructure::SingleInterior(problem.segments);
  extremal.gauges = ChooseGauges(problem.bc);
  extremal.solve = SolveShooting(problem, extremal.structure, guess, options.shooting);
  extremal.nodes = std::move(guess);
  if (extremal.nodes.allFinite()) {
    // Exact symmetries: they move the solution within its family, never off it.
    bool sampled = false;
    const auto samples = SampleLegAngles(problem, extremal.nodes, 32, &sampled);
    if (sampled) extremal.box_shift = FitToBox(problem.bc, samples);
    if (extremal.box_shift.any()) ApplyBoxShift(extremal.box_shift, extremal.nodes);
  }
  extremal.verification = VerifyExtremal(problem, extremal.nodes, options.verification);
  return extremal;
}

Extremal SolveExtremal(const ShootingProblem& problem, ArcStructure structure, Nodes guess,
                       const ExtremalOptions& options) {
  if (structure.unconstrained()) {
    ShootingProblem single = problem;
    single.segments = structure.total_segments();
    return SolveExtremal(single, std::move(guess), options);
  }
  Extremal extremal;
  extremal.gauges = ChooseGauges(problem.bc, true, structure.pins_ends());
  extremal.solve = SolveShooting(problem, structure, guess, options.shooting);
  extremal.structure = std::move(structure);
  extremal.nodes = std::move(guess);
  extremal.verification =
      VerifyExtremal(problem, extremal.structure, extremal.nodes, options.verification);
  return extremal;
}

Extremal VerifyNodes(const ShootingProblem& problem, const Nodes& nodes,
                     const ExtremalOptions& options) {
  return VerifyNodes(problem, ArcStructure::SingleInterior(problem.segments), nodes, options);
}

Extremal VerifyNodes(const ShootingProblem& problem, const ArcStructure& structure,
                     const Nodes& nodes, const ExtremalOptions& options) {
  Extremal extremal;
  extremal.structure = structure;
  extremal.gauges = ChooseGauges(problem.bc, !structure.unconstrained(), structure.pins_ends());
  extremal.nodes = nodes;
  extremal.verification = VerifyExtremal(problem, structure, nodes, options.verification);
  return extremal;
}

}  // namespace nauplius::shooting
