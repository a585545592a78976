// Candidate leg motions (docs/methods.md §M6): each satisfies the BC's θ equations exactly,
// starts inside the box when the box is imposed, and tiers 0 and 1 do not depend on the seed.
#include "nauplius/shooting/search/candidates.h"

#include <gtest/gtest.h>

#include <numbers>

namespace nauplius::shooting {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(CandidatesTest, EveryCandidateMeetsTheThetaEquationsExactly) {
  const ShootingProblem problem{BoundaryConditions::Parse(
      "x(T)=0.2, y(T)=0.1, theta1(0)=0.5, theta1(T)=1.0, theta2(T)=theta2(0)+0.3")};
  const auto motions = CandidateLegMotions(problem, 80, 3, 60);
  ASSERT_EQ(motions.size(), 80u);
  for (const LegMotion& m : motions) {
    ASSERT_EQ(m.theta.cols(), 61);
    EXPECT_NEAR(m.theta(0, 0), 0.5, 1e-14) << m.label;
    EXPECT_NEAR(m.theta(0, 60), 1.0, 1e-14) << m.label;
    EXPECT_NEAR(m.theta(1, 60) - m.theta(1, 0), 0.3, 1e-12) << m.label;
    EXPECT_TRUE(m.theta.allFinite()) << m.label;
  }
}

TEST(CandidatesTest, StrokesArePeriodicAndStartInsideTheBoxWithIt) {
  const ShootingProblem problem{BoundaryConditions::Parse("x(T)=0.1, y(T)=0.5, stroke")};
  for (const LegMotion& m : CandidateLegMotions(problem, 60, 1, 60, true)) {
    EXPECT_NEAR((m.theta.col(60) - m.theta.col(0)).norm(), 0.0, 1e-12) << m.label;
    EXPECT_GE(m.theta(0, 0), -1e-12) << m.label;
    EXPECT_LE(m.theta(0, 0), kPi + 1e-12) << m.label;
    EXPECT_GE(m.theta(1, 0), kPi - 1e-12) << m.label;
    EXPECT_LE(m.theta(1, 0), 2 * kPi + 1e-12) << m.label;
  }
}

TEST(CandidatesTest, StructuredTiersAreSeedIndependentAndRandomOnesAreNot) {
  const ShootingProblem problem{BoundaryConditions::Parse("x(T)=0.3, y(T)=-0.2, stroke")};
  const int structured =
      CandidateTierSize(problem, 0, false) + CandidateTierSize(problem, 1, false);
  const auto a = CandidateLegMotions(problem, structured + 5, 1, 40);
  const auto b = CandidateLegMotions(problem, structured + 5, 2, 40);
  for (int i = 0; i < structured; ++i) EXPECT_EQ(a[i].theta, b[i].theta) << a[i].label;
  bool differ = false;
  for (int i = structured; i < structured + 5; ++i) differ |= a[i].theta != b[i].theta;
  EXPECT_TRUE(differ);
}

}  // namespace
}  // namespace nauplius::shooting
