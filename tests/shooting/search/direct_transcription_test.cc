// The direct stage of the global search: exact derivatives against finite differences, the
// RK4 pose against an independent integration (CVODES, hamiltonian/prescribed_stroke.h), the
// rotation problem's closed form E = 9Δφ²/(4π) (docs/model.md §8), and the costate fit against an
// independently computed extremal (tests/data/reference).
#include "nauplius/shooting/search/direct_transcription.h"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "nauplius/hamiltonian/prescribed_stroke.h"
#include "nauplius/shooting/problem/node_guesses.h"
#include "tests/shooting/reference_extremals.h"

namespace nauplius::shooting {
namespace {

constexpr double kPi = std::numbers::pi;

Eigen::VectorXd RandomUnknowns(int intervals, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> wiggle(-0.3, 0.3);
  Eigen::VectorXd v(2 * (intervals + 1) + 3);
  for (int k = 0; k <= intervals; ++k) {
    const double s = 2 * kPi * k / intervals;
    v[2 * k] = 1.5 + std::cos(s) + wiggle(rng);
    v[2 * k + 1] = 4.5 + 0.7 * std::sin(s) + wiggle(rng);
  }
  v.tail<3>() << 0.1, -0.2, 0.4;
  return v;
}

TEST(DirectTranscriptionTest, FinalPoseDerivativesMatchFiniteDifferences) {
  // Central differences with h = 1e-5: truncation ~1e-10, rounding ~1e-11; bounds 1e-8
  // (Jacobian) and 1e-6 (Hessian, a difference of Jacobians).
  const int n = 12;
  const double horizon = 2 * kPi;
  const Eigen::VectorXd v = RandomUnknowns(n, 1);
  const Eigen::Vector3d nu(0.7, -1.3, 2.1);
  const FinalPoseDerivatives d = FinalPoseWithDerivatives(v, horizon, nu);
  const double h = 1e-5;
  for (int j = 0; j < v.size(); ++j) {
    Eigen::VectorXd vp = v, vm = v;
    vp[j] += h;
    vm[j] -= h;
    const FinalPoseDerivatives dp = FinalPoseWithDerivatives(vp, horizon, nu);
    const FinalPoseDerivatives dm = FinalPoseWithDerivatives(vm, horizon, nu);
    const Eigen::Vector3d column = (dp.pose - dm.pose) / (2 * h);
    EXPECT_LE((column - d.jacobian.col(j)).cwiseAbs().maxCoeff(), 1e-8) << "column " << j;
    const Eigen::VectorXd hessian_column =
        (nu.transpose() * (dp.jacobian - dm.jacobian)).transpose() / (2 * h);
    EXPECT_LE((hessian_column - d.hessian.col(j)).cwiseAbs().maxCoeff(), 1e-6) << "column " << j;
  }
}

TEST(DirectTranscriptionTest, PoseAgreesWithIndependentIntegration) {
  // The same piecewise-linear legs through CVODES at rtol 1e-12: RK4 with 400 intervals has an
  // error ~h⁴ ≈ 6e-8 (h = 2π/400); bound 1e-6.
  const int n = 400;
  Eigen::MatrixXd theta(2, n + 1);
  for (int k = 0; k <= n; ++k) {
    const double s = 2 * kPi * k / n;
    theta.col(k) << 1.5 + std::cos(2 * s), 4.5 + 0.7 * std::sin(2 * s);
  }
  const Eigen::Vector3d pose0(0.0, 0.0, 0.3);
  const Eigen::MatrixXd pose = IntegratePose(theta, pose0, 2 * kPi);
  hamiltonian::LegPath path;
  path.times = Eigen::VectorXd::LinSpaced(n + 1, 0.0, 2 * kPi);
  path.angles = theta.transpose();
  hamiltonian::IntegratorOptions tight;
  tight.rtol = 1e-12;
  tight.atol = 1e-14;
  const hamiltonian::StrokeResult exact =
      hamiltonian::SimulateStroke(core::SwimmerModel{2}, path, pose0, tight);
  ASSERT_TRUE(exact.status.ok());
  EXPECT_LE((pose.col(n) - exact.q_final.head<3>()).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(DirectTranscriptionTest, RotationProblemHasClosedFormOptimum) {
  // φ(0) = 0, φ(T) = v, legs free: both legs move together along θ2 = θ1 + π at constant
  // speed; E = 9v²/(4π) for T = 2π, which the discretization reproduces exactly.
  for (double v : {0.5, 1.7}) {
    ShootingProblem problem{BoundaryConditions::Parse("phi(0)=0, phi(T)=" + std::to_string(v))};
    const int n = 30;
    Eigen::MatrixXd theta(2, n + 1);
    for (int k = 0; k <= n; ++k) theta.col(k) << 1.0 + 0.02 * k, 4.0 + 0.01 * k;
    const DirectSolution d = SolveDirect(problem, theta, Eigen::Vector3d::Zero(), DirectOptions{n});
    ASSERT_TRUE(d.converged) << "violation " << d.constraint_violation << " optimality "
                             << d.optimality;
    EXPECT_NEAR(d.energy, 9 * v * v / (4 * kPi), 1e-8) << v;
    EXPECT_NEAR(d.q(2, n), v, 1e-8);
  }
}

// With the box (docs/box.md §B8): a rotation that fits along the diagonal inside the box keeps
// the closed-form energy 9v²/(4π); one that does not fit (v = π needs 3π/2 of travel per leg
// along the diagonal, the box allows π) is either solved inside the box, above the
// unconstrained energy, or reported infeasible — never "converged" outside the box. Before
// the penalty formulation the active-set QP read an empty matrix on this problem (UB; a
// segfault in Release, seen from the global search's straight-line candidates at N = 60).
TEST(DirectTranscriptionTest, BoxedRotationStaysInsideTheBoxOrSaysItFailed) {
  const int n = 40;
  DirectOptions options{n};
  options.box = true;
  options.max_iterations = 100;
  for (double v : {1.0, kPi}) {
    ShootingProblem problem{BoundaryConditions::Parse("phi(0)=0, phi(T)=" + std::to_string(v))};
    for (double slope : {-0.02, 0.02}) {
      Eigen::MatrixXd theta(2, n + 1);
      for (int k = 0; k <= n; ++k) theta.col(k) << 2.3 + slope * k, 5.4 + slope * k;
      const DirectSolution d = SolveDirect(problem, theta, Eigen::Vector3d::Zero(), options);
      const double unconstrained = 9 * v * v / (4 * kPi);
      // From the start already heading down the diagonal the fitting rotation converges; from
      // the other (measured: stalls at a face after 100 iterations, optimality 2.8) it need
      // not, but must then not claim convergence outside the box.
      if (v == 1.0 && slope < 0.0) {
        ASSERT_TRUE(d.converged) << DirectTerminationName(d.termination) << " violation "
                                 << d.constraint_violation << " optimality " << d.optimality
                                 << " E " << d.energy << " slope " << slope;
        EXPECT_NEAR(d.energy, unconstrained, 1e-6);
      }
      if (!d.feasible) continue;
      for (int k = 0; k <= n; ++k) {
        EXPECT_GE(d.q(3, k), -1e-4);
        EXPECT_LE(d.q(3, k), kPi + 1e-4);
        EXPECT_GE(d.q(4, k), kPi - 1e-4);
        EXPECT_LE(d.q(4, k), 2 * kPi + 1e-4);
      }
      EXPECT_GE(d.energy, unconstrained * (1 - 1e-6));
      EXPECT_NEAR(d.q(2, n), v, 1e-6);
    }
  }
}

TEST(DirectTranscriptionTest, CostateFitApproachesIndependentExtremal) {
  // Row (j) of docs/model.md §8: the direct path on a fine grid and its fitted costate against the
  // prototype's extremal (tests/data/reference, p0 is invariant under the body-label shift).
  const auto reference = testing::FindReference("j");
  ShootingProblem problem{BoundaryConditions::Parse(reference.bc)};
  const int n = 120;
  Eigen::MatrixXd theta(2, n + 1);
  // Start from the reference's leg angles (selects the basin; the fit itself is independent).
  const Nodes coarse = NodesFromTrajectory(ShootingProblem{problem.bc, problem.horizon, n},
                                           reference.times, reference.states, true);
  theta = coarse.middleRows(3, 2);
  const DirectSolution d = SolveDirect(problem, theta, coarse.col(0).head<3>(), DirectOptions{n});
  ASSERT_TRUE(d.converged);
  EXPECT_NEAR(d.energy, reference.energy, 2e-3 * reference.energy);  // O(h²) discretization
  double fit = 0.0;
  const Nodes nodes = EstimateShootingNodes(problem, d, &fit);
  EXPECT_LT(fit, 1e-2);
  const Eigen::VectorXd p_reference = reference.states.front().tail(5);
  EXPECT_LE((nodes.col(0).tail(5) - p_reference).cwiseAbs().maxCoeff(),
            2e-2 * p_reference.cwiseAbs().maxCoeff());
}

}  // namespace
}  // namespace nauplius::shooting
