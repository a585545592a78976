// The M⁻¹K construction of the control fields against the paper's closed forms (docs/model.md §2),
// a direct Eigen solve of M w = K, the symmetries of §2, and finite differences of the AD
// Jacobians.
#include "nauplius/core/swimmer_model.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <random>

#include "nauplius/core/closed_form_fields.h"
#include "nauplius/core/dual.h"

namespace nauplius::core {
namespace {

constexpr double kPi = std::numbers::pi;

Eigen::VectorXd RandomState(std::mt19937& rng, int legs) {
  std::uniform_real_distribution<double> angle(-2 * kPi, 4 * kPi), position(-3.0, 3.0);
  Eigen::VectorXd q(3 + legs);
  q[kX] = position(rng);
  q[kY] = position(rng);
  for (int i = 2; i < 3 + legs; ++i) q[i] = angle(rng);
  return q;
}

TEST(SwimmerModelTest, TwoLegFieldsMatchPaperClosedFormAt1000States) {
  // docs/model.md §2: closed forms vs M⁻¹K, both in double: agreement to rounding (≤ 1e-13).
  std::mt19937 rng(20261212);
  const SwimmerModel model;
  double worst = 0.0;
  for (int trial = 0; trial < 1000; ++trial) {
    const Eigen::VectorXd q = RandomState(rng, 2);
    const Eigen::MatrixXd fields = ControlFields(model, q);
    const Eigen::Matrix<double, 5, 2> closed = ClosedFormTwoLegFields(q);
    worst = std::max(worst, (fields - closed).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, 1e-13);
}

TEST(SwimmerModelTest, OneLegMatchesClosedForm) {
  std::mt19937 rng(7);
  const SwimmerModel model{1};
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd q = RandomState(rng, 1);
    const Eigen::MatrixXd fields = ControlFields(model, q);
    const Eigen::Vector3d expected = ClosedFormOneLegVelocity(q[kPhi], q[ThetaIndex(0)]);
    EXPECT_LE((fields.col(0).head<3>() - expected).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_EQ(fields(3, 0), 1.0);
  }
}

TEST(SwimmerModelTest, AdjugateSolveMatchesDenseSolveForManyLegs) {
  // w_i = M⁻¹K_i by the adjugate vs Eigen's LDLᵀ on the same M, K, for n = 1..6.
  std::mt19937 rng(11);
  for (int legs : {1, 2, 3, 4, 6}) {
    const SwimmerModel model = DefaultModel(legs);
    for (int trial = 0; trial < 100; ++trial) {
      const Eigen::VectorXd q = RandomState(rng, legs);
      const Eigen::Matrix3d m = ResistanceMatrix(model, q);
      ASSERT_EQ(m.llt().info(), Eigen::Success);  // M is symmetric positive definite
      const Eigen::MatrixXd w = m.ldlt().solve(ForcingVectors(model, q));
      const Eigen::MatrixXd fields = ControlFields(model, q);
      EXPECT_LE((fields.topRows<3>() - w).cwiseAbs().maxCoeff(), 1e-13) << "legs " << legs;
      EXPECT_TRUE(fields.bottomRows(legs).isIdentity(0.0));
    }
  }
}

TEST(SwimmerModelTest, FieldsIgnorePositionAndAreRotationEquivariant) {
  // Rotating the body by τ rotates (ẋ, ẏ) by τ and leaves φ̇, θ̇ unchanged (docs/model.md §2).
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> shift(-5.0, 5.0);
  const SwimmerModel model;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::VectorXd q = RandomState(rng, 2);
    Eigen::VectorXd moved = q;
    moved[kX] += shift(rng);
    moved[kY] += shift(rng);
    EXPECT_LE((ControlFields(model, q) - ControlFields(model, moved)).cwiseAbs().maxCoeff(), 0.0);

    const double tau = shift(rng);
    Eigen::VectorXd rotated = q;
    rotated[kPhi] += tau;
    const Eigen::MatrixXd f = ControlFields(model, q), g = ControlFields(model, rotated);
    const Eigen::Matrix2d r = Eigen::Rotation2Dd(tau).toRotationMatrix();
    EXPECT_LE((g.topRows<2>() - r * f.topRows<2>()).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LE((g.bottomRows<3>() - f.bottomRows<3>()).cwiseAbs().maxCoeff(), 1e-14);
  }
}

TEST(SwimmerModelTest, LegExchangeAndBodyLabelShift) {
  // F2(φ, θ1, θ2) = F1(φ, θ2, θ1) in (x, y, φ); F invariant under (φ+c, θ1−c, θ2−c).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> shift(-5.0, 5.0);
  const SwimmerModel model;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::VectorXd q = RandomState(rng, 2);
    Eigen::VectorXd swapped = q;
    std::swap(swapped[3], swapped[4]);
    const Eigen::MatrixXd f = ControlFields(model, q), g = ControlFields(model, swapped);
    EXPECT_LE((f.col(1).head<3>() - g.col(0).head<3>()).cwiseAbs().maxCoeff(), 1e-15);

    const double c = shift(rng);
    Eigen::VectorXd shifted = q;
    shifted[kPhi] += c;
    shifted[3] -= c;
    shifted[4] -= c;
    EXPECT_LE((ControlFields(model, shifted) - f).cwiseAbs().maxCoeff(), 1e-14);
  }
}

TEST(SwimmerModelTest, DiagonalMotionRotatesWithoutDisplacement) {
  // docs/model.md §7: on θ2 = θ1 + π with u1 = u2, φ̇ = −(u1+u2)/3 and (ẋ, ẏ) = 0.
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> angle(0.0, kPi);
  const SwimmerModel model;
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::VectorXd q(5);
    q << 0.0, 0.0, angle(rng), angle(rng), 0.0;
    q[4] = q[3] + kPi;
    const Eigen::VectorXd v = ControlFields(model, q).rowwise().sum();
    EXPECT_LE(std::abs(v[kX]) + std::abs(v[kY]), 1e-15);
    EXPECT_NEAR(v[kPhi], -2.0 / 3.0, 1e-15);
  }
}

TEST(SwimmerModelTest, DualJacobianMatchesCentralDifferences) {
  // Step h = 1e-5: truncation ~ h²|F'''|/6 ≈ 1e-11, rounding ~ 1e-16/h ≈ 1e-11; bound 1e-9.
  std::mt19937 rng(13);
  using D = Dual<double, 7>;
  for (int legs : {2, 4}) {
    const SwimmerModel model = DefaultModel(legs);
    const int dim = model.state_dim();
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::VectorXd q = RandomState(rng, legs);
      for (int leg = 0; leg < legs; ++leg) {
        std::array<D, kMaxStateDim> qd, fd;
        for (int i = 0; i < dim; ++i) qd[i] = D::Variable(q[i], i);
        ControlField(model, leg, qd.data(), fd.data());
        for (int j = 0; j < dim; ++j) {
          const double h = 1e-5;
          Eigen::VectorXd qp = q, qm = q;
          qp[j] += h;
          qm[j] -= h;
          const Eigen::VectorXd fd_column =
              (ControlFields(model, qp).col(leg) - ControlFields(model, qm).col(leg)) / (2 * h);
          for (int i = 0; i < dim; ++i) EXPECT_NEAR(fd[i].d[j], fd_column[i], 1e-9);
        }
      }
    }
  }
}

