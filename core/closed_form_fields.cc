#include "nauplius/core/closed_form_fields.h"

#include <cmath>

namespace nauplius::core {

Eigen::Matrix<double, 5, 2> ClosedFormTwoLegFields(const Eigen::Matrix<double, 5, 1>& q) {
  const double phi = q[2], t1 = q[3], t2 = q[4];
  const double c = std::cos(t1 - t2) - 3.0;
  const double s_a = std::sin(t1 - 2 * t2 - phi), s_b = std::sin(2 * t1 - t2 + phi);
  const double c_a = std::cos(t1 - 2 * t2 - phi), c_b = std::cos(2 * t1 - t2 + phi);
  const double s1 = std::sin(t1 + phi), s2 = std::sin(t2 + phi);
  const double c1 = std::cos(t1 + phi), c2 = std::cos(t2 + phi);
  Eigen::Matrix<double, 5, 2> f;
  f.col(0) << -(s_a - s_b + 17 * s1 - 7 * s2) / (24 * c),
      -(c_a + c_b - 17 * c1 + 7 * c2) / (24 * c), c / 12, 1, 0;
  f.col(1) << -(s_a - s_b + 17 * s2 - 7 * s1) / (24 * c),
      -(c_a + c_b - 17 * c2 + 7 * c1) / (24 * c), c / 12, 0, 1;
  return f;
}

Eigen::Vector3d ClosedFormOneLegVelocity(double phi, double theta) {
  const double alpha = theta + phi;
  return {4.0 / 9.0 * std::sin(alpha), -4.0 / 9.0 * std::cos(alpha), -1.0 / 9.0};
}

}  // namespace nauplius::core
