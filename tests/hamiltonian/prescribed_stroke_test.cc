// Prescribed leg motions: the paper's triangle stroke (docs/model.md §7) against its closed-form
// φ(t) and an independent Gauss–Legendre quadrature of the paper's closed-form fields, and the
// one-leg "no net motion" statement of §2.
#include "nauplius/hamiltonian/prescribed_stroke.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "nauplius/core/closed_form_fields.h"

namespace nauplius::hamiltonian {
namespace {

constexpr double kPi = std::numbers::pi;

// Gauss–Legendre nodes and weights on [−1, 1] by Newton's method on P_n.
void GaussLegendre(int n, std::vector<double>& nodes, std::vector<double>& weights) {
  nodes.resize(n);
  weights.resize(n);
  for (int i = 0; i < n; ++i) {
    double x = std::cos(kPi * (i + 0.75) / (n + 0.5)), dp = 0.0;
    for (int iteration = 0; iteration < 100; ++iteration) {
      double p0 = 1.0, p1 = x;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (x * p1 - p0) / (x * x - 1.0);
      const double dx = p1 / dp;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    nodes[i] = x;
    weights[i] = 2.0 / ((1.0 - x * x) * dp * dp);
  }
}

// The closed-form triangle stroke of docs/model.md §7: θ(t), u(t) and φ(t).
struct TriangleState {
  double theta1, theta2, u1, u2, phi;
};
TriangleState Triangle(double t) {
  if (t < kPi) return {t, t + kPi, 1.0, 1.0, -2.0 * t / 3.0};
  const double phi = std::sin(2 * t) / 12 + t / 2 - 7 * kPi / 6;
  if (t < 1.5 * kPi) return {3 * kPi - 2 * t, 2 * kPi, -2.0, 0.0, phi};
  return {0.0, 5 * kPi - 2 * t, 0.0, -2.0, phi};
}

TEST(PrescribedStrokeTest, TriangleStrokeMatchesClosedFormsAndQuadrature) {
  IntegratorOptions options;
  options.rtol = 1e-13;
  options.atol = 1e-15;
  double worst_phi = 0.0;
  const StrokeResult result =
      SimulateStroke(core::SwimmerModel{2}, TriangleStroke(), Eigen::Vector3d::Zero(), options, 50,
                     [&](double t, const double* q, const double*) {
                       worst_phi = std::max(worst_phi, std::abs(q[2] - Triangle(t).phi));
                     });
  ASSERT_TRUE(result.status.ok()) << result.status.message;
  EXPECT_NEAR(result.net_rotation, -kPi / 6, 1e-10);
  EXPECT_LE(worst_phi, 1e-10);
  EXPECT_NEAR(result.energy, 6 * kPi, 1e-12);

  // Independent (x, y)(2π): ∫ Σ u_i F_i,xy along the closed-form angles, 40-point
  // Gauss–Legendre on 8 subintervals of each smooth piece (analytic integrand: exponential
  // convergence, error far below 1e-13). The issue asks 1e-9; at rtol 1e-13 both agree to
  // 1e-12, which is what makes the ten digits quoted in docs/results.md trustworthy.
  std::vector<double> nodes, weights;
  GaussLegendre(40, nodes, weights);
  const double breaks[] = {0.0, kPi, 1.5 * kPi, 2 * kPi};
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();
  for (int piece = 0; piece < 3; ++piece) {
    for (int sub = 0; sub < 8; ++sub) {
      const double a = breaks[piece] + (breaks[piece + 1] - breaks[piece]) * sub / 8.0;
      const double b = breaks[piece] + (breaks[piece + 1] - breaks[piece]) * (sub + 1) / 8.0;
      for (int k = 0; k < 40; ++k) {
        const double t = 0.5 * (a + b) + 0.5 * (b - a) * nodes[k];
        const TriangleState s = Triangle(t);
        Eigen::Matrix<double, 5, 1> q;
        q << 0, 0, s.phi, s.theta1, s.theta2;
        const auto f = core::ClosedFormTwoLegFields(q);
        xy += 0.5 * (b - a) * weights[k] * (s.u1 * f.col(0) + s.u2 * f.col(1)).head<2>();
      }
    }
  }
  EXPECT_LE((result.net_displacement - xy).cwiseAbs().maxCoeff(), 1e-12)
      << "integrated " << result.net_displacement.transpose() << " quadrature " << xy.transpose();
  // The paper prints (0.0071, 0.0019); see docs/results.md for the ten-digit value.
}

TEST(PrescribedStrokeTest, OneLegPeriodicStrokeHasNoNetMotion) {
  LegPath path;
  path.times.resize(4);
  path.times << 0.0, 1.0, 2.5, 3.0;
  path.angles.resize(4, 1);
  path.angles << 0.2, 2.0, 0.9, 0.2;
  const StrokeResult result =
      SimulateStroke(core::SwimmerModel{1}, path, Eigen::Vector3d(0.1, 0.2, 0.3));
  ASSERT_TRUE(result.status.ok());
  EXPECT_LE(std::abs(result.net_rotation), 1e-9);
  EXPECT_LE(result.net_displacement.cwiseAbs().maxCoeff(), 1e-9);
}

TEST(PrescribedStrokeTest, RejectsBadPaths) {
  LegPath path;
  path.times.resize(3);
  path.times << 0.0, 1.0, 1.0;
  path.angles = Eigen::MatrixXd::Zero(3, 2);
  try {
    SimulateStroke(core::SwimmerModel{2}, path, Eigen::Vector3d::Zero());
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("increase strictly (row 3)"), std::string::npos);
  }
  path.times << 0.0, 1.0, 2.0;
  path.angles(1, 1) = std::nan("");
  EXPECT_THROW(SimulateStroke(core::SwimmerModel{2}, path, Eigen::Vector3d::Zero()),
               std::invalid_argument);
  path.angles = Eigen::MatrixXd::Zero(3, 1);
  EXPECT_THROW(SimulateStroke(core::SwimmerModel{2}, path, Eigen::Vector3d::Zero()),
               std::invalid_argument);
}

}  // namespace
}  // namespace nauplius::hamiltonian