TEST(SwimmerModelTest, RejectsBadModelsAndSizes) {
  EXPECT_THROW(ControlFields(SwimmerModel{0}, Eigen::VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_THROW(ControlFields(SwimmerModel{2}, Eigen::VectorXd::Zero(4)), std::invalid_argument);
  try {
    ControlFields(SwimmerModel{2}, Eigen::VectorXd::Zero(6));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("5 components"), std::string::npos) << e.what();
  }
}

// docs/model.md §10: with n aligned legs M(α) has the Schur complement M33 − n/2, so M is
// singular at M33 = n/2 and indefinite below; the paper's 2 is admissible for n ≤ 3 only.
TEST(SwimmerModelTest, ResistanceIsPositiveDefiniteExactlyAboveHalfTheLegCount) {
  for (int legs = 1; legs <= kMaxLegs; ++legs) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(3 + legs);
    q.tail(legs).setConstant(0.7);  // aligned legs
    SwimmerModel at_bound{legs, 0.5 * legs};
    EXPECT_THROW(ValidateModel(at_bound), std::invalid_argument) << legs;
    SwimmerModel above{legs, 0.5 * legs + 1e-3};
    EXPECT_NO_THROW(ValidateModel(above));
    const Eigen::Matrix3d m = ResistanceMatrix(above, q);
    const double schur_determinant = 1e-3 * m.topLeftCorner<2, 2>().determinant();
    EXPECT_NEAR(m.determinant(), schur_determinant, 1e-9) << legs;
    const SwimmerModel model = DefaultModel(legs);
    EXPECT_EQ(model.rotational_resistance, legs <= 3 ? 2.0 : 2.0 * legs / 3.0);
    EXPECT_EQ(ResistanceMatrix(model, q).llt().info(), Eigen::Success) << legs;
  }
  EXPECT_THROW(ValidateModel(SwimmerModel{4, kRotationalResistance}), std::invalid_argument);
  EXPECT_EQ(DerivedRotationalResistance(3), kRotationalResistance);
}

}  // namespace
}  // namespace nauplius::core
