// The paper's closing question — are the elastica-like swimming paths Euler elastica? An Euler
// elastica is a plane curve whose curvature is an affine function of position,
// κ(s) = A·x(s) + B·y(s) + C. FitEulerElastica fits (A, B, C) by least squares in arc length
// along the (x, y) path of a normal extremal, with κ from the exact velocity and acceleration
// (docs/model.md (3.4), (3.5)), away from cusps where the body's speed vanishes, and reports
// the relative residual (docs/methods.md §M8, "Euler elastica").
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace nauplius::shooting {

// Samples where the speed is below this fraction of its maximum are left out (cusps: κ blows up).
inline constexpr double kElasticaMinSpeedRatio = 0.05;
// The answer is "yes" when the relative residual is at most this (a curve that is an elastica
// up to the integration's accuracy gives ~1e-8; the measured non-elastica 1e-1).
inline constexpr double kElasticaResidualTolerance = 1e-4;

struct EulerElasticaFit {
  bool fitted = false;
  std::string message;               // why not, when not fitted
  double a = 0.0, b = 0.0, c = 0.0;  // κ ≈ a·x + b·y + c
  double relative_residual = 0.0;    // RMS_s(κ − fit) / RMS_s(κ)
  int samples_used = 0;
  int samples_excluded = 0;  // near cusps
  bool is_elastica() const { return fitted && relative_residual <= kElasticaResidualTolerance; }
};

// One sample of a plane path: position, speed |(ẋ, ẏ)|, signed curvature, and its weight ds.
struct PathPoint {
  double x = 0.0, y = 0.0, speed = 0.0, curvature = 0.0, ds = 0.0;
};

// The (x, y) path of a normal extremal: states z = (q, p) at increasing times (e.g.
// Verification::states), κ from the exact velocity and acceleration (3.4), (3.5).
std::vector<PathPoint> ExtremalPath(const std::vector<double>& times,
                                    const std::vector<Eigen::Matrix<double, 10, 1>>& states);
// The weighted least-squares fit of κ = A x + B y + C over the points away from cusps.
EulerElasticaFit FitCurvature(const std::vector<PathPoint>& path);
// Both steps.
EulerElasticaFit FitEulerElastica(const std::vector<double>& times,
                                  const std::vector<Eigen::Matrix<double, 10, 1>>& states);

}  // namespace nauplius::shooting
