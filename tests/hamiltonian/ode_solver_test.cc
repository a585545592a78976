// The CVODES wrapper (hamiltonian/ode_solver.h) on the harmonic oscillator y'' = −y, whose
// flow, state-transition matrix and quadratures are closed forms: both methods, forward and
// backward, sensitivities, quadratures, dense output, and every failure status it promises.
#include "nauplius/hamiltonian/ode_solver.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace nauplius::hamiltonian {
namespace {

constexpr double kPi = std::numbers::pi;

// y = (a, b), a' = b, b' = −a; S' = A S (A = [[0, 1], [−1, 0]]); q' = a².
class Oscillator : public OdeProblem {
 public:
  int dim() const override { return 2; }
  int Rhs(double /*t*/, const double* y, double* ydot) override {
    ++calls;
    if (fail_after >= 0 && calls > fail_after) return -1;
    ydot[0] = y[1];
    ydot[1] = -y[0];
    return 0;
  }
  bool has_jacobian() const override { return true; }
  int Jacobian(double /*t*/, const double* /*y*/, double* j) override {
    j[0] = 0.0, j[1] = -1.0, j[2] = 1.0, j[3] = 0.0;  // column-major
    return 0;
  }
  int quadrature_dim() const override { return 1; }
  int QuadratureRhs(double /*t*/, const double* y, double* qdot) override {
    qdot[0] = y[0] * y[0];
    return 0;
  }
  int sensitivity_count() const override { return 2; }
  int SensitivityRhs(double /*t*/, const double* /*y*/, int count, const double* const* s,
                     double* const* sdot) override {
    for (int j = 0; j < count; ++j) {
      sdot[j][0] = s[j][1];
      sdot[j][1] = -s[j][0];
    }
    return 0;
  }
  long calls = 0;
  long fail_after = -1;
};

TEST(OdeSolverTest, FlowSensitivitiesAndQuadratureMatchTheClosedForms) {
  for (IntegrationMethod method : {IntegrationMethod::kAdams, IntegrationMethod::kBdf}) {
    IntegratorOptions options;
    options.method = method;
    options.rtol = 1e-11;
    options.atol = 1e-13;
    OdeSolver solver(options);
    Oscillator problem;
    const double t1 = 2.5;
    double y[2] = {1.0, 0.0};
    double s[4] = {1.0, 0.0, 0.0, 1.0};  // identity, column-major
    double q[1] = {0.0};
    const IntegrationStatus status = solver.Integrate(problem, 0.0, t1, y, s, q);
    ASSERT_TRUE(status.ok()) << status.message;
    const double tol = method == IntegrationMethod::kAdams ? 1e-8 : 1e-6;
    EXPECT_NEAR(y[0], std::cos(t1), tol);
    EXPECT_NEAR(y[1], -std::sin(t1), tol);
    // S(t) = [[cos, sin], [−sin, cos]]: column j is the image of e_j.
    EXPECT_NEAR(s[0], std::cos(t1), tol);
    EXPECT_NEAR(s[1], -std::sin(t1), tol);
    EXPECT_NEAR(s[2], std::sin(t1), tol);
    EXPECT_NEAR(s[3], std::cos(t1), tol);
    // ∫_0^t cos² = t/2 + sin(2t)/4.
    EXPECT_NEAR(q[0], t1 / 2 + std::sin(2 * t1) / 4, tol);
    EXPECT_NEAR(status.t_reached, t1, 1e-12);
    EXPECT_GT(status.steps, 0);
    EXPECT_GT(status.sensitivity_rhs_evaluations, 0);
  }
}

TEST(OdeSolverTest, BackwardIntegrationReturnsToTheStartAndReusesItsMemory) {
  OdeSolver solver;
  Oscillator problem;
  double y[2] = {0.3, -0.7};
  ASSERT_TRUE(solver.Integrate(problem, 0.0, 2 * kPi, y).ok());
  EXPECT_NEAR(y[0], 0.3, 1e-8);  // one period
  EXPECT_NEAR(y[1], -0.7, 1e-8);
  ASSERT_TRUE(solver.Integrate(problem, 2 * kPi, 0.5, y).ok());  // backward, same memory
  EXPECT_NEAR(y[0], 0.3 * std::cos(0.5) - 0.7 * std::sin(0.5), 1e-8);
  EXPECT_NEAR(y[1], -0.3 * std::sin(0.5) - 0.7 * std::cos(0.5), 1e-8);
}

TEST(OdeSolverTest, DenseOutputVisitsEveryRequestedTimeInOrder) {
  OdeSolver solver;
  Oscillator problem;
  double y[2] = {1.0, 0.0};
  std::vector<double> seen_t, seen_a;
  OutputRequest output;
  output.times = {0.0, 0.4, 1.1, 2.0};
  output.observer = [&](double t, const double* z) {
    seen_t.push_back(t);
    seen_a.push_back(z[0]);
  };
  ASSERT_TRUE(solver.Integrate(problem, 0.0, 2.0, y, nullptr, nullptr, &output).ok());
  ASSERT_EQ(seen_t.size(), 4u);
  for (std::size_t i = 0; i < seen_t.size(); ++i) {
    EXPECT_DOUBLE_EQ(seen_t[i], output.times[i]);
    EXPECT_NEAR(seen_a[i], std::cos(output.times[i]), 1e-8);
  }
  int steps = 0;
  output.times.clear();
  output.every_step = true;
  output.observer = [&](double, const double*) { ++steps; };
  y[0] = 1.0, y[1] = 0.0;
  const IntegrationStatus status =
      solver.Integrate(problem, 0.0, 2.0, y, nullptr, nullptr, &output);
  ASSERT_TRUE(status.ok());
  EXPECT_GE(steps, status.steps);  // at least once after each internal step
}

TEST(OdeSolverTest, FailuresAreStatusesNotCrashes) {
  Oscillator problem;
  {
    IntegratorOptions options;
    options.max_steps = 3;
    OdeSolver solver(options);
    double y[2] = {1.0, 0.0};
    const IntegrationStatus status = solver.Integrate(problem, 0.0, 100.0, y);
    EXPECT_EQ(status.code, IntegrationStatus::Code::kTooMuchWork) << status.message;
    EXPECT_LT(status.t_reached, 100.0);
  }
  {
    OdeSolver solver;
    double y[2] = {std::numeric_limits<double>::quiet_NaN(), 0.0};
    EXPECT_EQ(solver.Integrate(problem, 0.0, 1.0, y).code, IntegrationStatus::Code::kBadInput);
  }
  {
    OdeSolver solver;
    Oscillator failing;
    failing.fail_after = 20;
    double y[2] = {1.0, 0.0};
    const IntegrationStatus status = solver.Integrate(failing, 0.0, 10.0, y);
    // CVODES reports an unrecoverable right-hand side inside its corrector (Adams:
    // fixed-point iteration) as a corrector failure, elsewhere as a right-hand side failure.
    EXPECT_TRUE(status.code == IntegrationStatus::Code::kRhsFailure ||
                status.code == IntegrationStatus::Code::kConvergenceFailure)
        << IntegrationCodeName(status.code) << ": " << status.message;
    EXPECT_LT(status.t_reached, 10.0);
    EXPECT_FALSE(status.message.empty());
  }
  {
    IntegratorOptions options;
    options.stop = core::StopToken::After(0.0);
    options.stop.Cancel();
    OdeSolver solver(options);
    double y[2] = {1.0, 0.0};
    EXPECT_EQ(solver.Integrate(problem, 0.0, 1.0, y).code, IntegrationStatus::Code::kStopped);
  }
}

TEST(OdeSolverTest, BadOptionsAreInputErrors) {
  const auto bad = [](auto change) {
    IntegratorOptions options;
    change(options);
    EXPECT_THROW(ValidateOptions(options), std::invalid_argument);
    EXPECT_THROW(OdeSolver{options}, std::invalid_argument);
  };
  bad([](IntegratorOptions& o) { o.rtol = 0.0; });
  bad([](IntegratorOptions& o) { o.rtol = 1e-17; });
  bad([](IntegratorOptions& o) { o.atol = std::numeric_limits<double>::quiet_NaN(); });
  bad([](IntegratorOptions& o) { o.max_steps = 0; });
  bad([](IntegratorOptions& o) { o.max_steps = kMaxStepsLimit + 1; });
  EXPECT_EQ(ParseIntegrationMethod("bdf"), IntegrationMethod::kBdf);
  EXPECT_EQ(ParseIntegrationMethod("adams"), IntegrationMethod::kAdams);
  EXPECT_THROW(ParseIntegrationMethod("rk4"), std::invalid_argument);
  // Every status has its own name (the JSON's "termination").
  std::set<std::string> names;
  for (int c = 0; c <= static_cast<int>(IntegrationStatus::Code::kOtherFailure); ++c) {
    names.insert(IntegrationCodeName(static_cast<IntegrationStatus::Code>(c)));
  }
  EXPECT_EQ(names.size(), static_cast<std::size_t>(IntegrationStatus::Code::kOtherFailure) + 1);
  EXPECT_EQ(names.count(""), 0u);
}

}  // namespace
}  // namespace nauplius::hamiltonian
