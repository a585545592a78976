// docs/model.md §4: det[F1..F5], growth vectors on the regular set, S1 and S2, and every identity
// and independence claim the paper makes on S1 and S2.
#include "nauplius/core/growth_vector.h"

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <numbers>
#include <random>

#include "nauplius/core/lie_brackets.h"

namespace nauplius::core {
namespace {

constexpr double kPi = std::numbers::pi;
const double kS1Offset = 2.0 * std::atan(2.0);

Eigen::VectorXd State(double phi, double theta1, double theta2) {
  Eigen::VectorXd q(5);
  q << 0.4, -1.1, phi, theta1, theta2;
  return q;
}

double SmallestSingularValue(const Eigen::MatrixXd& columns) {
  return Eigen::JacobiSVD<Eigen::MatrixXd>(columns).singularValues().minCoeff();
}

TEST(GrowthVectorTest, S1AngleIsTwiceArctanTwo) {
  // docs/model.md (4.4); the constant is written out because std::atan is not constexpr.
  EXPECT_NEAR(kS1Angle, 2.0 * std::atan(2.0), 4e-16);
}

TEST(GrowthVectorTest, DeterminantOverPaperFactorDependsOnPsiAloneAndIsNonzero) {
  const SwimmerModel model;
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> angle(-kPi, 3 * kPi);
  std::vector<double> kappa;  // ratio · (cos ψ − 3)³
  for (int i = 1; i < 60; ++i) {
    const double psi = -2 * kPi + 4 * kPi * i / 60.0 + 0.01;
    const double factor = PaperDeterminantFactor(psi);
    if (std::abs(factor) < 1e-3) continue;  // near S1 ∪ S2 the ratio is 0/0
    double first = 0.0;
    for (int trial = 0; trial < 5; ++trial) {
      const double phi = angle(rng), theta1 = angle(rng);
      const double ratio = FrameDeterminant(model, State(phi, theta1, theta1 - psi)) / factor;
      if (trial == 0) first = ratio;
      EXPECT_NEAR(ratio, first, 1e-10 * std::abs(first)) << "psi " << psi;
    }
    EXPECT_GT(std::abs(first), 1e-6);
    kappa.push_back(first * std::pow(std::cos(psi) - 3.0, 3));
  }
  // Finding reported in docs/results.md: the nonzero factor is κ/(cos ψ − 3)³ with κ constant.
  for (double k : kappa) EXPECT_NEAR(k, kappa.front(), 1e-10 * std::abs(kappa.front()));
  // … and κ = −1/648 exactly (docs/model.md (4.3); docs/results.md).
  EXPECT_NEAR(kappa.front(), -1.0 / 648.0, 1e-12);
}

TEST(GrowthVectorTest, DeterminantVanishesExactlyOnSingularSets) {
  const SwimmerModel model;
  for (double psi : {0.0, kS1Offset, -kS1Offset, 2 * kPi + kS1Offset}) {
    EXPECT_LE(std::abs(FrameDeterminant(model, State(0.3, 1.0, 1.0 - psi))), 1e-15) << psi;
  }
}

TEST(GrowthVectorTest, GrowthVectorsAtRegularS1AndS2Points) {
  const SwimmerModel model;
  std::mt19937 rng(29);
  std::uniform_real_distribution<double> angle(-kPi, 3 * kPi);
  std::uniform_int_distribution<int> wrap(-2, 2);
  for (int trial = 0; trial < 40; ++trial) {
    const double phi = angle(rng), theta1 = angle(rng);
    const double k = 2 * kPi * wrap(rng);
    const GrowthVector regular = SmallGrowthVector(model, State(phi, theta1, angle(rng)));
    EXPECT_EQ(regular.dims, (std::vector<int>{2, 3, 5}));
    for (double sign : {1.0, -1.0}) {
      const GrowthVector s1 =
          SmallGrowthVector(model, State(phi, theta1, theta1 - sign * kS1Offset + k));
      EXPECT_EQ(s1.dims, (std::vector<int>{2, 3, 4, 5}));
      EXPECT_EQ(ClassifyByGrowth(s1), SingularSet::kS1);
    }
    const GrowthVector s2 = SmallGrowthVector(model, State(phi, theta1, theta1 + k));
    EXPECT_EQ(s2.dims, (std::vector<int>{2, 2, 3, 4, 5}));
    EXPECT_EQ(ClassifyByGrowth(s2), SingularSet::kS2);
    EXPECT_TRUE(s2.full_rank);
    EXPECT_EQ(s2.degree_of_nonholonomy(), 5);
  }
}

TEST(GrowthVectorTest, RankClassificationAgreesWithPaperAngleTest) {
  const SwimmerModel model;
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> angle(-kPi, 3 * kPi);
  for (int trial = 0; trial < 300; ++trial) {
    const double theta1 = angle(rng), theta2 = angle(rng);
    const SingularSet by_rank =
        ClassifyByGrowth(SmallGrowthVector(model, State(0.2, theta1, theta2)));
    EXPECT_EQ(by_rank, ClassifyByAngle(theta1 - theta2, 1e-8));
  }
}

TEST(GrowthVectorTest, IdentitiesAndIndependenceOnS1) {
  // docs/model.md §4: on S1, F4 = −F5 and F1, F2, F3, F4, F6 are independent.
  const SwimmerModel model;
  std::mt19937 rng(37);
  std::uniform_real_distribution<double> angle(-kPi, 3 * kPi);
  for (int trial = 0; trial < 30; ++trial) {
    const double theta1 = angle(rng), sign = trial % 2 ? 1.0 : -1.0;
    const auto f = PaperFields(model, State(angle(rng), theta1, theta1 - sign * kS1Offset));
    EXPECT_LE((f.col(3) + f.col(4)).cwiseAbs().maxCoeff(), 1e-13);
    Eigen::MatrixXd frame(5, 5);
    frame << f.col(0), f.col(1), f.col(2), f.col(3), f.col(5);
    EXPECT_GT(SmallestSingularValue(frame), 1e-3);
    EXPECT_LE(SmallestSingularValue(f.leftCols<5>()), 1e-14);  // F1..F5 dependent
  }
}

TEST(GrowthVectorTest, IdentitiesAndIndependenceOnS2) {
  // docs/model.md §4: on S2, F3 = F7 = F8 = 0, F4 = −F5, F6 = −F9; F1, F2, F4, F6, F10 independent.
  const SwimmerModel model;
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> angle(-kPi, 3 * kPi);
  for (int trial = 0; trial < 30; ++trial) {
    const double theta1 = angle(rng);
    const auto f = PaperFields(model, State(angle(rng), theta1, theta1 + 2 * kPi * (trial % 3)));
    EXPECT_LE(f.col(2).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LE(f.col(6).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LE(f.col(7).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LE((f.col(3) + f.col(4)).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LE((f.col(5) + f.col(8)).cwiseAbs().maxCoeff(), 1e-14);
    Eigen::MatrixXd frame(5, 5);
    frame << f.col(0), f.col(1), f.col(3), f.col(5), f.col(9);
    EXPECT_GT(SmallestSingularValue(frame), 1e-3);
  }
}

TEST(GrowthVectorTest, RegularPointsHaveIndependentFirstFiveFields) {
  const SwimmerModel model;
  const auto f = PaperFields(model, State(0.0, 0.5, 2.0));
  EXPECT_GT(SmallestSingularValue(f.leftCols<5>()), 1e-4);
}

TEST(GrowthVectorTest, ManyLegModelsAreBracketGenerating) {
  for (int legs : {1, 4, 6}) {
    const SwimmerModel model = DefaultModel(legs);
    const Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(model.state_dim(), 0.2, 5.1);
    const GrowthVector g = SmallGrowthVector(model, q);
    EXPECT_EQ(g.dims.front(), legs);
    // One leg: a single field generates nothing; n ≥ 2 legs reach full rank.
    EXPECT_EQ(g.full_rank, legs >= 2) << legs;
  }
}

}  // namespace
}  // namespace nauplius::core
