// The normal flow (docs/model.md §3): conservation of H, time reversal, rotation equivariance, the
// state-transition matrix against finite differences and symplecticity, agreement of the two
// sensitivity methods and of Adams/BDF, and segments of independently computed extremals
// (tests/data/reference/extremals.json, scipy DOP853 at rtol 1e-11).
#include "nauplius/hamiltonian/normal_flow.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <numbers>
#include <random>
#include <vector>

#include "nauplius/hamiltonian/abnormal_flow.h"
#include "tests/core/test_reference.h"

namespace nauplius::hamiltonian {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

Eigen::VectorXd RandomZ(std::mt19937& rng) {
  std::uniform_real_distribution<double> angle(0.0, 6.0), costate(-1.5, 1.5);
  Eigen::VectorXd z(10);
  z << 0.0, 0.0, angle(rng), angle(rng), angle(rng), costate(rng), costate(rng), costate(rng),
      costate(rng), costate(rng);
  return z;
}

FlowOptions Tolerance(double rtol, double atol) {
  FlowOptions options;
  options.integrator.rtol = rtol;
  options.integrator.atol = atol;
  return options;
}

TEST(NormalFlowTest, ConservesHamiltonianOverOnePeriod) {
  // Issue target: relative drift ≤ 1e-9 over [0, 2π] at rtol 1e-12, 50 seeded states.
  NormalFlow flow(core::SwimmerModel{2}, Tolerance(1e-12, 1e-14));
  std::mt19937 rng(1);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::VectorXd z = RandomZ(rng);
    const double h0 = flow.hamiltonian().Value(z.data());
    double worst = 0.0;
    OutputRequest output;
    output.every_step = true;
    output.observer = [&](double, const double* y) {
      worst = std::max(worst, std::abs(flow.hamiltonian().Value(y) - h0));
    };
    ASSERT_TRUE(flow.Trace(0.0, kTwoPi, z.data(), output).ok());
    EXPECT_LE(worst, 1e-9 * h0) << "trial " << trial;
  }
}

TEST(NormalFlowTest, TimeReversalReturnsToStart) {
  NormalFlow flow(core::SwimmerModel{2}, Tolerance(1e-12, 1e-14));
  std::mt19937 rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd z0 = RandomZ(rng);
    Eigen::VectorXd z = z0;
    ASSERT_TRUE(flow.Propagate(0.0, kTwoPi, z).ok());
    ASSERT_TRUE(flow.Propagate(kTwoPi, 0.0, z).ok());
    EXPECT_LE((z - z0).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + z0.cwiseAbs().maxCoeff()));
  }
}

TEST(NormalFlowTest, RotationEquivariance) {
  // Rotating the plane by τ maps extremals to extremals: (x, y) and (p_x, p_y) rotate, φ → φ+τ.
  NormalFlow flow(core::SwimmerModel{2}, Tolerance(1e-12, 1e-14));
  std::mt19937 rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd z0 = RandomZ(rng);
    z0.head<2>() << 0.3, -0.4;
    const double tau = 0.7 + trial;
    const Eigen::Matrix2d r = Eigen::Rotation2Dd(tau).toRotationMatrix();
    auto rotate = [&](Eigen::VectorXd z) {
      z.head<2>() = r * z.head<2>().eval();
      z[2] += tau;
      z.segment<2>(5) = r * z.segment<2>(5).eval();
      return z;
    };
    Eigen::VectorXd a = z0, b = rotate(z0);
    ASSERT_TRUE(flow.Propagate(0.0, 3.0, a).ok());
    ASSERT_TRUE(flow.Propagate(0.0, 3.0, b).ok());
    EXPECT_LE((rotate(a) - b).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(NormalFlowTest, StateTransitionMatrixMatchesFiniteDifferencesAndIsSymplectic) {
  // Central differences of the flow map integrated at rtol 1e-13 with step 1e-5: truncation
  // ~1e-10·|Φ''|, integration noise ~1e-13/1e-5 = 1e-8; issue bound 1e-6 relative.
  NormalFlow flow(core::SwimmerModel{2}, Tolerance(1e-11, 1e-13));
  NormalFlow reference(core::SwimmerModel{2}, Tolerance(1e-13, 1e-15));
  std::mt19937 rng(4);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(10, 10);
  J.topRightCorner(5, 5).setIdentity();
  J.bottomLeftCorner(5, 5) = -Eigen::MatrixXd::Identity(5, 5);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd z0 = RandomZ(rng);
    Eigen::VectorXd z = z0;
    Eigen::MatrixXd stm;
    ASSERT_TRUE(flow.Propagate(0.0, kTwoPi, z, &stm).ok());
    Eigen::MatrixXd fd(10, 10);
    for (int j = 0; j < 10; ++j) {
      const double h = 1e-5;
      Eigen::VectorXd zp = z0, zm = z0;
      zp[j] += h;
      zm[j] -= h;
      ASSERT_TRUE(reference.Propagate(0.0, kTwoPi, zp).ok());
      ASSERT_TRUE(reference.Propagate(0.0, kTwoPi, zm).ok());
      fd.col(j) = (zp - zm) / (2 * h);
    }
    EXPECT_LE((stm - fd).norm(), 1e-6 * stm.norm()) << "trial " << trial;
    EXPECT_LE((stm.transpose() * J * stm - J).cwiseAbs().maxCoeff(), 1e-8 * stm.squaredNorm());
  }
}

TEST(NormalFlowTest, AugmentedAndStaggeredSensitivitiesAgree) {
  FlowOptions augmented = Tolerance(1e-11, 1e-13);
  FlowOptions staggered = augmented;
  staggered.sensitivity_method = SensitivityMethod::kStaggered;
  NormalFlow a(core::SwimmerModel{2}, augmented), b(core::SwimmerModel{2}, staggered);
  std::mt19937 rng(5);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd za = RandomZ(rng), zb = za;
    Eigen::MatrixXd sa, sb;
    ASSERT_TRUE(a.Propagate(0.0, kTwoPi, za, &sa).ok());
    const IntegrationStatus status = b.Propagate(0.0, kTwoPi, zb, &sb);
    ASSERT_TRUE(status.ok()) << status.message;
    EXPECT_GT(status.sensitivity_rhs_evaluations, 0);
    EXPECT_LE((za - zb).cwiseAbs().maxCoeff(), 1e-8);
    EXPECT_LE((sa - sb).norm(), 1e-7 * sa.norm());
  }
}

