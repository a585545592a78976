// Continuation: the rotation problem against E = 9v²/(4π) (docs/model.md §8), a
// stroke with rotation against independent cold-start searches, the x(T) sweep of row (a),
// grid steps against arclength steps only, a fold on the elastica's second branch, confirmed
// independently by natural-parameter stepping failing beyond it, and a shrinking target that must
// not fall onto the rest state.
#include "nauplius/shooting/continuation/continuation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "nauplius/shooting/io/guess_file.h"
#include "nauplius/shooting/search/global_search.h"

namespace nauplius::shooting {
namespace {

constexpr double kPi = std::numbers::pi;

Extremal ColdStart(const ShootingProblem& problem, double energy_window = kDefaultEnergyWindow) {
  GlobalSearchOptions options;
  options.energy_window = energy_window;
  options.shoot_best = 8;
  const GlobalSearchResult found = FindExtremals(problem, options);
  EXPECT_FALSE(found.extremals.empty());
  return found.extremals.empty() ? Extremal{} : found.extremals.front();
}

TEST(ContinuationTest, RotationEnergyIsQuadraticAlongTheWholeSweep) {
  // Issue target: E(v) = 9v²/(4π) to 1e-8 relative at every point, v ∈ [0, π]; both methods.
  for (ContinuationMethod method :
       {ContinuationMethod::kPseudoArclength, ContinuationMethod::kNatural}) {
    ShootingProblem problem{BoundaryConditions::Parse("phi(0)=0, phi(T)=0")};
    const int equation = problem.bc.FindEquation("phi(T)");
    ContinuationOptions options;
    options.method = method;
    options.from = 0.0;
    options.to = kPi;
    options.steps = 12;
    const ContinuationResult r = Continue(problem, equation, ColdStart(problem), options);
    ASSERT_TRUE(r.completed()) << r.message;
    EXPECT_GE(r.points.size(), 13u);
    EXPECT_NEAR(r.points.back().value, kPi, 1e-12);
    for (const auto& p : r.points) {
      const double exact = 9 * p.value * p.value / (4 * kPi);
      EXPECT_NEAR(p.extremal.energy(), exact, 1e-8 * exact + 1e-12) << "v = " << p.value;
      EXPECT_TRUE(p.extremal.converged());
    }
    EXPECT_TRUE(r.folds.empty());
  }
}

TEST(ContinuationTest, StrokeWithRotationAgreesWithIndependentColdStarts) {
  // stroke, φ(T) = φ(0) + v to the fixed target (0.1, 0.1), v ∈ [0, π], with probes every
  // 5 points; points between probes are compared with a cold-start search at their value.
  ShootingProblem problem{BoundaryConditions::Parse("x(T)=0.1, y(T)=0.1, stroke, phi(T)=phi(0)")};
  const int equation = problem.bc.FindEquation("phi(T)");
  ContinuationOptions options;
  options.from = 0.0;
  options.to = kPi;
  options.steps = 15;
  options.probe_every = 5;
  options.probe = [](const ShootingProblem& at) -> std::optional<Extremal> {
    const GlobalSearchResult found = FindExtremals(at, GlobalSearchOptions{});
    if (found.extremals.empty()) return std::nullopt;
    return found.extremals.front();
  };
  const ContinuationResult r = Continue(problem, equation, ColdStart(problem), options);
  ASSERT_TRUE(r.completed()) << r.message;
  // Not compared: a point superseded by a jump at the same value (not on the reported curve),
  // and points between a branch point and the next grid value, where the probe decides which
  // of the meeting branches is lower (docs/methods.md §M7).
  const double grid = (options.to - options.from) / options.steps;
  auto compared_here = [&](std::size_t i) {
    const double v = r.points[i].value;
    for (const TurningPoint& b : r.branch_points) {
      const double next_grid = options.from + grid * std::ceil((b.value - options.from) / grid);
      if (v > b.value && v < next_grid) return false;
    }
    return std::none_of(r.jumps.begin(), r.jumps.end(),
                        [&](const Jump& j) { return j.after_point == static_cast<int>(i); });
  };
  int compared = 0;
  for (std::size_t i = 2; i < r.points.size(); i += 9) {
    while (i < r.points.size() && !compared_here(i)) ++i;
    if (i >= r.points.size()) break;
    const auto& p = r.points[i];
    ShootingProblem at = problem;
    at.bc.SetValue(equation, p.value);
    const Extremal independent = ColdStart(at);
    EXPECT_NEAR(p.extremal.energy(), independent.energy(), 1e-6 * independent.energy())
        << "v = " << p.value;
    EXPECT_TRUE(p.extremal.converged());
    ++compared;
  }
  EXPECT_GE(compared, 3);
}

// The grid value nearest to v, or NaN when v lies off the grid of `options`.
double GridValueAt(const ContinuationOptions& options, double v) {
  const double grid = (options.to - options.from) / options.steps;
  const double g = options.from + grid * std::round((v - options.from) / grid);
  return std::abs(v - g) <= 1e-12 * std::abs(options.to - options.from) ? g : std::nan("");
}

TEST(ContinuationTest, GridStepsLandOnTheGridAndAgreeWithArclengthStepsOnly) {
  // docs/methods.md §M7, "Grid steps": on smooth branches the steps land on the grid values,
  // so the path is the grid (the first step, an arclength step, aside); the energies are the
  // closed form 9v²/(4π) of the rotation problem and those of row (a)'s x(T) branch followed
  // with arclength steps only (each point then corrected separately at its grid value).
  const ShootingProblem rotation{BoundaryConditions::Parse("phi(0)=0, phi(T)=0")};
  const ShootingProblem row_a{BoundaryConditions::Parse("x(T)=0.1, y(T)=0.1, stroke")};
  struct Case {
    const ShootingProblem& problem;
    const char* equation;
    double from, to;
  };
  for (const Case& c : {Case{rotation, "phi(T)", 0.0, kPi}, Case{row_a, "x(T)", 0.1, 0.2}}) {
    const int equation = c.problem.bc.FindEquation(c.equation);
    ContinuationOptions options;
    options.from = c.from;
    options.to = c.to;
    options.steps = 10;
    ShootingProblem start = c.problem;
    start.bc.SetValue(equation, c.from);
    const Extremal first = ColdStart(start);
    const ContinuationResult landed = Continue(c.problem, equation, first, options);
    options.land_on_grid = false;
    const ContinuationResult arclength = Continue(c.problem, equation, first, options);
    ASSERT_TRUE(landed.completed()) << landed.message;
    ASSERT_TRUE(arclength.completed()) << arclength.message;
    int off_grid = 0;
    for (const ContinuationPoint& p : landed.points)
      off_grid += std::isnan(GridValueAt(options, p.value));
    EXPECT_LE(off_grid, 1) << c.equation;
    EXPECT_LE(landed.points.size(), std::size_t(options.steps + 2)) << c.equation;
    ASSERT_EQ(landed.grid.size(), arclength.grid.size());
    for (std::size_t j = 0; j < landed.grid.size(); ++j) {
      const double v = landed.grid[j].value, e = landed.grid[j].extremal.energy();
      EXPECT_TRUE(landed.grid[j].extremal.converged()) << v;
      EXPECT_NEAR(arclength.grid[j].value, v, 1e-12);
      EXPECT_NEAR(e, arclength.grid[j].extremal.energy(), 1e-8 * e) << c.equation << " = " << v;
      if (&c.problem == &rotation) {
        EXPECT_NEAR(e, 9 * v * v / (4 * kPi), 1e-8 * e + 1e-12) << "v = " << v;
      }
    }
  }
}

TEST(ContinuationTest, RowAPositionSweepIsSmoothAndConverged) {
  // Issue target: x(T) from 0.02 to 0.3 for row (a): every point converged, a smooth curve.
  ShootingProblem problem{BoundaryConditions::Parse("x(T)=0.02, y(T)=0.1, stroke")};
  const int equation = problem.bc.FindEquation("x(T)");
  ContinuationOptions options;
  options.from = 0.02;
  options.to = 0.3;
  options.steps = 14;
  const ContinuationResult r = Continue(problem, equation, ColdStart(problem), options);
  ASSERT_TRUE(r.completed()) << r.message;
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    EXPECT_TRUE(r.points[i].extremal.converged()) << i;
    if (i == 0) continue;
    EXPECT_GT(r.points[i].value, r.points[i - 1].value);  // no fold, no jump back
    EXPECT_GT(r.points[i].extremal.energy(), r.points[i - 1].extremal.energy());
  }
  // The end point against an independent cold start at x(T) = 0.3.
  ShootingProblem end = problem;
  end.bc.SetValue(equation, 0.3);
  EXPECT_NEAR(r.points.back().extremal.energy(), ColdStart(end).energy(), 1e-8 * 10.0);
}

TEST(ContinuationTest, FollowsAnElasticaBranchThroughAFold) {
  // The second-lowest extremal of the elastica problem (E ≈ 45.60, just above the optimum
  // 45.1266), swept in y(T) downwards: the branch turns back near y(T) ≈ 0.245.
  // Independently, natural-parameter stepping on the same branch must succeed up to the fold
  // and fail beyond it. The start is a stored q0/p0 (tests/data), solved again here: which
  // of the higher extremals the global search lists depends on its direct stage.
  ShootingProblem problem{BoundaryConditions::Parse("x(T)=0.1, y(T)=0.5, phi(T)=phi(0), stroke")};
  const int equation = problem.bc.FindEquation("y(T)");
  const Guess guess =
      ReadGuess(std::string(NAUPLIUS_TEST_DATA_DIR) + "/elastica_second_extremal.json", problem);
  const Extremal start = SolveExtremal(problem, guess.nodes);
  ASSERT_TRUE(start.converged());
  ASSERT_NEAR(start.energy(), 45.6011, 1e-3);
  const Extremal* second = &start;
  ContinuationOptions options;
  options.from = 0.5;
  options.to = 0.1;
  options.steps = 10;
  options.max_points = 60;
  const ContinuationResult r = Continue(problem, equation, *second, options);
  ASSERT_EQ(r.folds.size(), 1u) << r.message;
  const double fold = r.folds.front().value;
  EXPECT_GT(fold, 0.2);
  EXPECT_LT(fold, 0.3);
  // Located on the branch (bisection over the step): the lowest y(T) the branch reaches.
  EXPECT_TRUE(r.folds.front().located);
  for (const ContinuationPoint& p : r.points) EXPECT_GE(p.value, fold - 1e-12) << p.value;
  // After the fold the branch comes back: y(T) increases again.
  EXPECT_GT(r.points.back().value, fold + 0.05);
  EXPECT_FALSE(r.completed());
  // Natural stepping on the same branch: fine above the fold, impossible below it.
  ContinuationOptions natural = options;
  natural.method = ContinuationMethod::kNatural;
  natural.to = fold + 0.02;
  natural.steps = 12;
  natural.max_points = 0;
  EXPECT_TRUE(Continue(problem, equation, *second, natural).completed());
  natural.to = fold - 0.03;
  natural.steps = 12;
  EXPECT_FALSE(Continue(problem, equation, *second, natural).completed());
}

TEST(ContinuationTest, ShrinkingATargetStaysOnTheBranchAndOffTheRestState) {
  // The periodic stroke to (0.3, 0) shrunk to (0.1, 0) in one grid step, as the atlas moves
  // between neighbouring sites. Near distance 0 the hyperplane of an arclength step also
  // cuts the rest state's branch (E = 0 at distance 0); a corrector that lands there must be
  // rejected (the step halved), or the sweep chatters between the two (measured: 280 s).
  // Independent value: a cold-start search at (0.1, 0).
  ShootingProblem problem{BoundaryConditions::Parse("x(T)=0.3, y(T)=0, phi(T)=phi(0), stroke")};
  const int equation = problem.bc.FindEquation("x(T)");
  ContinuationOptions options;
  options.from = 0.3;
  options.to = 0.1;
  options.steps = 1;
  options.max_points = 60;
  options.threads = 1;
  options.verify_every_point = false;
  const ContinuationResult r = Continue(problem, equation, ColdStart(problem), options);
  ASSERT_TRUE(r.completed()) << r.message;
  for (const ContinuationPoint& p : r.points) {
    EXPECT_GE(p.value, 0.1 - 1e-12);
    EXPECT_LE(p.value, 0.3 + 1e-12);
    EXPECT_GT(p.extremal.energy(), 1.0) << "at x(T) = " << p.value;
  }
  ShootingProblem end = problem;
  end.bc.SetValue(equation, 0.1);
  const double expected = ColdStart(end).energy();
  // Only the last point is verified (verify_every_point = false).
  const ContinuationPoint& last = r.points.back();
  EXPECT_NEAR(last.value, 0.1, 1e-12);
  EXPECT_TRUE(last.extremal.converged());
  EXPECT_NEAR(last.extremal.energy(), expected, 1e-8 * expected);
}

TEST(ContinuationTest, RejectsBadArguments) {
  ShootingProblem problem{BoundaryConditions::Parse("x(T)=0.1, y(T)=0.1, stroke")};
  ContinuationOptions options;
  options.from = options.to = 0.1;
  EXPECT_THROW(Continue(problem, 0, Nodes::Zero(10, 21), options), std::invalid_argument);
  options.to = 0.2;
  options.steps = 0;
  EXPECT_THROW(Continue(problem, 0, Nodes::Zero(10, 21), options), std::invalid_argument);
}

}  // namespace
}  // namespace nauplius::shooting
