// The leg box as a state constraint (docs/box.md): the multi-arc shooting system's Jacobian
// (nodes and junction times) against finite differences; the rotation row of docs/model.md §8
// with the box from a cold start against independent values — the interior-point direct
// transcription on two grids (upper bounds converging down to it) and a re-simulation of the
// extremal's leg angles by the prescribed-stroke integrator (hamiltonian/prescribed_stroke.h);
// interior-point refinements that leave their solution are abandoned early.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "nauplius/core/swimmer_model.h"
#include "nauplius/hamiltonian/prescribed_stroke.h"
#include "nauplius/shooting/search/box_structure.h"
#include "nauplius/shooting/search/canonical_frame.h"
#include "nauplius/shooting/search/direct_transcription.h"
#include "nauplius/shooting/search/global_search.h"
#include "nauplius/shooting/search/sweep.h"
#include "nauplius/shooting/solver/shooting_system.h"

namespace nauplius::shooting {
namespace {

constexpr double kPi = std::numbers::pi;
const char* const kRotation = "phi(0)=0, phi(T)=pi";

Eigen::MatrixXd Loop(int intervals, double laps, double radius = 0.5) {
  Eigen::MatrixXd theta(2, intervals + 1);
  for (int k = 0; k <= intervals; ++k) {
    const double s = 2 * kPi * laps * k / intervals;
    theta(0, k) = kPi / 2 + radius * std::cos(s);
    theta(1, k) = 3 * kPi / 2 + radius * std::sin(s);
  }
  return theta;
}

// The box stage's interior-point transcription on `intervals`, with a generous iteration limit.
DirectOptions InteriorPointOptions(int intervals) {
  DirectOptions options;
  options.method = DirectMethod::kIpopt;
  options.box = true;
  options.intervals = intervals;
  options.max_iterations = 1000;
  return options;
}

DirectSolution InteriorPoint(const ShootingProblem& problem, int intervals, double laps) {
  return SolveDirect(problem, Loop(intervals, laps), Eigen::Vector3d::Zero(),
                     InteriorPointOptions(intervals));
}

// The lowest converged solution from the box stage's four loop starts (±1, ±2 laps).
DirectSolution LowestOfLoopStarts(const ShootingProblem& problem, int intervals) {
  DirectSolution best;
  for (double laps : {1.0, -1.0, 2.0, -2.0}) {
    DirectSolution d = InteriorPoint(problem, intervals, laps);
    if (d.converged && (!best.converged || d.energy < best.energy)) best = std::move(d);
  }
  return best;
}

DirectSolution Refined(const ShootingProblem& problem, const DirectSolution& coarse) {
  DirectOptions options;
  options.method = DirectMethod::kIpopt;
  options.box = true;
  options.max_iterations = 1000;
  return RefineDirect(problem, coarse, options);
}

TEST(BoxStructureTest, InteriorPointSolutionDoesNotDependOnTheThreadCount) {
  // The intervals' step derivatives are evaluated in parallel chunks (DirectOptions::threads):
  // the iterates, hence the solution, must be those of one thread to the last bit.
  const ShootingProblem problem{BoundaryConditions::Parse(kRotation)};
  DirectOptions options = InteriorPointOptions(100);
  options.threads = 1;
  const DirectSolution one = SolveDirect(problem, Loop(100, 2), Eigen::Vector3d::Zero(), options);
  options.threads = 3;
  const DirectSolution three = SolveDirect(problem, Loop(100, 2), Eigen::Vector3d::Zero(), options);
  ASSERT_TRUE(one.converged) << DirectTerminationName(one.termination);
  EXPECT_EQ(one.iterations, three.iterations);
  EXPECT_EQ(one.energy, three.energy);
  EXPECT_TRUE(one.q == three.q);
  EXPECT_TRUE(one.bound_multipliers == three.bound_multipliers);
}

TEST(BoxStructureTest, InteriorPointRefinementsConvergeOrAreAbandonedEarly) {
  // RefineDirect gives up on a refinement whose violation grows 100-fold from its feasible
  // start (DirectOptions::abandon_violation_growth). Measured without it: the refinement of the
  // 2-lap far direct solution of the stroke to (0.8, 0.8) spent its 1000 iterations wandering
  // to E = 4e7. A refinement now ends converged near its coarse solution or abandoned within a
  // few iterations, never at the iteration limit; the rotation's (box) refinement converges.
  struct Case {
    const char* bc;
    bool box;
    int intervals;
    double laps;
  };
  for (const Case& c :
       {Case{"x(T)=0.8, y(T)=0.8, stroke", false, 200, 2.0}, Case{kRotation, true, 100, 2.0}}) {
    // The stroke as the search solves it: its target moved onto the x axis.
    ShootingProblem problem{BoundaryConditions::Parse(c.bc)};
    if (!c.box) problem = CanonicalFrameOf(problem)->problem;
    DirectOptions options = InteriorPointOptions(c.intervals);
    options.box = c.box;
    options.phase_gauge_below = 0.3;
    const DirectSolution coarse =
        SolveDirect(problem, Loop(c.intervals, c.laps), Eigen::Vector3d::Zero(), options);
    ASSERT_TRUE(coarse.converged) << c.bc << ": " << DirectTerminationName(coarse.termination);
    const DirectSolution fine = RefineDirect(problem, coarse, options);
    EXPECT_NE(fine.termination, DirectTermination::kMaxIterations) << c.bc;
    if (fine.converged) {
      EXPECT_NEAR(fine.energy, coarse.energy, 1e-2 * coarse.energy) << c.bc;
    } else {
      EXPECT_EQ(fine.termination, DirectTermination::kAbandoned) << c.bc;
      EXPECT_LT(fine.iterations, 50) << c.bc;
    }
    if (c.box) EXPECT_TRUE(fine.converged) << DirectTerminationName(fine.termination);
  }
}

TEST(BoxStructureTest, InteriorPointStaysInsideAndShowsBoundaryArcs) {
  // docs/box.md eq. B9: the 2-lap loop start reaches a solution strictly within the box whose
  // active bounds form boundary arcs (the leg box has to be active: the unconstrained optimum,
  // the diagonal sweep, needs 3π/2 of leg travel).
  const ShootingProblem problem{BoundaryConditions::Parse(kRotation)};
  const DirectSolution d = InteriorPoint(problem, 100, 2);
  ASSERT_TRUE(d.converged) << DirectTerminationName(d.termination);
  EXPECT_GE(d.q.row(3).minCoeff(), -1e-7);
  EXPECT_LE(d.q.row(3).maxCoeff(), kPi + 1e-7);
  EXPECT_GE(d.q.row(4).minCoeff(), kPi - 1e-7);
  EXPECT_LE(d.q.row(4).maxCoeff(), 2 * kPi + 1e-7);
  const ArcStructure structure = ArcStructureFromDirect(problem, d, 30);
  int boundary = 0;
  for (const Arc& arc : structure.arcs) boundary += arc.kind == ArcKind::kBoundary;
  EXPECT_GE(boundary, 2) << structure.Describe();
  EXPECT_NO_THROW(structure.Validate(problem.horizon));
}

TEST(BoxStructureTest, InteriorPointGivesUpAFeasibleStartOnlyAboveItsEnergyBound) {
  // DirectOptions::abandon_above_energy: the one-lap loop of radius 0.8 of the rotation runs,
  // feasible, to a local solution far above the box optimum (≈ 73.5), passing through nearly
  // stationary points up to 1.7 times its final energy on the way. Abandoned under a bound
  // below that solution, it stops early, feasible and above the bound; under a bound above
  // every energy it passes once nearly stationary (twice the final one) the run is the
  // unbounded one. An abandoned run always ends above its bound.
  // The library's interior point, which the box search runs with this rule.
  const ShootingProblem problem{BoundaryConditions::Parse(kRotation)};
  DirectOptions options = InteriorPointOptions(100);
  options.method = DirectMethod::kInteriorPoint;
  auto solve = [&](double bound) {
    options.abandon_above_energy = bound;
    return SolveDirect(problem, Loop(100, 1, 0.8), Eigen::Vector3d::Zero(), options);
  };
  const DirectSolution full = solve(std::numeric_limits<double>::infinity());
  ASSERT_TRUE(full.converged) << DirectTerminationName(full.termination);
  ASSERT_GT(full.energy, 100.0);
  const DirectSolution abandoned = solve(100.0);
  EXPECT_EQ(abandoned.termination, DirectTermination::kAbandoned);
  EXPECT_FALSE(abandoned.converged);
  EXPECT_GT(abandoned.energy, 100.0);
  EXPECT_LE(abandoned.constraint_violation, 1e-6);
  EXPECT_LT(abandoned.iterations, full.iterations);
  const DirectSolution tight = solve(full.energy * 1.001);
  if (!tight.converged) {
    EXPECT_GT(tight.energy, full.energy * 1.001);
  }
  const DirectSolution kept = solve(full.energy * 2);
  EXPECT_TRUE(kept.converged) << DirectTerminationName(kept.termination);
  EXPECT_EQ(kept.iterations, full.iterations);
  EXPECT_NEAR(kept.energy, full.energy, 1e-9 * full.energy);
}

TEST(BoxStructureTest, MultiArcSolveFromTheInteriorPointSolution) {
  // docs/box.md eq. B9 end to end from the lowest of the box stage's direct solutions (the box
  // stage without the search): verified, inside the box, below the direct value (an upper
  // bound up to O(h²)), at or below a peer's 73.46 (examples/rotation.json).
  const ShootingProblem problem{BoundaryConditions::Parse(kRotation)};
  const DirectSolution d = LowestOfLoopStarts(problem, 100);
  ASSERT_TRUE(d.converged);
  ExtremalOptions options;
  options.verification.require_box = true;
  const BoxExtremal e = SolveBoxExtremal(problem, d, 30, options);
  ASSERT_TRUE(e.converged()) << e.attempts.back().outcome;
  EXPECT_FALSE(e.attempts.empty());
  EXPECT_LE(e.extremal.energy(), d.energy);
  EXPECT_LE(e.extremal.energy(), 73.47);
  EXPECT_LE(e.extremal.verification.box_violation, kBoxTolerance);
}

TEST(BoxStructureTest, MultiArcJacobianMatchesFiniteDifferences) {
  // The shooting system at a point off the solution (the direct guess) with the structure read
  // from it: every junction-time column and every third node's columns against central
  // differences (step 1e-6, flows at rtol 1e-13: error ~1e-7 of the column's scale).
  const ShootingProblem problem{BoundaryConditions::Parse(kRotation)};
  const DirectSolution d = InteriorPoint(problem, 100, 2);
  ASSERT_TRUE(d.converged);
  const ArcStructure structure = ArcStructureFromDirect(problem, d, 24);
  const Nodes nodes = EstimateShootingNodes(problem, structure, d);
  hamiltonian::FlowOptions flow;
  flow.integrator.rtol = 1e-13;
  flow.integrator.atol = 1e-15;
  const ShootingSystem equations(problem, structure, nodes, flow, 2);
  const SystemEvaluation at = equations.Evaluate(nodes, structure.junctions, true);
  ASSERT_TRUE(at.ok());
  const Eigen::MatrixXd jacobian = equations.DenseJacobian(at);
  const int node_columns = 10 * (equations.segments() + 1);
  ASSERT_EQ(jacobian.cols(), node_columns + equations.junction_count());
  const double h = 1e-6;
  auto check = [&](int column, const Eigen::VectorXd& plus, const Eigen::VectorXd& minus) {
    const Eigen::VectorXd fd = (plus - minus) / (2 * h);
    const double scale = std::max(1.0, jacobian.col(column).cwiseAbs().maxCoeff());
    EXPECT_LE((fd - jacobian.col(column)).cwiseAbs().maxCoeff(), 1e-5 * scale)
        << "column " << column;
  };
  for (int j = 0; j < equations.junction_count(); ++j) {
    std::vector<double> plus = structure.junctions, minus = structure.junctions;
    plus[j] += h;
    minus[j] -= h;
    check(node_columns + j, equations.Evaluate(nodes, plus, false).residual,
          equations.Evaluate(nodes, minus, false).residual);
  }
  for (int k = 0; k <= equations.segments(); k += 3) {
    for (int c = 0; c < 10; ++c) {
      Nodes plus = nodes, minus = nodes;
      plus(c, k) += h;
      minus(c, k) -= h;
      check(10 * k + c, equations.Evaluate(plus, structure.junctions, false).residual,
            equations.Evaluate(minus, structure.junctions, false).residual);
    }
  }
}

TEST(BoxSearchTest, RotationWithTheBoxFromAColdStart) {
  // docs/model.md §8, rotation row with the box: the paper's Bocop value 107.735 and a peer's
  // 73.46 (examples/rotation.json). Independent checks: (1) the interior-point transcription
  // at N = 200, 400 and 800 gives feasible piecewise-linear strokes inside the box, upper
  // bounds (up to the RK4 pose error) that decrease towards the exact value; their Richardson
  // extrapolation with the observed order agrees to 1e-5 relative; (2) the extremal's own leg
  // angles, re-simulated by the prescribed-stroke integrator, turn the body by π with the
  // energy reported.
  ShootingProblem problem{BoundaryConditions::Parse(kRotation)};
  GlobalSearchOptions options;
  options.extremal.verification.require_box = true;
  const GlobalSearchResult r = FindExtremals(problem, options);
  ASSERT_FALSE(r.extremals.empty()) << r.stop_message;
  const Extremal& best = r.extremals.front();
  const Verification& v = best.verification;
  EXPECT_LE(best.energy(), 73.47);
  EXPECT_LE(v.box_violation, kBoxTolerance);
  EXPECT_FALSE(best.structure.unconstrained());
  for (const ArcMultiplier& m : v.arc_multipliers) EXPECT_GE(m.eta_min, 0.0) << m.face.name();
  for (const EndpointMultiplier& m : v.endpoint_multipliers)
    EXPECT_GE(m.value, 0.0) << m.face.name();

  // Richardson: N = 200 from the lowest loop start, refined to 400 and 800; the observed order
  // p from the three values, the limit E_800 − (E_400 − E_800)/(2^p − 1).
  const DirectSolution d200 = LowestOfLoopStarts(problem, 200);
  ASSERT_TRUE(d200.converged);
  const DirectSolution d400 = Refined(problem, d200);
  ASSERT_TRUE(d400.converged);
  const DirectSolution d800 = Refined(problem, d400);
  ASSERT_TRUE(d800.converged);
  EXPECT_LE(best.energy(), d800.energy);
  EXPECT_LT(d800.energy, d400.energy);
  EXPECT_LT(d400.energy, d200.energy);
  const double order = std::log2((d200.energy - d400.energy) / (d400.energy - d800.energy));
  EXPECT_GT(order, 1.5);
  EXPECT_LT(order, 3.0);
  const double extrapolated = d800.energy - (d400.energy - d800.energy) / (std::exp2(order) - 1);
  EXPECT_NEAR(extrapolated, best.energy(), 1e-5 * best.energy())
      << "E200 " << d200.energy << " E400 " << d400.energy << " E800 " << d800.energy << " order "
      << order;

  hamiltonian::LegPath legs;
  legs.times.resize(Eigen::Index(v.times.size()));
  legs.angles.resize(Eigen::Index(v.times.size()), 2);
  Eigen::Index count = 0;
  for (std::size_t i = 0; i < v.times.size(); ++i) {
    if (count > 0 && v.times[i] <= legs.times[count - 1]) continue;
    legs.times[count] = v.times[i];
    legs.angles.row(count++) = v.states[i].segment<2>(3).transpose();
  }
  legs.times.conservativeResize(count);
  legs.angles.conservativeResize(count, 2);
  hamiltonian::IntegratorOptions tight;
  tight.rtol = 1e-12;
  tight.atol = 1e-14;
  const auto stroke =
      hamiltonian::SimulateStroke(core::SwimmerModel{2}, legs, Eigen::Vector3d::Zero(), tight);
  ASSERT_TRUE(stroke.status.ok());
  // Piecewise-linear legs between dense samples: errors O(Δt²) ≈ 1e-5.
  EXPECT_NEAR(stroke.net_rotation, kPi, 1e-4);
  EXPECT_NEAR(stroke.energy, best.energy(), 1e-3 * best.energy());

  // What the box stage reports of each candidate it shot: a chain of direct energies whose
  // grid doubles and whose energy falls with it (finer grids resolve the same motion better),
  // the route that produced it, and the best extremal is the lowest converged candidate.
  ASSERT_FALSE(r.box_candidates.empty());
  double lowest = std::numeric_limits<double>::infinity();
  for (const BoxCandidate& c : r.box_candidates) {
    ASSERT_FALSE(c.direct_energies.empty()) << c.label;
    ASSERT_EQ(c.intervals.size(), c.direct_energies.size()) << c.label;
    for (std::size_t i = 1; i < c.direct_energies.size(); ++i) {
      EXPECT_EQ(c.intervals[i], 2 * c.intervals[i - 1]) << c.label;
      EXPECT_LT(c.direct_energies[i], c.direct_energies[i - 1] * (1 + 1e-9)) << c.label;
    }
    EXPECT_FALSE(c.attempts.empty()) << c.label;
    if (c.converged) lowest = std::min(lowest, c.energy);
  }
  EXPECT_NEAR(lowest, best.energy(), 1e-9 * best.energy());
}

TEST(BoxSearchTest, OptimaInsideTheBoxSkipTheBoxStage) {
  // Row (a) (docs/model.md §8): its unconstrained optimum fits, so no interior-point start runs.
  ShootingProblem problem{BoundaryConditions::Parse("x(T)=0.1, y(T)=0.1, stroke")};
  GlobalSearchOptions options;
  options.extremal.verification.require_box = true;
  std::vector<std::string> lines;
  options.trace = [&](const std::string& line) { lines.push_back(line); };
  const GlobalSearchResult r = FindExtremals(problem, options);
  ASSERT_FALSE(r.extremals.empty());
  EXPECT_NEAR(r.extremals.front().energy(), 3.86826, 1e-5);
  EXPECT_TRUE(r.extremals.front().structure.unconstrained());
  for (const std::string& line : lines)
    EXPECT_EQ(line.find("box direct"), std::string::npos) << line;
  ASSERT_FALSE(lines.empty());
}

}  // namespace
}  // namespace nauplius::shooting

