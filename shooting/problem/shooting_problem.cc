#include "nauplius/shooting/problem/shooting_problem.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "nauplius/core/errors.h"

namespace nauplius::shooting {

void ShootingProblem::Validate() const {
  if (!(horizon > 0.0) || !(horizon <= kMaxHorizon)) {
    throw core::InputError("--T must be a number in (0, " + std::to_string(int(kMaxHorizon)) + "]");
  }
  if (segments < 1 || segments > kMaxSegments) {
    throw core::InputError("--nodes must be between 1 and " + std::to_string(kMaxSegments));
  }
}

Eigen::Matrix<double, 10, 1> ResidualScales(const Nodes& nodes) {
  Eigen::Matrix<double, 10, 1> scales;
  for (int i = 0; i < 10; ++i) scales[i] = std::max(1.0, nodes.row(i).cwiseAbs().maxCoeff());
  return scales;
}

Eigen::Matrix<double, 10, 1> BoundaryRowScales(const BoundarySystem& system,
                                               const Eigen::Matrix<double, 10, 1>& scales) {
  Eigen::Matrix<double, 10, 1> rows;
  for (int r = 0; r < 10; ++r) {
    rows[r] = 1.0;
    for (int j = 0; j < 10; ++j) {
      if (system.start(r, j) != 0.0 || system.end(r, j) != 0.0)
        rows[r] = std::max(rows[r], scales[j]);
    }
  }
  return rows;
}

}  // namespace nauplius::shooting