TEST(NormalFlowTest, BdfAgreesWithAdams) {
  FlowOptions bdf = Tolerance(1e-11, 1e-13);
  bdf.integrator.method = IntegrationMethod::kBdf;
  NormalFlow adams(core::SwimmerModel{2}, Tolerance(1e-11, 1e-13)),
      stiff(core::SwimmerModel{2}, bdf);
  std::mt19937 rng(6);
  Eigen::VectorXd za = RandomZ(rng), zb = za;
  Eigen::MatrixXd sa, sb;
  ASSERT_TRUE(adams.Propagate(0.0, kTwoPi, za, &sa).ok());
  ASSERT_TRUE(stiff.Propagate(0.0, kTwoPi, zb, &sb).ok());
  EXPECT_LE((za - zb).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_LE((sa - sb).norm(), 1e-6 * sa.norm());
}

TEST(NormalFlowTest, SegmentsOfIndependentReferenceExtremals) {
  // Node k integrated over one segment must land on node k+1 of the independent solution.
  // The prototype integrated at rtol 1e-11 and converged to residual ≤ 3e-12, so agreement
  // to 1e-8 relative to the state scale leaves room for its own error and amplification.
  const nlohmann::json ref = testing::LoadReference("extremals.json");
  NormalFlow flow(core::SwimmerModel{2}, Tolerance(1e-12, 1e-14));
  int segments = 0;
  for (const auto& extremal : ref["extremals"]) {
    const auto& nodes = extremal["nodes"];
    const int count = static_cast<int>(nodes.size()) - 1;
    for (int k = 0; k < count; ++k) {
      // Each node is [t, z1..z10].
      const Eigen::VectorXd node = testing::ToVector(nodes[k]);
      const Eigen::VectorXd next_node = testing::ToVector(nodes[k + 1]);
      Eigen::VectorXd z = node.tail(10);
      const Eigen::VectorXd next = next_node.tail(10);
      ASSERT_TRUE(flow.Propagate(node[0], next_node[0], z).ok());
      EXPECT_LE((z - next).cwiseAbs().maxCoeff(), 1e-8 * (1.0 + next.cwiseAbs().maxCoeff()))
          << extremal["name"] << " segment " << k;
      ++segments;
    }
    // Energy of a normal extremal: E = 2·H·T (docs/model.md §3).
    const Eigen::VectorXd z0 = testing::ToVector(nodes[0]).tail(10);
    const double period = testing::ToVector(nodes[count])[0];
    EXPECT_NEAR(2.0 * flow.hamiltonian().Value(z0.data()) * period,
                extremal["energy"].get<double>(), 1e-9 * extremal["energy"].get<double>())
        << extremal["name"];
  }
  EXPECT_EQ(segments, 10 + 1 + 1 + 1 + 10 + 1);
}

TEST(NormalFlowTest, EnergyQuadratureEqualsTwiceHamiltonianTimesDuration) {
  NormalFlow flow(core::SwimmerModel{2}, Tolerance(1e-12, 1e-14));
  std::mt19937 rng(9);
  Eigen::VectorXd z = RandomZ(rng);
  const double h0 = flow.hamiltonian().Value(z.data());
  double energy = 0.0;
  ASSERT_TRUE(flow.Trace(0.0, kTwoPi, z.data(), OutputRequest{}, &energy).ok());
  EXPECT_NEAR(energy, 2.0 * h0 * kTwoPi, 1e-9 * energy);
}

TEST(NormalFlowTest, DenseOutputHitsRequestedTimes) {
  NormalFlow flow(core::SwimmerModel{2}, Tolerance(1e-12, 1e-14));
  std::mt19937 rng(10);
  const Eigen::VectorXd z0 = RandomZ(rng);
  Eigen::VectorXd z = z0;
  std::vector<double> seen;
  Eigen::VectorXd at_one(10);
  OutputRequest output;
  output.times = {0.0, 0.5, 1.0, 2.0};
  output.observer = [&](double t, const double* y) {
    seen.push_back(t);
    if (t == 1.0) at_one = Eigen::Map<const Eigen::VectorXd>(y, 10);
  };
  ASSERT_TRUE(flow.Trace(0.0, 2.0, z.data(), output).ok());
  EXPECT_EQ(seen, output.times);
  Eigen::VectorXd direct = z0;
  ASSERT_TRUE(flow.Propagate(0.0, 1.0, direct).ok());
  EXPECT_LE((direct - at_one).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(NormalFlowTest, FailuresAreReportedNotCrashed) {
  FlowOptions options;
  options.integrator.max_steps = 5;
  NormalFlow flow(core::SwimmerModel{2}, options);
  std::mt19937 rng(11);
  Eigen::VectorXd z = RandomZ(rng);
  IntegrationStatus status = flow.Propagate(0.0, 100.0, z);
  EXPECT_EQ(status.code, IntegrationStatus::Code::kTooMuchWork);
  EXPECT_FALSE(status.message.empty());
  Eigen::VectorXd bad = RandomZ(rng);
  bad[6] = std::nan("");
  status = flow.Propagate(0.0, 1.0, bad);
  EXPECT_EQ(status.code, IntegrationStatus::Code::kBadInput);
  EXPECT_THROW(NormalFlow(core::SwimmerModel{2}, Tolerance(-1.0, 1e-12)), std::invalid_argument);
}

}  // namespace
}  // namespace nauplius::hamiltonian

namespace nauplius::hamiltonian {
namespace {

// Moving a flow and destroying the source must leave the moved-to flow working: its heap-held
// problem objects once kept a reference to the source's Hamiltonian (a use-after-free that
// AddressSanitizer reports in the sanitizer job; in Release the numbers would be garbage).
TEST(FlowMoveTest, MovedFlowsOutliveTheirSource) {
  const core::SwimmerModel model{2};
  Eigen::VectorXd z0(10);
  z0 << 0.0, 0.0, 0.3, 1.0, 4.0, 0.1, -0.2, 0.5, 0.3, -0.4;
  NormalFlow fresh(model);
  Eigen::VectorXd expected = z0;
  Eigen::MatrixXd expected_stm;
  ASSERT_TRUE(fresh.Propagate(0.0, 2.0, expected, &expected_stm).ok());

  auto source = std::make_unique<NormalFlow>(model);
  NormalFlow moved(std::move(*source));
  source.reset();
  std::vector<NormalFlow> flows;
  for (int i = 0; i < 5; ++i) flows.emplace_back(model);  // reallocations move the elements
  flows.push_back(std::move(moved));
  Eigen::VectorXd z = z0;
  Eigen::MatrixXd stm;
  ASSERT_TRUE(flows.back().Propagate(0.0, 2.0, z, &stm).ok());
  EXPECT_EQ((z - expected).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((stm - expected_stm).cwiseAbs().maxCoeff(), 0.0);
}

TEST(FlowMoveTest, MovedAbnormalFlowOutlivesItsSource) {
  const core::SwimmerModel model{2};
  double z0[10] = {0.0, 0.0, 0.3, 1.0, 4.0, 0.1, -0.2, 0.5, 0.3, -0.4};
  double expected[10], z[10];
  std::copy(z0, z0 + 10, expected);
  std::copy(z0, z0 + 10, z);
  ReducedAbnormalFlow fresh(model);
  ASSERT_TRUE(fresh.Trace(0.0, 1.0, expected).ok());
  auto source = std::make_unique<ReducedAbnormalFlow>(model);
  ReducedAbnormalFlow moved(std::move(*source));
  source.reset();
  ASSERT_TRUE(moved.Trace(0.0, 1.0, z).ok());
  for (int i = 0; i < 10; ++i) EXPECT_EQ(z[i], expected[i]);
}

}  // namespace
}  // namespace nauplius::hamiltonian