namespace nauplius::shooting {
namespace {

// A sweep of φ(T) with the box over `steps` equal steps from `from` to `to`.
SweepRequest BoxRotationSweep(const ShootingProblem& problem, double from, double to, int steps) {
  SweepRequest request;
  request.equation = problem.bc.FindEquation("phi(T)");
  request.continuation.from = from;
  request.continuation.to = to;
  request.continuation.steps = steps;
  request.box = true;
  return request;
}

TEST(BoxSweepTest, RotationSweepWithTheBoxCoversTheGridWithStructureEvents) {
  // docs/box.md, "Sweeps with the box": Δφ from 0 to π on 11 grid values. While the diagonal
  // motion fits (Δφ ≤ 2π/3, docs/model.md §8) the box is inactive and E = 9Δφ²/(4π) (closed
  // form); beyond it the structure changes (events), the energy keeps growing, and at π it
  // is the rotation row's value (≤ 73.47; a peer's 73.46).
  ShootingProblem problem{BoundaryConditions::Parse(kRotation)};
  SweepRequest request = BoxRotationSweep(problem, 0.0, kPi, 10);
  request.continuation.probe_every = 1;
  const SweepOutcome outcome = RunSweep(problem, request);
  ASSERT_TRUE(outcome.started) << outcome.reason;
  const ContinuationResult& r = outcome.result;
  ASSERT_EQ(r.grid.size(), 11u);
  EXPECT_TRUE(r.completed()) << r.message;
  double previous = -1.0;
  for (const ContinuationPoint& p : r.grid) {
    ASSERT_TRUE(p.extremal.converged()) << p.value;
    EXPECT_LE(p.extremal.verification.box_violation, kBoxTolerance) << p.value;
    if (p.value <= 2 * kPi / 3) {
      EXPECT_NEAR(p.extremal.energy(), 9 * p.value * p.value / (4 * kPi), 1e-8) << p.value;
    }
    EXPECT_GT(p.extremal.energy(), previous) << p.value;
    previous = p.extremal.energy();
  }
  EXPECT_LE(r.grid.back().extremal.energy(), 73.47);
  ASSERT_FALSE(r.structure_events.empty());
  const StructureEvent& first = r.structure_events.front();
  EXPECT_GT(first.to_value, 2 * kPi / 3);
  EXPECT_LE(first.from_value, 2 * kPi / 3 + 1e-12);
  EXPECT_EQ(first.kind, StructureEventKind::kArcAppears);
}

TEST(BoxSweepTest, GridValuesNextToTheLoopBranchsEndAreReachedAlongIt) {
  // docs/box.md, "Sweeps with the box": just past Δφ = 2π/3 the loop branch of the rotation
  // turns nearly vertical in Δφ, where the multi-arc shooting at fixed Δφ stalls (residual
  // 6e-9 at 2.10 from any start). The sweep reaches those grid values along a neighbour's
  // branch by pseudo-arclength. Independent value: the interior-point transcription from the
  // 2-lap loop at N = 100, refined to 200 and 400, extrapolated (order 2); measured remainder
  // of that limit ≤ 1e-5 relative at 2.11.
  ShootingProblem problem{BoundaryConditions::Parse("phi(0)=0, phi(T)=2.12")};
  SweepRequest request = BoxRotationSweep(problem, 2.12, 2.10, 2);
  request.second_order = false;
  const SweepOutcome outcome = RunSweep(problem, request);
  ASSERT_TRUE(outcome.started) << outcome.reason;
  const ContinuationResult& r = outcome.result;
  ASSERT_EQ(r.grid.size(), 3u);
  EXPECT_TRUE(r.completed()) << r.message;
  for (const ContinuationPoint& p : r.grid) {
    ASSERT_TRUE(p.extremal.converged()) << p.value;
    EXPECT_LE(p.extremal.verification.box_violation, kBoxTolerance) << p.value;
  }
  ShootingProblem at = problem;
  at.bc.SetValue(request.equation, 2.10);
  const DirectSolution n100 = InteriorPoint(at, 100, 2.0);
  ASSERT_TRUE(n100.converged);
  const DirectSolution n200 = Refined(at, n100);
  ASSERT_TRUE(n200.converged);
  const DirectSolution n400 = Refined(at, n200);
  ASSERT_TRUE(n400.converged);
  const double limit = n400.energy - (n200.energy - n400.energy) / 3;
  EXPECT_NEAR(r.grid.back().extremal.energy(), limit, 2e-5 * limit)
      << n100.energy << " " << n200.energy << " " << n400.energy;
  EXPECT_LT(r.grid.back().extremal.energy(), n400.energy);  // the direct values lie above
}

}  // namespace
}  // namespace nauplius::shooting

