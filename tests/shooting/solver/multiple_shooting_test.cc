// The shooting engine against independent solutions: the reference extremals of docs/model.md §8
// (scipy prototype), and, for boundary-condition families not in the table, solutions
// converged at one resolution (K = 10) and re-found at another (K = 20) from 1e-3 guesses.
#include "nauplius/shooting/solver/multiple_shooting.h"

#include <gtest/gtest.h>

#include <Eigen/SVD>

#include "nauplius/hamiltonian/normal_flow.h"
#include "nauplius/shooting/problem/node_guesses.h"
#include "nauplius/shooting/solver/extremal.h"
#include "tests/shooting/reference_extremals.h"

namespace nauplius::shooting {
namespace {

using testing::FindReference;
using testing::LoadReferenceExtremals;
using testing::Perturb;

TEST(MultipleShootingTest, ConvergesBackToEveryReferenceExtremal) {
  // Issue target: from a guess within 1e-3, the same energy to 1e-8 relative.
  for (const auto& reference : LoadReferenceExtremals()) {
    ShootingProblem problem{BoundaryConditions::Parse(reference.bc)};
    Nodes guess = NodesFromTrajectory(problem, reference.times, reference.states, true);
    Perturb(guess, 1e-3, 7);
    const Extremal extremal = SolveExtremal(problem, guess);
    EXPECT_TRUE(extremal.converged())
        << reference.name << ": " << extremal.verification.unmet.front().message;
    EXPECT_NEAR(extremal.energy(), reference.energy, 1e-8 * reference.energy) << reference.name;
    EXPECT_LE(extremal.verification.residual, kVerifiedResidual);
  }
}

TEST(MultipleShootingTest, RowAAndElasticaMatchPeerEnergies) {
  // docs/model.md §8: row (a) 3.86826 (three peer methods), elastica 45.12655 (to the digits
  // given).
  for (const auto& [name, peer, digits] :
       {std::tuple{"a", 3.86826, 1e-5}, std::tuple{"elastica", 45.12655, 1e-5}}) {
    const auto reference = FindReference(name);
    ShootingProblem problem{BoundaryConditions::Parse(reference.bc)};
    Nodes guess = NodesFromTrajectory(problem, reference.times, reference.states, true);
    Perturb(guess, 1e-3, 11);
    const Extremal extremal = SolveExtremal(problem, guess);
    ASSERT_TRUE(extremal.converged()) << name;
    EXPECT_NEAR(extremal.energy(), peer, digits) << name;
  }
}

TEST(MultipleShootingTest, NullSpaceOfShootingJacobianIsTheSymmetryGroup) {
  // The symmetry analysis (ContinuousSymmetries, time shift) predicts the kernel of the
  // ungauged shooting Jacobian at a solution; check it numerically at each reference.
  hamiltonian::FlowOptions tight;
  tight.integrator.rtol = 1e-12;
  tight.integrator.atol = 1e-14;
  hamiltonian::NormalFlow flow(core::SwimmerModel{2}, tight);
  for (const auto& reference : LoadReferenceExtremals()) {
    const int K = static_cast<int>(reference.times.size()) - 1;
    ShootingProblem problem{BoundaryConditions::Parse(reference.bc), reference.times.back(), K};
    const int n = 10 * (K + 1);
    Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(10 * K + 10, n);
    for (int k = 0; k < K; ++k) {
      Eigen::VectorXd z = reference.states[k];
      Eigen::MatrixXd stm;
      ASSERT_TRUE(flow.Propagate(reference.times[k], reference.times[k + 1], z, &stm).ok());
      jacobian.block(10 * k, 10 * k, 10, 10) = -stm;
      jacobian.block(10 * k, 10 * (k + 1), 10, 10).setIdentity();
    }
    const BoundarySystem system = problem.bc.System();
    jacobian.block(10 * K, 0, 10, 10) = system.start;
    jacobian.block(10 * K, 10 * K, 10, 10) = system.end;
    const Eigen::VectorXd sigma = Eigen::JacobiSVD<Eigen::MatrixXd>(jacobian).singularValues();
    int kernel = 0;
    for (Eigen::Index i = 0; i < sigma.size(); ++i) kernel += sigma[i] < 1e-9 * sigma[0];
    const int predicted = static_cast<int>(ContinuousSymmetries(problem.bc).size()) +
                          (problem.bc.has_time_shift_symmetry() ? 1 : 0);
    EXPECT_EQ(kernel, predicted) << reference.name;
    // The predicted generators are in the kernel: J·g ≈ 0.
    for (const Symmetry& s : ContinuousSymmetries(problem.bc)) {
      Nodes moved(10, K + 1), base(10, K + 1);
      for (int k = 0; k <= K; ++k) base.col(k) = reference.states[k];
      moved = base;
      ApplySymmetry(s, 1e-6, moved);
      const Eigen::Map<const Eigen::VectorXd> a(base.data(), n), b(moved.data(), n);
      EXPECT_LE((jacobian * (b - a)).norm(), 1e-9 * (b - a).norm() * sigma[0]) << reference.name;
    }
  }
}

struct Family {
  std::string from;  // reference extremal the first guess comes from
  std::string bc;
};

class FamilyTest : public ::testing::TestWithParam<Family> {};

TEST_P(FamilyTest, ConvergesAtTwoResolutionsToTheSameExtremal) {
  const auto reference = FindReference(GetParam().from);
  ShootingProblem coarse{BoundaryConditions::Parse(GetParam().bc), 2 * std::numbers::pi, 10};
  ExtremalOptions options;
  options.shooting.max_iterations = 200;
  const Extremal first = SolveExtremal(
      coarse, NodesFromTrajectory(coarse, reference.times, reference.states, true), options);
  ASSERT_TRUE(first.converged()) << GetParam().bc << ": "
                                 << first.verification.unmet.front().message;
  // Re-find it with K = 20 from a 1e-3 perturbation of the K = 10 solution.
  ShootingProblem fine = coarse;
  fine.segments = 20;
  std::vector<double> times;
  std::vector<Eigen::Matrix<double, 10, 1>> states;
  for (int k = 0; k <= coarse.segments; ++k) {
    times.push_back(coarse.node_time(k));
    states.push_back(first.nodes.col(k));
  }
  Nodes guess = NodesFromTrajectory(fine, times, states, true);
  Perturb(guess, 1e-3, 3);
  const Extremal second = SolveExtremal(fine, guess, options);
  ASSERT_TRUE(second.converged()) << GetParam().bc;
  EXPECT_NEAR(second.energy(), first.energy(), 1e-8 * first.energy()) << GetParam().bc;
}

// Stroke and no-stroke problems with φ(0) fixed, φ(T) fixed, φ coupled with and without an
// offset, and other components fixed or coupled.
INSTANTIATE_TEST_SUITE_P(
    BoundaryConditionFamilies, FamilyTest,
    ::testing::Values(Family{"a", "x(T)=0.1, y(T)=0.1, stroke, phi(T)=0"},
                      Family{"a", "x(T)=0.1, y(T)=0.1, stroke, phi(T)=phi(0)"},
                      Family{"a", "x(T)=0.1, y(T)=0.1, stroke, phi(T)=phi(0)+0.2"},
                      Family{"elastica", "x(T)=0.1, y(T)=0.5, stroke, phi(0)=2.3, phi(T)=2.3"},
                      Family{"j", "x(T)=0, y(T)=0.5, phi(0)=0"},
                      Family{"j", "x(T)=0, y(T)=0.5, phi(0)=0, phi(T)=0.3"},
                      Family{"j", "x(T)=0.2, y(T)=0.5, phi(T)=phi(0)+0.3"},
                      Family{"d", "x(T)=0.8, y(T)=0.8, phi(0)=0, phi(T)=0"},
                      Family{"j", "x(T)=0, y(T)=0.5, theta1(0)=1, theta2(0)=4"},
                      Family{"j", "x(T)=0, y(T)=0.5, theta1(T)=theta1(0)+0.2"}),
    [](const ::testing::TestParamInfo<Family>& info) {
      return "Family" + std::to_string(info.index);
    });

TEST(MultipleShootingTest, RowDFitsTheBoxAfterBodyLabelShift) {
  // docs/model.md §8: row (d) lies inside the box after a body-label shift.
  const auto reference = FindReference("d");
  ShootingProblem problem{BoundaryConditions::Parse(reference.bc)};
  ExtremalOptions options;
  options.verification.require_box = true;
  const Extremal extremal = SolveExtremal(
      problem, NodesFromTrajectory(problem, reference.times, reference.states, true), options);
  ASSERT_TRUE(extremal.converged()) << extremal.verification.unmet.front().message;
  EXPECT_LE(extremal.verification.box_violation, kBoxTolerance);
  EXPECT_TRUE(extremal.box_shift.any());
}

TEST(VerificationTest, DetectsPerturbedNodesAndBoxViolations) {
  const auto reference = FindReference("j");
  ShootingProblem problem{BoundaryConditions::Parse(reference.bc)};
  const Extremal solved =
      SolveExtremal(problem, NodesFromTrajectory(problem, reference.times, reference.states, true));
  ASSERT_TRUE(solved.converged());
  Nodes broken = solved.nodes;
  broken(8, 7) += 1e-6;  // p_theta1 at node 7
  const Verification v = VerifyExtremal(problem, broken);
  EXPECT_FALSE(v.converged);
  EXPECT_GT(v.residual, kVerifiedResidual);
  EXPECT_NE(v.worst_equation.find("z9"), std::string::npos) << v.worst_equation;
  // The unconstrained rotation extremal leaves the box: with the box required it fails.
  const auto rotation = FindReference("rotation_unconstrained");
  ShootingProblem rp{BoundaryConditions::Parse(rotation.bc), rotation.times.back(), 1};
  Nodes nodes(10, 2);
  nodes.col(0) = rotation.states[0];
  nodes.col(1) = rotation.states[1];
  VerificationOptions with_box;
  with_box.require_box = true;
  const Verification boxed = VerifyExtremal(rp, nodes, with_box);
  EXPECT_LE(boxed.residual, kVerifiedResidual);
  EXPECT_GT(boxed.box_violation, 1.0);
  EXPECT_FALSE(boxed.converged);
}

TEST(MultipleShootingTest, RejectsBadSizes) {
  ShootingProblem problem{BoundaryConditions::Parse("x(T)=1")};
  Nodes nodes = Nodes::Zero(10, 3);
  EXPECT_THROW(SolveShooting(problem, nodes), std::invalid_argument);
  problem.horizon = -1.0;
  EXPECT_THROW(problem.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace nauplius::shooting
