#include "nauplius/core/leg_box.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace nauplius::core {

namespace {

// Squared distance from x to {lo ≤ y_1 ≤ … ≤ y_m ≤ hi}: pool-adjacent-violators gives the
// non-decreasing least-squares fit, and clipping it to [lo, hi] is the projection.
double SquaredDistanceToOrderedInterval(const double* x, int m, double lo, double hi) {
  std::vector<double> block_mean;
  std::vector<int> block_size;
  for (int i = 0; i < m; ++i) {
    block_mean.push_back(x[i]);
    block_size.push_back(1);
    while (block_mean.size() > 1 && block_mean[block_mean.size() - 2] > block_mean.back()) {
      const std::size_t b = block_mean.size() - 1;
      const int size = block_size[b - 1] + block_size[b];
      block_mean[b - 1] =
          (block_mean[b - 1] * block_size[b - 1] + block_mean[b] * block_size[b]) / size;
      block_size[b - 1] = size;
      block_mean.pop_back();
      block_size.pop_back();
    }
  }
  double sum = 0.0;
  int i = 0;
  for (std::size_t b = 0; b < block_mean.size(); ++b) {
    const double y = std::clamp(block_mean[b], lo, hi);
    for (int k = 0; k < block_size[b]; ++k, ++i) sum += (x[i] - y) * (x[i] - y);
  }
  return sum;
}

}  // namespace

double LegBoxDistance(const Eigen::Ref<const Eigen::VectorXd>& theta) {
  const int n = static_cast<int>(theta.size());
  const int m = n / 2;
  const Eigen::VectorXd t = theta;
  constexpr double kPi = std::numbers::pi;
  const double squared = SquaredDistanceToOrderedInterval(t.data(), m, 0.0, kPi) +
                         SquaredDistanceToOrderedInterval(t.data() + m, n - m, kPi, 2.0 * kPi);
  return std::sqrt(squared);
}

bool InLegBox(const Eigen::Ref<const Eigen::VectorXd>& theta, double tolerance) {
  return LegBoxDistance(theta) <= tolerance;
}

}  // namespace nauplius::core
