// Sweeps that must cover their interval: every requested grid value converged,
// and a family with an exact symmetry E*(v) = E*(−v) comes out symmetric. The symmetry
// (time reversal composed with a rotation and a body-label shift, docs/model.md §2) is an
// independent check: nothing in the sweep knows about it, the branches it follows from
// −v_max to +v_max are different ones on the two sides.
#include "nauplius/shooting/search/sweep.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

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

}  // namespace
}  // namespace nauplius::shooting
