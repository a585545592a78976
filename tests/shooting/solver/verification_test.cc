// The independent re-verification (shooting/solver/verification.h; docs/methods.md §M4) on the
// reference extremals computed by a second program (tests/data/reference: scipy DOP853): it
// accepts them as they are, computes their energy by both routes, and refuses each kind of
// defect with the matching reason — a kink in the costate, a boundary value not met, a
// trajectory that leaves the box, a node that cannot be integrated, a stopped run.
#include "nauplius/shooting/solver/verification.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "nauplius/shooting/problem/node_guesses.h"
#include "tests/shooting/reference_extremals.h"
#include "tests/shooting/solver/same_verification.h"

namespace nauplius::shooting {
namespace {

using testing::FindReference;
using testing::LoadReferenceExtremals;

struct Case {
  ShootingProblem problem;
  Nodes nodes;
};

Case FromReference(const testing::ReferenceExtremal& reference) {
  const int K = static_cast<int>(reference.times.size()) - 1;
  Case c{ShootingProblem{BoundaryConditions::Parse(reference.bc), reference.times.back(), K},
         Nodes(10, K + 1)};
  for (int k = 0; k <= K; ++k) c.nodes.col(k) = reference.states[std::size_t(k)];
  return c;
}

bool Has(const Verification& v, UnmetKind kind) {
  return std::any_of(v.unmet.begin(), v.unmet.end(),
                     [&](const Unmet& u) { return u.kind == kind; });
}

TEST(VerificationTest, AcceptsTheIndependentReferenceExtremalsAsTheyAre) {
  for (const auto& reference : LoadReferenceExtremals()) {
    if (reference.name == "rotation_unconstrained") continue;  // below, with the box
    const Case c = FromReference(reference);
    const Verification v = VerifyExtremal(c.problem, c.nodes);
    EXPECT_TRUE(v.converged) << reference.name << ": "
                             << (v.unmet.empty() ? "" : v.unmet.front().message);
    EXPECT_TRUE(v.integrated);
    EXPECT_EQ(v.rtol, kVerificationRtol);
    EXPECT_LE(v.residual, kVerifiedResidual) << reference.name;
    // The energy 2HT against the reference's, and against the quadrature of |u|².
    EXPECT_NEAR(v.energy, reference.energy, 1e-9 * reference.energy) << reference.name;
    EXPECT_NEAR(v.energy_quadrature, v.energy, kVerifiedEnergyAgreement * v.energy);
    EXPECT_LE(v.hamiltonian_drift, kVerifiedHamiltonianDrift);
    EXPECT_FALSE(v.times.empty());
    EXPECT_EQ(v.times.size(), v.states.size());
  }
}

TEST(VerificationTest, AKinkInTheCostateIsAContinuityDefect) {
  Case c = FromReference(FindReference("a"));
  c.nodes(7, 5) += 1e-5;  // p_phi at an interior node
  const Verification v = VerifyExtremal(c.problem, c.nodes);
  EXPECT_FALSE(v.converged);
  EXPECT_TRUE(Has(v, UnmetKind::kResidual));
  EXPECT_GT(v.continuity_residual, 1e-7);
  EXPECT_LT(v.boundary_residual, kVerifiedResidual);  // the ends are untouched
}

TEST(VerificationTest, ABoundaryValueNotMetIsABoundaryDefect) {
  Case c = FromReference(FindReference("a"));
  c.problem.bc.SetValue(c.problem.bc.FindEquation("x(T)"), 0.1 + 1e-5);
  const Verification v = VerifyExtremal(c.problem, c.nodes);
  EXPECT_FALSE(v.converged);
  EXPECT_TRUE(Has(v, UnmetKind::kResidual));
  EXPECT_GT(v.boundary_residual, 1e-7);
  EXPECT_LT(v.continuity_residual, kVerifiedResidual);
}

TEST(VerificationTest, TheUnconstrainedRotationLeavesTheBox) {
  const auto reference = FindReference("rotation_unconstrained");
  const Case c = FromReference(reference);
  EXPECT_TRUE(VerifyExtremal(c.problem, c.nodes).converged);
  VerificationOptions boxed;
  boxed.require_box = true;
  const Verification v = VerifyExtremal(c.problem, c.nodes, boxed);
  EXPECT_FALSE(v.converged);
  EXPECT_TRUE(v.only_box_unmet());
  EXPECT_GT(v.box_violation, kBoxTolerance);
  EXPECT_NEAR(v.energy, reference.energy, 1e-9 * reference.energy);
}

TEST(VerificationTest, NodesThatCannotBeIntegratedOrAStoppedRunAreNeverConverged) {
  Case c = FromReference(FindReference("elastica"));
  Nodes broken = c.nodes;
  broken(6, 3) = std::numeric_limits<double>::quiet_NaN();
  const Verification nan = VerifyExtremal(c.problem, broken);
  EXPECT_FALSE(nan.converged);
  EXPECT_FALSE(nan.integrated);
  EXPECT_TRUE(Has(nan, UnmetKind::kIntegration));

  VerificationOptions stopped;
  stopped.stop = core::StopToken::After(0.0);
  stopped.stop.Cancel();
  const Verification v = VerifyExtremal(c.problem, c.nodes, stopped);
  EXPECT_FALSE(v.converged);
  EXPECT_FALSE(v.integrated);
}

TEST(VerificationTest, ResultDoesNotDependOnTheThreadCount) {
  // The segments are re-integrated in parallel and merged in order: every reference extremal
  // (the unconstrained rotation with the box: a violation, the maximum over segments), and one
  // that fails in its fourth segment (samples up to the failure), as on one thread.
  VerificationOptions one, four;
  one.threads = 1;
  four.threads = 4;
  one.require_box = four.require_box = true;
  for (const auto& reference : LoadReferenceExtremals()) {
    const Case c = FromReference(reference);
    testing::ExpectSameVerification(VerifyExtremal(c.problem, c.nodes, one),
                                    VerifyExtremal(c.problem, c.nodes, four));
  }
  Case c = FromReference(FindReference("elastica"));
  c.nodes(6, 3) = std::numeric_limits<double>::quiet_NaN();
  const Verification failed = VerifyExtremal(c.problem, c.nodes, one);
  EXPECT_FALSE(failed.integrated);
  testing::ExpectSameVerification(failed, VerifyExtremal(c.problem, c.nodes, four));
}

TEST(VerificationTest, LegAngleSamplesDoNotDependOnTheThreadCount) {
  const Case c = FromReference(FindReference("elastica"));
  const auto one = SampleLegAngles(c.problem, c.nodes, {}, 32, 1);
  const auto four = SampleLegAngles(c.problem, c.nodes, {}, 32, 4);
  ASSERT_TRUE(one.has_value());
  ASSERT_TRUE(four.has_value());
  EXPECT_TRUE(*one == *four);
  EXPECT_GT(one->size(), std::size_t(32 * c.problem.segments));
}

TEST(VerificationTest, TighterThanStaysWithinDoublePrecision) {
  const VerificationOptions o = VerificationOptions::TighterThan(1e-10, 1e-12, true);
  EXPECT_DOUBLE_EQ(o.rtol, 1e-12);
  EXPECT_DOUBLE_EQ(o.atol, 1e-14);
  EXPECT_TRUE(o.require_box);
  const VerificationOptions floor = VerificationOptions::TighterThan(1e-14, 1e-16, false);
  EXPECT_DOUBLE_EQ(floor.rtol, 1e-15);  // relative accuracy has a floor, absolute has none
  EXPECT_DOUBLE_EQ(floor.atol, 1e-18);
}

}  // namespace
}  // namespace nauplius::shooting
