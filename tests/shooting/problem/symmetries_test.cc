// FitToBox (docs/methods.md §M2): exact symmetry shifts — body-label shift θ − c (with φ + c)
// when φ is free, 2π turns of each leg always — that move a leg path into the box when some
// shift can; the distances are checked on the shifted samples themselves.
#include "nauplius/shooting/problem/symmetries.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "nauplius/core/leg_box.h"

namespace nauplius::shooting {
namespace {

constexpr double kPi = std::numbers::pi;

std::vector<Eigen::Vector2d> Circle(const Eigen::Vector2d& centre, double radius) {
  std::vector<Eigen::Vector2d> samples;
  for (int k = 0; k < 64; ++k) {
    const double a = 2 * kPi * k / 64;
    samples.push_back(centre + radius * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  return samples;
}

double WorstDistance(const std::vector<Eigen::Vector2d>& samples) {
  double worst = 0.0;
  for (const auto& s : samples) worst = std::max(worst, core::LegBoxDistance(s));
  return worst;
}

TEST(FitToBoxTest, BodyLabelShiftMovesAFreePhiPathInside) {
  const BoundaryConditions bc = BoundaryConditions::Parse("x(T)=0.1, y(T)=0.1, stroke");
  const auto samples = Circle(Eigen::Vector2d(kPi / 2 + 2.0, 3 * kPi / 2 + 2.0), 0.5);
  ASSERT_GT(WorstDistance(samples), 0.1);
  const BoxShift shift = FitToBox(bc, samples);
  EXPECT_TRUE(shift.any());
  EXPECT_EQ(BoxDistanceAfter(shift, samples), 0.0);
}

TEST(FitToBoxTest, TwoPiTurnsAreUsedWhenPhiIsFixed) {
  const BoundaryConditions bc =
      BoundaryConditions::Parse("x(T)=0.1, y(T)=0.1, phi(0)=0, phi(T)=0, stroke");
  const auto samples = Circle(Eigen::Vector2d(kPi / 2 + 2 * kPi, 3 * kPi / 2 - 2 * kPi), 0.5);
  const BoxShift shift = FitToBox(bc, samples);
  EXPECT_EQ(shift.turns[0], -1);
  EXPECT_EQ(shift.turns[1], 1);
  EXPECT_EQ(BoxDistanceAfter(shift, samples), 0.0);
}

TEST(FitToBoxTest, APathTooLargeForTheBoxStaysOutside) {
  const BoundaryConditions bc = BoundaryConditions::Parse("x(T)=0.1, y(T)=0.1, stroke");
  const auto samples = Circle(Eigen::Vector2d(kPi / 2, 3 * kPi / 2), 2.0);  // the box is π wide
  const BoxShift shift = FitToBox(bc, samples);
  EXPECT_GT(BoxDistanceAfter(shift, samples), 0.4);  // ≥ 2 − π/2 whatever the shift
}

}  // namespace
}  // namespace nauplius::shooting
