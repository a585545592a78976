// Continuation: the rotation problem against E = 9v²/(4π) (docs/model.md §8), a
// stroke with rotation against independent cold-start searches, the x(T) sweep of row (a),
// and a fold on the elastica's second branch, confirmed independently by natural-parameter
// stepping failing beyond it.
#include "nauplius/shooting/continuation/continuation.h"

#include <gtest/gtest.h>

#include <numbers>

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
  int compared = 0;
  for (std::size_t i = 2; i < r.points.size(); i += 9) {
    // A point superseded by a jump at the same value is not on the reported curve.
    const bool superseded = std::any_of(r.jumps.begin(), r.jumps.end(), [&](const Jump& j) {
      return j.after_point == static_cast<int>(i);
    });
    if (superseded) ++i;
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
  // and fail beyond it.
  ShootingProblem problem{BoundaryConditions::Parse("x(T)=0.1, y(T)=0.5, phi(T)=phi(0), stroke")};
  const int equation = problem.bc.FindEquation("y(T)");
  GlobalSearchOptions wide;
  wide.energy_window = 0.5;
  wide.shoot_best = 8;
  const GlobalSearchResult found = FindExtremals(problem, wide);
  const Extremal* second = nullptr;
  for (const auto& e : found.extremals) {
    if (std::abs(e.energy() - 45.60) < 0.01) second = &e;
  }
  ASSERT_NE(second, nullptr) << "the 45.60 extremal was not found";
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
