// The leg box of docs/model.md §1 and its distance, against elementary geometry.
#include "nauplius/core/leg_box.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace nauplius::core {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(LegBoxTest, TwoLegsIsTheRectangle) {
  EXPECT_EQ(LegBoxDistance(Eigen::Vector2d(0.5, 4.0)), 0.0);
  EXPECT_EQ(LegBoxDistance(Eigen::Vector2d(0.0, kPi)), 0.0);
  EXPECT_EQ(LegBoxDistance(Eigen::Vector2d(kPi, 2 * kPi)), 0.0);
  EXPECT_NEAR(LegBoxDistance(Eigen::Vector2d(-0.3, 4.0)), 0.3, 1e-15);
  EXPECT_NEAR(LegBoxDistance(Eigen::Vector2d(1.0, 2 * kPi + 0.2)), 0.2, 1e-15);
  // Corner region: Euclidean distance to the corner (0, π).
  EXPECT_NEAR(LegBoxDistance(Eigen::Vector2d(-0.3, kPi - 0.4)), 0.5, 1e-15);
  EXPECT_TRUE(InLegBox(Eigen::Vector2d(1.0, 4.0)));
  EXPECT_FALSE(InLegBox(Eigen::Vector2d(1.0, 3.0)));
  EXPECT_TRUE(InLegBox(Eigen::Vector2d(1.0, kPi - 1e-12), 1e-11));
}

TEST(LegBoxTest, FourLegsRespectTheOrdering) {
  // θ1 > θ2 in the first half: the nearest ordered point is their mean.
  Eigen::Vector4d theta(2.0, 1.0, 4.0, 5.0);
  EXPECT_NEAR(LegBoxDistance(theta), std::sqrt(0.5), 1e-15);
  theta << 0.5, 1.0, 4.0, 5.0;
  EXPECT_EQ(LegBoxDistance(theta), 0.0);
  // Pooled mean outside the bounds gets clipped: (3.5, 3.3) → (π, π).
  theta << 3.5, 3.3, 4.0, 5.0;
  EXPECT_NEAR(LegBoxDistance(theta), std::hypot(3.5 - kPi, 3.3 - kPi), 1e-14);
}

}  // namespace
}  // namespace nauplius::core