namespace nauplius::shooting {
namespace {

struct BoxFamily {
  const char* name;
  const char* bc;
};

class BoxFamilyTest : public ::testing::TestWithParam<BoxFamily> {};

TEST_P(BoxFamilyTest, AtOrBelowTheInteriorPointTranscription) {
  // Other BC families whose unconstrained optimum leaves the box (φ fixed at both ends with a
  // displacement; fixed leg angles; a stroke that hugs the corner (π, π); a stroke whose legs
  // run along all four faces with rounded corners; open legs; open legs whose end value rests
  // on a face): the cold
  // start converges to a verified multi-arc extremal with the right multiplier signs, at or
  // below the interior-point transcription from two loop starts at N = 100, 200 and 400
  // (feasible strokes inside the box, up to the RK4 pose error), and at or below each chain's
  // Richardson limit from N = 200 and 400 (order 2), to 2e-4 — the limit's own error (measured
  // ≤ 1e-4; on the rotation row 1.4e-6 from N = 400/800). The limit is what catches a search
  // that stops at a higher extremal whose energy is still below every direct value.
  ShootingProblem problem{BoundaryConditions::Parse(GetParam().bc)};
  GlobalSearchOptions options;
  options.extremal.verification.require_box = true;
  const GlobalSearchResult r = FindExtremals(problem, options);
  ASSERT_FALSE(r.extremals.empty()) << r.stop_message;
  const Extremal& best = r.extremals.front();
  EXPECT_LE(best.verification.box_violation, kBoxTolerance);
  // The signs of docs/box.md B6 up to the verification's rounding allowance (a multiplier of a
  // weakly active end, zero in exact arithmetic, comes out at ~1e-10 either side).
  const double p_scale = std::max(1.0, best.nodes.bottomRows(5).cwiseAbs().maxCoeff());
  for (const ArcMultiplier& m : best.verification.arc_multipliers)
    EXPECT_GE(m.eta_min, -kMultiplierSignTolerance * p_scale * p_scale);
  for (const EndpointMultiplier& m : best.verification.endpoint_multipliers)
    EXPECT_GE(m.value, -kMultiplierSignTolerance * p_scale);
  int chains = 0;
  for (double laps : {1.0, 2.0}) {
    const DirectSolution n100 = InteriorPoint(problem, 100, laps);
    if (!n100.converged) continue;
    const DirectSolution n200 = Refined(problem, n100);
    const DirectSolution n400 = n200.converged ? Refined(problem, n200) : DirectSolution{};
    for (const DirectSolution* d : {&n100, &n200, &n400}) {
      if (d->converged) {
        EXPECT_LE(best.energy(), d->energy * (1 + 1e-9)) << laps << " laps";
      }
    }
    if (!n400.converged) continue;
    ++chains;
    const double limit = n400.energy - (n200.energy - n400.energy) / 3;
    EXPECT_LE(best.energy(), limit * (1 + 2e-4))
        << laps << " laps: " << n100.energy << " " << n200.energy << " " << n400.energy;
  }
  EXPECT_GE(chains, 1);
}

INSTANTIATE_TEST_SUITE_P(
    Families, BoxFamilyTest,
    ::testing::Values(BoxFamily{"DisplacedRotation", "x(T)=0.3, y(T)=0, phi(0)=0, phi(T)=2.6"},
                      BoxFamily{"FixedLegAngle", "phi(0)=0, phi(T)=2.8, theta1(0)=1"},
                      BoxFamily{"FixedLegAngles", "phi(0)=0, phi(T)=3, theta1(0)=0.5, theta2(0)=4"},
                      BoxFamily{"CornerStroke", "x(T)=0, y(T)=0.5, stroke, phi(T)=phi(0)+2.4"},
                      BoxFamily{"PerimeterStroke", "x(T)=0.6, y(T)=0.05, phi(T)=phi(0), stroke"},
                      BoxFamily{"OpenLegs",
                                "x(T)=0.2, y(T)=0, phi(0)=0, phi(T)=0, theta1(0)=1, "
                                "theta2(0)=5, theta1(T)=2, theta2(T)=4"},
                      // θ1(T) ends on the face θ1 = π, just off the direct path's face flag.
                      BoxFamily{"OpenEndOnAFace", "x(T)=0.08, y(T)=0.02, phi(0)=0, phi(T)=-1.6"}),
    [](const ::testing::TestParamInfo<BoxFamily>& info) { return info.param.name; });

}  // namespace
}  // namespace nauplius::shooting
