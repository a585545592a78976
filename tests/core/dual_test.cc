// Dual numbers against derivatives worked out by hand (independent of the model).
#include "nauplius/core/dual.h"

#include <gtest/gtest.h>

#include <cmath>

namespace nauplius::core {
namespace {

TEST(DualTest, FirstDerivativesOfCompositeFunction) {
  // f(x, y) = sin(x y) / (1 + x²) + sqrt(y)
  using D = Dual<double, 2>;
  const double x0 = 0.7, y0 = 1.9;
  const D x = D::Variable(x0, 0), y = D::Variable(y0, 1);
  const D f = sin(x * y) / (1.0 + x * x) + sqrt(y);
  const double g = 1.0 + x0 * x0;
  EXPECT_NEAR(f.v, std::sin(x0 * y0) / g + std::sqrt(y0), 1e-15);
  EXPECT_NEAR(f.d[0], y0 * std::cos(x0 * y0) / g - std::sin(x0 * y0) * 2 * x0 / (g * g), 1e-15);
  EXPECT_NEAR(f.d[1], x0 * std::cos(x0 * y0) / g + 0.5 / std::sqrt(y0), 1e-15);
}

TEST(DualTest, NestedDualsGiveSecondDerivatives) {
  // f(x) = cos(x)³ − 2/x: f'' = 6 cos x sin² x − 3 cos³ x − 4/x³.
  using D1 = Dual<double, 1>;
  using D2 = Dual<D1, 1>;
  const double x0 = 1.3;
  D2 x;
  x.v = D1::Variable(x0, 0);
  x.d[0] = D1(1.0);
  const D2 c = cos(x);
  const D2 f = c * c * c - 2.0 / x;
  const double s = std::sin(x0), co = std::cos(x0);
  EXPECT_NEAR(f.d[0].d[0], 6 * co * s * s - 3 * co * co * co - 4 / (x0 * x0 * x0), 1e-14);
  EXPECT_NEAR(f.d[0].v, f.v.d[0], 1e-15);  // both are f'
  EXPECT_NEAR(f.v.d[0], -3 * co * co * s + 2 / (x0 * x0), 1e-14);
}

TEST(DualTest, MixedArithmeticWithValueType) {
  using D1 = Dual<double, 1>;
  using D2 = Dual<D1, 2>;
  D2 a = D2::Variable(D1(2.0), 1);
  const D1 b = D1::Variable(3.0, 0);
  const D2 r = b * a - a / b + 1.0;  // r = a(b − 1/b) + 1
  EXPECT_DOUBLE_EQ(ValueOf(r), 2.0 * (3.0 - 1.0 / 3.0) + 1.0);
  EXPECT_DOUBLE_EQ(r.d[1].v, 3.0 - 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(r.v.d[0], 2.0 * (1.0 + 1.0 / 9.0));
}

}  // namespace
}  // namespace nauplius::core
