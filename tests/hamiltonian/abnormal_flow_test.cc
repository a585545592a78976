// The reduced abnormal flow of docs/model.md §5: AD vector field against finite differences of H̃_a,
// and preservation of ⟨p,F1⟩ = ⟨p,F2⟩ = ⟨p,F3⟩ = 0 over t ∈ [0, 20].
#include "nauplius/hamiltonian/abnormal_flow.h"

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <random>

#include "nauplius/core/lie_brackets.h"

namespace nauplius::hamiltonian {
namespace {

TEST(ReducedAbnormalFlowTest, VectorFieldMatchesFiniteDifferences) {
  // Step 1e-6: truncation ~1e-12·|H'''|, rounding ~1e-16/1e-6; bound 1e-7 relative.
  ReducedAbnormalFlow flow(core::SwimmerModel{2});
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> value(-1.5, 1.5);
  for (int trial = 0; trial < 5; ++trial) {
    double z[10], f[10];
    for (double& x : z) x = value(rng);
    flow.VectorField(z, f);
    for (int j = 0; j < 10; ++j) {
      double zp[10], zm[10];
      std::copy(z, z + 10, zp);
      std::copy(z, z + 10, zm);
      zp[j] += 1e-6;
      zm[j] -= 1e-6;
      const double dh = (flow.Value(zp) - flow.Value(zm)) / 2e-6;
      const double expected = j < 5 ? -f[j + 5] : f[j - 5];
      EXPECT_NEAR(dh, expected, 1e-7 * (1.0 + std::abs(expected)));
    }
  }
}

TEST(ReducedAbnormalFlowTest, PreservesAbnormalConstraints) {
  // Issue target: ⟨p,F1⟩, ⟨p,F2⟩, ⟨p,F3⟩ stay ≤ 1e-9 over [0, 20] from states off S.
  const core::SwimmerModel model{2};
  IntegratorOptions options;
  options.rtol = 1e-12;
  options.atol = 1e-14;
  ReducedAbnormalFlow flow(model, options);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> angle(0.0, 6.0), mix(-1.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd q(5);
    q << 0.0, 0.0, angle(rng), angle(rng), angle(rng);
    const auto fields = core::PaperFields(model, q);
    Eigen::Matrix<double, 3, 5> constraints;
    constraints << fields.col(0).transpose(), fields.col(1).transpose(), fields.col(2).transpose();
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(constraints, Eigen::ComputeFullV);
    ASSERT_GT(svd.singularValues()[2], 1e-6);  // off S: the annihilator has dimension 2
    const Eigen::VectorXd p = mix(rng) * svd.matrixV().col(3) + mix(rng) * svd.matrixV().col(4);
    double z[10];
    for (int i = 0; i < 5; ++i) z[i] = q[i], z[5 + i] = p[i];
    double worst = 0.0;
    int observed = 0;
    OutputRequest output;
    output.every_step = true;
    output.observer = [&](double, const double* y) {
      const auto P = flow.Momenta(y);
      worst = std::max({worst, std::abs(P[0]), std::abs(P[1]), std::abs(P[2])});
      ++observed;
    };
    const IntegrationStatus status = flow.Trace(0.0, 20.0, z, &output);
    ASSERT_TRUE(status.ok()) << status.message;
    // Every internal step over [0, 20] was seen (a bound on worst needs samples to hold).
    EXPECT_GE(observed, 20) << "trial " << trial;
    EXPECT_LE(worst, 1e-9) << "trial " << trial;
  }
}

TEST(ReducedAbnormalFlowTest, RequiresTwoLegs) {
  EXPECT_THROW(ReducedAbnormalFlow(core::DefaultModel(4)), std::invalid_argument);
}

}  // namespace
}  // namespace nauplius::hamiltonian
