// The structured normal-Hamiltonian kernel against (1) the brute-force nested-dual gradient
// and Hessian of H_n written from its definition, and (2) central finite differences.
#include "nauplius/hamiltonian/normal_hamiltonian.h"

#include <gtest/gtest.h>

#include <random>

#include "nauplius/hamiltonian/hamiltonian_ad.h"
#include "nauplius/hamiltonian/hamiltonian_values.h"

namespace nauplius::hamiltonian {
namespace {

Eigen::VectorXd RandomZ(std::mt19937& rng, int legs) {
  std::uniform_real_distribution<double> angle(-3.0, 9.0), costate(-2.0, 2.0);
  const int d = 3 + legs;
  Eigen::VectorXd z(2 * d);
  for (int i = 0; i < d; ++i) z[i] = i < 2 ? costate(rng) : angle(rng);
  for (int i = d; i < 2 * d; ++i) z[i] = costate(rng);
  return z;
}

template <int Legs>
void CompareWithBruteForceAD(int trials) {
  constexpr int kDim = 2 * (3 + Legs);
  const core::SwimmerModel model = core::DefaultModel(Legs);
  const NormalHamiltonian h(model);
  const auto value = [&](const auto* z) { return NormalHamiltonianValue(model, z); };
  std::mt19937 rng(100 + Legs);
  for (int trial = 0; trial < trials; ++trial) {
    const Eigen::VectorXd z = RandomZ(rng, Legs);
    Eigen::VectorXd f_ad(kDim);
    Eigen::MatrixXd j_ad(kDim, kDim);
    HamiltonianVectorFieldByAD<kDim>(value, z.data(), f_ad.data());
    HamiltonianJacobianByAD<kDim>(value, z.data(), j_ad.data());
    const double scale = 1.0 + f_ad.cwiseAbs().maxCoeff();
    EXPECT_LE((HamiltonianVectorField(h, z) - f_ad).cwiseAbs().maxCoeff(), 1e-14 * scale);
    EXPECT_LE((HamiltonianJacobian(h, z) - j_ad).cwiseAbs().maxCoeff(),
              1e-13 * (1.0 + j_ad.cwiseAbs().maxCoeff()));
  }
}

TEST(NormalHamiltonianTest, MatchesBruteForceNestedDualDerivatives) {
  CompareWithBruteForceAD<1>(20);
  CompareWithBruteForceAD<2>(50);
  CompareWithBruteForceAD<4>(10);
}

TEST(NormalHamiltonianTest, VectorFieldAndJacobianMatchCentralDifferences) {
  // h = 1e-6 on O(1) arguments: truncation ~h² ≈ 1e-12, rounding ~1e-16/h ≈ 1e-10; bound 1e-7
  // relative to the entry scale.
  const NormalHamiltonian h(core::SwimmerModel{2});
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd z = RandomZ(rng, 2);
    const Eigen::VectorXd f = HamiltonianVectorField(h, z);
    const Eigen::MatrixXd jacobian = HamiltonianJacobian(h, z);
    for (int j = 0; j < 10; ++j) {
      const double step = 1e-6;
      Eigen::VectorXd zp = z, zm = z;
      zp[j] += step;
      zm[j] -= step;
      const double dh = (h.Value(zp.data()) - h.Value(zm.data())) / (2 * step);
      // f = (∂H/∂p, −∂H/∂q): ∂H/∂z_j is f[j+5] for q-components and −f[j−5] for p.
      const double expected = j < 5 ? -f[j + 5] : f[j - 5];
      EXPECT_NEAR(dh, expected, 1e-7 * (1.0 + std::abs(expected)));
      const Eigen::VectorXd column =
          (HamiltonianVectorField(h, zp) - HamiltonianVectorField(h, zm)) / (2 * step);
      EXPECT_LE((column - jacobian.col(j)).cwiseAbs().maxCoeff(),
                1e-7 * (1.0 + jacobian.col(j).cwiseAbs().maxCoeff()));
    }
  }
}

TEST(NormalHamiltonianTest, ControlsArePairingsWithTheFields) {
  const core::SwimmerModel model{2};
  const NormalHamiltonian h(model);
  std::mt19937 rng(8);
  const Eigen::VectorXd z = RandomZ(rng, 2);
  double u[2];
  h.Controls(z.data(), u);
  const Eigen::MatrixXd fields = core::ControlFields(model, z.head(5));
  EXPECT_NEAR(u[0], z.tail(5).dot(fields.col(0)), 1e-15);
  EXPECT_NEAR(u[1], z.tail(5).dot(fields.col(1)), 1e-15);
  EXPECT_NEAR(h.Value(z.data()), 0.5 * (u[0] * u[0] + u[1] * u[1]), 1e-15);
}

TEST(NormalHamiltonianTest, RejectsTooManyLegs) {
  EXPECT_THROW(NormalHamiltonian(core::SwimmerModel{7}), std::invalid_argument);
}

}  // namespace
}  // namespace nauplius::hamiltonian
