#include "nauplius/shooting/solver/extremal.h"

#include <fmt/format.h>

#include "nauplius/core/errors.h"
#include "nauplius/shooting/problem/node_guesses.h"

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

namespace {

Extremal SolveOnce(const ShootingProblem& problem, Nodes guess, const ExtremalOptions& options) {
  Extremal extremal;
  extremal.structure = ArcStructure::SingleInterior(problem.segments);
  extremal.gauges = ChooseGauges(problem.bc);
  extremal.solve = SolveShooting(problem, extremal.structure, guess, options.shooting);
  extremal.nodes = std::move(guess);
  if (extremal.nodes.allFinite()) {
    // Exact symmetries: they move the solution within its family, never off it.
    const auto samples =
        SampleLegAngles(problem, extremal.nodes, options.shooting.flow.integrator.stop);
    if (samples) extremal.box_shift = FitToBox(problem.bc, *samples);
    if (extremal.box_shift.any()) ApplyBoxShift(extremal.box_shift, extremal.nodes);
  }
  extremal.verification = VerifyExtremal(problem, extremal.nodes, options.verification);
  return extremal;
}

// Worth solving again with more segments: the solve reached its target but the tighter
// verification missed (H drift, residual: the segments are too long for the flow's
// amplification), or the re-integration failed. (Measured: a solve that stalls along a
// nearly flat valley does not converge faster with more segments, only slower.)
bool WorthRefining(const Extremal& e) {
  if (e.converged() || e.verification.only_box_unmet() || !e.nodes.allFinite()) return false;
  return e.solve.termination == ShootingTermination::kConverged;
}

// The trajectory of `e` at twice the segments, each new node integrated from the nearest old
// one (not interpolated: the flow amplifies interpolation errors).
Nodes Resampled(const ShootingProblem& coarse, const Nodes& nodes, const ShootingProblem& fine,
                const core::StopToken& stop) {
  std::vector<double> times(coarse.segments + 1);
  std::vector<Eigen::Matrix<double, 10, 1>> states(coarse.segments + 1);
  for (int k = 0; k <= coarse.segments; ++k) {
    times[k] = coarse.node_time(k);
    states[k] = nodes.col(k);
  }
  return NodesFromTrajectory(fine, times, states, true, stop);
}

}  // namespace

Extremal SolveExtremal(const ShootingProblem& problem, Nodes guess,
                       const ExtremalOptions& options) {
  problem.Validate();
  ShootingProblem current = problem;
  Extremal extremal = SolveOnce(current, std::move(guess), options);
  while (options.refine && WorthRefining(extremal) &&
         2 * current.segments <= options.max_segments) {
    ShootingProblem finer = current;
    finer.segments = 2 * current.segments;
    Nodes resampled;
    try {
      resampled = Resampled(current, extremal.nodes, finer, options.shooting.flow.integrator.stop);
    } catch (const core::NumericalError&) {
      break;
    }
    Extremal refined = SolveOnce(finer, std::move(resampled), options);
    refined.solve.iterations += extremal.solve.iterations;
    refined.solve.integrations += extremal.solve.integrations;
    refined.solve.seconds += extremal.solve.seconds;
    refined.solve.message += fmt::format(" (refined from {} segments, where: {})", current.segments,
                                         extremal.verification.unmet.empty()
                                             ? extremal.solve.message
                                             : extremal.verification.unmet.front().message);
    extremal = std::move(refined);
    current = finer;
  }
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
