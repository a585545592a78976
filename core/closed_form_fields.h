// The paper's closed-form two-leg control fields F1, F2 (docs/model.md §2, "Two legs, closed
// form"). This is a second, independent implementation kept only to check the general
// M⁻¹K construction of swimmer_model.h; nothing else in nauplius calls it.
#pragma once

#include <Eigen/Core>

namespace nauplius::core {

// F1 and F2 as printed, at q = (x, y, φ, θ1, θ2); columns 0 and 1 of the result (5×2).
// ψ = θ1 − θ2, c = cos ψ − 3. Does not depend on x, y.
Eigen::Matrix<double, 5, 2> ClosedFormTwoLegFields(const Eigen::Matrix<double, 5, 1>& q);

// The one-leg closed form M⁻¹K = (4/9 sin α, −4/9 cos α, −1/9), α = θ + φ (docs/model.md §2).
Eigen::Vector3d ClosedFormOneLegVelocity(double phi, double theta);

}  // namespace nauplius::core
