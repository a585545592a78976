// Sweeps that must cover their interval: every requested grid value converged,
// and a family with an exact symmetry E*(v) = E*(−v) comes out symmetric. The symmetry
// (time reversal composed with a rotation and a body-label shift, docs/model.md §2) is an
// independent check: nothing in the sweep knows about it, the branches it follows from
// −v_max to +v_max are different ones on the two sides.
#include "nauplius/shooting/search/sweep.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>
#include <string>

#include "nauplius/shooting/io/guess_file.h"

namespace nauplius::shooting {
namespace {

TEST(SweepTest, SymmetricFamilyCoversTheGridAndComesOutSymmetric) {
  ShootingProblem problem{
      BoundaryConditions::Parse("x(T)=0.3, y(T)=-0.2, phi(0)=0, phi(T)=0, stroke")};
  SweepRequest request;
  request.equation = problem.bc.FindEquation("phi(T)");
  request.continuation.from = -1.2;
  request.continuation.to = 1.2;
  request.continuation.steps = 8;
  request.continuation.probe_every = 1;
  const SweepOutcome outcome = RunSweep(problem, request);
  ASSERT_TRUE(outcome.started) << outcome.reason;
  const ContinuationResult& r = outcome.result;
  EXPECT_TRUE(r.completed()) << r.message;
  ASSERT_EQ(r.grid.size(), 9u);
  std::map<long, double> energy;
  for (const ContinuationPoint& p : r.grid) {
    EXPECT_TRUE(p.extremal.converged()) << "v = " << p.value;
    energy[std::lround(p.value / 0.3)] = p.extremal.energy();
  }
  for (long k = 1; k <= 4; ++k) {
    ASSERT_TRUE(energy.count(k) && energy.count(-k));
    EXPECT_NEAR(energy[k], energy[-k], 1e-8 * energy[k]) << "v = ±" << 0.3 * k;
  }
}

TEST(SweepTest, VerdictChangesAtTheFoldOfAnElasticaBranch) {
  // The second-lowest elastica extremal (a local minimum, E ≈ 45.60) swept in y(T) downwards:
  // the branch turns back at a fold and returns as a saddle. The second variation is singular
  // exactly where the shooting Jacobian is, so the verdict must change at the fold itself; the
  // sweep locates the change along the branch. Independently, the fold is where the family's
  // solutions end: the located value lies below every point of the branch path, the problem
  // has a solution near it 1e-5 above it and none 1e-5 below.
  ShootingProblem problem{BoundaryConditions::Parse("x(T)=0.1, y(T)=0.5, phi(T)=phi(0), stroke")};
  const Guess guess =
      ReadGuess(std::string(NAUPLIUS_TEST_DATA_DIR) + "/elastica_second_extremal.json", problem);
  SweepRequest request;
  request.equation = problem.bc.FindEquation("y(T)");
  request.continuation.from = 0.5;
  request.continuation.to = 0.1;
  request.continuation.steps = 10;
  request.continuation.max_points = 12;  // the fold comes after 7 points
  request.start = guess.nodes;
  const SweepOutcome outcome = RunSweep(problem, request);
  ASSERT_TRUE(outcome.started) << outcome.reason;
  const ContinuationResult& r = outcome.result;
  ASSERT_EQ(r.folds.size(), 1u) << r.message;
  ASSERT_FALSE(outcome.verdict_events.empty());
  const VerdictEvent& event = outcome.verdict_events.front();
  ASSERT_TRUE(event.located) << event.note;
  EXPECT_TRUE(event.at_fold);
  EXPECT_EQ(event.before, SecondOrderVerdict::kLocalMin);
  EXPECT_EQ(event.after, SecondOrderVerdict::kNotMin);
  double lowest = 1.0;
  for (const ContinuationPoint& p : r.points) lowest = std::min(lowest, p.value);
  std::cout << "verdict change at y(T) = " << std::setprecision(12) << event.value << " (within "
            << std::abs(event.hi - event.lo) << "); lowest path point " << lowest
            << "; the fold located by the continuation " << r.folds.front().value << "\n";
  EXPECT_LE(event.value, lowest + 1e-12);
  // The continuation locates the fold by its own test (the tangent's λ-component), the same
  // value: the verdict changes at the fold.
  EXPECT_TRUE(r.folds.front().located);
  EXPECT_NEAR(r.folds.front().value, event.value, 1e-9);
  const ContinuationPoint& near = r.points[r.folds.front().after_point];
  auto solvable = [&](double value) {
    ShootingProblem at = problem;
    at.bc.SetValue(request.equation, value);
    const Extremal e = SolveExtremal(at, near.extremal.nodes);
    return e.converged() && std::abs(e.energy() - event.energy) < 1e-2 * event.energy;
  };
  EXPECT_TRUE(solvable(event.value + 1e-5));
  EXPECT_FALSE(solvable(event.value - 1e-5));
  // Past the fold a conjugate time enters (0, T) on the returning saddle branch: no verdict
  // change there.
  EXPECT_EQ(outcome.verdict_events.size(), 1u);
}

}  // namespace
}  // namespace nauplius::shooting
