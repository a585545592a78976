// The --bc grammar of docs/cli.md and the boundary/transversality equations of docs/model.md §6,
// written out by hand for each kind of component condition.
#include "nauplius/shooting/problem/boundary_conditions.h"

#include <gtest/gtest.h>

#include <numbers>

#include "nauplius/shooting/problem/shooting_problem.h"
#include "nauplius/shooting/problem/symmetries.h"

namespace nauplius::shooting {
namespace {

constexpr double kPi = std::numbers::pi;

// The row of `system` with this label.
int Row(const BoundarySystem& system, const std::string& label) {
  for (std::size_t r = 0; r < system.labels.size(); ++r) {
    if (system.labels[r] == label) return static_cast<int>(r);
  }
  ADD_FAILURE() << "no row '" << label << "'";
  return 0;
}

TEST(BoundaryConditionsTest, RowAEquationsAndTransversality) {
  const BoundarySystem s = BoundaryConditions::Parse("x(T)=0.1, y(T)=0.1, stroke").System();
  ASSERT_EQ(s.labels.size(), 10u);
  // x: x(0) = 0 (implied), x(T) = 0.1; no transversality.
  EXPECT_EQ(s.start(Row(s, "x(0)=0 (implied)"), 0), 1.0);
  const int xT = Row(s, "x(T)=0.1");
  EXPECT_EQ(s.end(xT, 0), 1.0);
  EXPECT_DOUBLE_EQ(s.rhs[xT], 0.1);
  // phi free at both ends: p_phi(0) = 0 and p_phi(T) = 0.
  EXPECT_EQ(s.start(Row(s, "p_phi(0)=0"), 7), 1.0);
  EXPECT_EQ(s.end(Row(s, "p_phi(T)=0"), 7), 1.0);
  // stroke: theta(T) − theta(0) = 0 and p_theta(0) − p_theta(T) = 0.
  const int coupling = Row(s, "theta1(T)=theta1(0) (stroke)");
  EXPECT_EQ(s.start(coupling, 3), -1.0);
  EXPECT_EQ(s.end(coupling, 3), 1.0);
  const int transversal = Row(s, "p_theta1(T)=p_theta1(0)");
  EXPECT_EQ(s.start(transversal, 8) * s.end(transversal, 8), -1.0);
  EXPECT_EQ(std::count(s.transversality.begin(), s.transversality.end(), true), 4);
}

TEST(BoundaryConditionsTest, FixedEndsGiveCostateConditionsAtTheFreeEnd) {
  const BoundarySystem s =
      BoundaryConditions::Parse("phi(0)=0; theta1(T)=2; theta2(0)=4, theta2(T)=5").System();
  EXPECT_EQ(s.end(Row(s, "p_phi(T)=0"), 7), 1.0);       // φ(0) fixed → p_φ(T) = 0
  EXPECT_EQ(s.start(Row(s, "p_theta1(0)=0"), 8), 1.0);  // θ1(T) fixed → p_θ1(0) = 0
  EXPECT_EQ(std::count(s.transversality.begin(), s.transversality.end(), true), 2 + 2);
  // x, y: only implied starts, so p_x(T) = p_y(T) = 0.
  EXPECT_EQ(s.end(Row(s, "p_x(T)=0"), 5), 1.0);
  EXPECT_EQ(s.end(Row(s, "p_y(T)=0"), 6), 1.0);
}

TEST(BoundaryConditionsTest, CouplingsWithExpressions) {
  const auto bc =
      BoundaryConditions::Parse("phi(T) = phi(0) + 2*pi/3, theta1(0) = theta1(T) - (pi - 1)");
  const BoundarySystem s = bc.System();
  EXPECT_NEAR(s.rhs[Row(s, "phi(T) = phi(0) + 2*pi/3")], 2 * kPi / 3, 1e-15);
  // θ1(0) = θ1(T) − (π − 1) is θ1(T) − θ1(0) = π − 1.
  EXPECT_NEAR(s.rhs[Row(s, "theta1(0) = theta1(T) - (pi - 1)")], kPi - 1, 1e-15);
  EXPECT_EQ(bc.FindEquation("phi(T)"), 0);
}

TEST(BoundaryConditionsTest, CanonicalTextRoundTrips) {
  for (const char* text : {"x(T)=0.1, y(T)=0.1, stroke", "phi(0)=0, phi(T)=pi",
                           "x(T)=0.1, y(T)=0.5, phi(T)=phi(0)-0.25, stroke", "x(0)=1, y(0)=2"}) {
    const auto a = BoundaryConditions::Parse(text);
    const auto b = BoundaryConditions::Parse(a.ToText());
    const BoundarySystem sa = a.System(), sb = b.System();
    EXPECT_EQ(sa.start, sb.start) << text;
    EXPECT_EQ(sa.end, sb.end) << text;
    EXPECT_EQ(sa.rhs, sb.rhs) << text;
  }
}

TEST(BoundaryConditionsTest, SymmetriesOfTheReferenceProblems) {
  // Row (a): body-label shift only. Elastica: body-label and time shift. Rotation (φ fixed at
  // both ends, legs and position free): θ shift composed with a rotation of the plane.
  const auto a = BoundaryConditions::Parse("x(T)=0.1, y(T)=0.1, stroke");
  ASSERT_EQ(ContinuousSymmetries(a).size(), 1u);
  EXPECT_EQ(ContinuousSymmetries(a)[0].rotation, 0.0);
  EXPECT_FALSE(a.has_time_shift_symmetry());
  const auto elastica = BoundaryConditions::Parse("x(T)=0.1, y(T)=0.5, phi(T)=phi(0), stroke");
  EXPECT_TRUE(elastica.has_time_shift_symmetry());
  EXPECT_EQ(ContinuousSymmetries(elastica).size(), 1u);
  const auto rotation = BoundaryConditions::Parse("phi(0)=0, phi(T)=pi");
  const auto s = ContinuousSymmetries(rotation);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_NEAR(s[0].body_label + s[0].rotation, 0.0, 1e-15);  // φ does not move
  EXPECT_FALSE(rotation.has_time_shift_symmetry());
  // Everything invariant: a two-parameter group.
  EXPECT_EQ(ContinuousSymmetries(BoundaryConditions::Parse("phi(T)=phi(0)+1, stroke")).size(), 2u);
  // φ(0) fixed and target fixed: nothing.
  EXPECT_TRUE(ContinuousSymmetries(BoundaryConditions::Parse("x(T)=1, phi(0)=0")).empty());
}

TEST(BoundaryConditionsTest, GaugesHoldOneComponentPerSymmetry) {
  const Gauges a = ChooseGauges(BoundaryConditions::Parse("x(T)=0.1, y(T)=0.1, stroke"));
  EXPECT_EQ(a.held, (std::vector<int>{0, 1, 2}));  // x(0), y(0) fixed; φ(0) gauge
  const Gauges r = ChooseGauges(BoundaryConditions::Parse("phi(0)=0, phi(T)=pi"));
  EXPECT_EQ(r.held, (std::vector<int>{0, 1, 2, 3}));  // φ(0) fixed, θ1(0) gauge
  const Gauges two = ChooseGauges(BoundaryConditions::Parse("phi(T)=phi(0)+1, stroke"));
  EXPECT_EQ(two.held, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_TRUE(ChooseGauges(BoundaryConditions::Parse("x(T)=0.1, y(T)=0.5, phi(T)=phi(0), stroke"))
                  .time_shift_phase);
}

struct BadText {
  const char* text;
  const char* message;
};

class BoundaryConditionsErrorTest : public ::testing::TestWithParam<BadText> {};

TEST_P(BoundaryConditionsErrorTest, NamesTheProblem) {
  try {
    BoundaryConditions::Parse(GetParam().text);
    FAIL() << "accepted '" << GetParam().text << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(GetParam().message), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BoundaryConditionsErrorTest,
    ::testing::Values(BadText{"x(T)0.1", "'x(T)0.1' is not an equation"},
                      BadText{"z(T)=1", "unknown component 'z'"},
                      BadText{"theta3(0)=1", "unknown component 'theta3'"},
                      BadText{"x(2)=1", "evaluated at 0 or T"}, BadText{"x(T)=", "missing value"},
                      BadText{"x(T)=abc", "'abc' is not a number"},
                      BadText{"phi(T)=1, phi(T)=1", "duplicate equations for phi"},
                      BadText{"phi(T)=1, phi(T)=2", "contradictory equations for phi"},
                      BadText{"stroke, stroke", "duplicate equations for theta1"},
                      BadText{"phi(0)=0, phi(T)=1, phi(T)=phi(0)+1",
                              "too many equations for phi (3)"},
                      BadText{"theta1(T)=theta2(0)", "couples two different components"},
                      BadText{"x(T)=x(T)", "same end"}, BadText{"x(T)=1,,y(T)=2", "empty item"},
                      BadText{"x(T)=1=2", "is not an equation"},
                      BadText{"x(0)=1, x(0)=nan", "'nan' is not a number"}),
    [](const ::testing::TestParamInfo<BadText>& info) {
      return "Case" + std::to_string(info.index);
    });

}  // namespace
}  // namespace nauplius::shooting
