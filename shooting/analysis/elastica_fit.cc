#include "nauplius/shooting/analysis/elastica_fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "nauplius/hamiltonian/normal_hamiltonian.h"

namespace nauplius::shooting {

namespace {

using Vector10 = Eigen::Matrix<double, 10, 1>;

// Velocity (ẋ, ẏ) = f_q(z) and acceleration (ẍ, ÿ) = (J f)_q(z): exact, from (3.4), (3.5).
PathPoint PointAt(const hamiltonian::NormalHamiltonian& h, const Vector10& z) {
  Vector10 f;
  Eigen::Matrix<double, 10, 10> jacobian;  // column-major, as VectorFieldAndJacobian writes it
  h.VectorFieldAndJacobian(z.data(), f.data(), jacobian.data());
  const Vector10 acceleration = jacobian * f;
  PathPoint point;
  point.x = z[0];
  point.y = z[1];
  point.speed = std::hypot(f[0], f[1]);
  const double cross = f[0] * acceleration[1] - f[1] * acceleration[0];
  point.curvature = point.speed > 0.0 ? cross / (point.speed * point.speed * point.speed) : 0.0;
  return point;
}

}  // namespace

std::vector<PathPoint> ExtremalPath(const std::vector<double>& times,
                                    const std::vector<Vector10>& states) {
  const hamiltonian::NormalHamiltonian h(core::SwimmerModel{2});
  std::vector<PathPoint> path;
  for (std::size_t i = 0; i < states.size() && i < times.size(); ++i) {
    PathPoint point = PointAt(h, states[i]);
    // ds = speed · dt with the trapezoid rule's dt (half the neighbouring intervals).
    const double dt = 0.5 * ((i + 1 < times.size() ? times[i + 1] : times[i]) -
                             (i > 0 ? times[i - 1] : times[i]));
    point.ds = point.speed * std::max(dt, 0.0);
    path.push_back(point);
  }
  return path;
}

EulerElasticaFit FitCurvature(const std::vector<PathPoint>& path) {
  EulerElasticaFit fit;
  for (const PathPoint& p : path) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.speed) ||
        !std::isfinite(p.curvature) || !std::isfinite(p.ds)) {
      fit.message = "the path is not finite";
      return fit;
    }
  }
  double max_speed = 0.0;
  for (const PathPoint& p : path) max_speed = std::max(max_speed, p.speed);
  if (path.size() < 8 || max_speed <= 0.0) {
    fit.message = path.size() < 8 ? "too few samples of the path" : "the body does not move";
    return fit;
  }
  std::vector<const PathPoint*> used;
  for (const PathPoint& p : path) {
    if (p.speed < kElasticaMinSpeedRatio * max_speed) {
      ++fit.samples_excluded;
    } else if (p.ds > 0.0) {
      used.push_back(&p);
    }
  }
  fit.samples_used = static_cast<int>(used.size());
  if (fit.samples_used < 8) {
    fit.message = "too few samples away from cusps";
    return fit;
  }
  Eigen::MatrixXd design(fit.samples_used, 3);
  Eigen::VectorXd target(fit.samples_used);
  for (int r = 0; r < fit.samples_used; ++r) {
    const double w = std::sqrt(used[r]->ds);
    design.row(r) << w * used[r]->x, w * used[r]->y, w;
    target(r) = w * used[r]->curvature;
  }
  const Eigen::Vector3d coefficients = design.colPivHouseholderQr().solve(target);
  fit.a = coefficients(0);
  fit.b = coefficients(1);
  fit.c = coefficients(2);
  fit.relative_residual = (design * coefficients - target).norm() / std::max(target.norm(), 1e-300);
  if (!coefficients.allFinite() || !std::isfinite(fit.relative_residual)) {
    fit.message = "the least-squares fit is not finite (the path's scale overflows)";
    return fit;
  }
  fit.fitted = true;
  return fit;
}

EulerElasticaFit FitEulerElastica(const std::vector<double>& times,
                                  const std::vector<Vector10>& states) {
  if (times.size() != states.size()) {
    EulerElasticaFit fit;
    fit.message = "times and states differ in length";
    return fit;
  }
  return FitCurvature(ExtremalPath(times, states));
}

}  // namespace nauplius::shooting
