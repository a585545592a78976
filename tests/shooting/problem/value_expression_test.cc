// The value expressions of docs/cli.md ("Boundary conditions"): results against values worked
// out by hand, and the malformed inputs the audit found (nesting, spaces, non-finite values).
#include "nauplius/shooting/problem/value_expression.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace nauplius::shooting {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(ValueExpressionTest, EvaluatesPrecedenceSignsAndPi) {
  EXPECT_DOUBLE_EQ(EvaluateExpression("1+2*3"), 7.0);
  EXPECT_DOUBLE_EQ(EvaluateExpression("(1+2)*3"), 9.0);
  EXPECT_DOUBLE_EQ(EvaluateExpression("2*pi/3"), 2 * kPi / 3);
  EXPECT_DOUBLE_EQ(EvaluateExpression("-(1.5e-1 + pi)"), -(0.15 + kPi));
  EXPECT_DOUBLE_EQ(EvaluateExpression("--2"), 2.0);
  EXPECT_DOUBLE_EQ(EvaluateExpression("8/4/2"), 1.0);  // left associative
  EXPECT_DOUBLE_EQ(EvaluateExpression("10-4-3"), 3.0);
  EXPECT_DOUBLE_EQ(EvaluateExpression(" 1.25e1 "), 12.5);
}

TEST(ValueExpressionTest, RejectsMalformedText) {
  for (const std::string bad : {"", "   ", "1 0", "1+", "(1", "1)", "pi pi", "2*", "1/0", "1e400",
                                "nan", "inf", "abc", "1,2", "0x10", "p i"}) {
    EXPECT_THROW(EvaluateExpression(bad), std::invalid_argument) << "'" << bad << "'";
  }
}

TEST(ValueExpressionTest, DeepNestingIsAnErrorNotAStackOverflow) {
  const std::string deep = std::string(100000, '(') + "1" + std::string(100000, ')');
  try {
    EvaluateExpression(deep);
    FAIL() << "accepted 100000 levels";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("nested too deeply"), std::string::npos) << e.what();
  }
  EXPECT_DOUBLE_EQ(EvaluateExpression(std::string(50, '(') + "1" + std::string(50, ')')), 1.0);
}

TEST(ValueExpressionTest, NumberListsHaveTheirCount) {
  const auto values = ParseNumberList("0, pi/2 ,1+1", "--at", 3, "phi,theta1,theta2");
  ASSERT_EQ(values.size(), 3u);
  EXPECT_DOUBLE_EQ(values[1], kPi / 2);
  EXPECT_DOUBLE_EQ(values[2], 2.0);
  EXPECT_THROW(ParseNumberList("1,2", "--at", 3, "phi,theta1,theta2"), std::invalid_argument);
  EXPECT_THROW(ParseNumberList("1,,2", "--at", 3, "phi,theta1,theta2"), std::invalid_argument);
}

}  // namespace
}  // namespace nauplius::shooting
