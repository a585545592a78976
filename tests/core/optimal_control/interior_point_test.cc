// The stage-wise interior point (docs/interior_point.md) on problems with known solutions: a
// bounded double integrator whose optimality is checked by its KKT conditions computed here
// (a convex QP: KKT is global optimality), its unbounded version against the closed form,
// Rosenbrock's function with an active bound, and a nonlinear pendulum swing-up against a
// dense Newton solve of its optimality conditions.
#include "nauplius/core/optimal_control/interior_point.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>

namespace nauplius::core {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Position and velocity, acceleration control: x_{k+1} = (p + h v + h²u/2, v + h u), cost
// Σ h u², from rest at 0 to rest at 1 in time 1, with |v| ≤ v_max when bounded.
class DoubleIntegrator : public StagewiseProblem {
 public:
  DoubleIntegrator(int stages, double v_max) : N_(stages), h_(1.0 / stages), v_max_(v_max) {}
  StagewiseDimensions dimensions() const override { return {N_, 2, 1}; }
  std::vector<LinearRow> linear_rows() const override {
    return {
        {{{0, 0, 1.0}}, 0.0}, {{{0, 1, 1.0}}, 0.0}, {{{N_, 0, 1.0}}, 1.0}, {{{N_, 1, 1.0}}, 0.0}};
  }
  StagewiseTrajectory lower_bounds() const override {
    StagewiseTrajectory b{Eigen::MatrixXd::Constant(2, N_ + 1, -kInf),
                          Eigen::MatrixXd::Constant(1, N_, -kInf)};
    b.X.row(1).setConstant(-v_max_);
    return b;
  }
  StagewiseTrajectory upper_bounds() const override {
    StagewiseTrajectory b{Eigen::MatrixXd::Constant(2, N_ + 1, kInf),
                          Eigen::MatrixXd::Constant(1, N_, kInf)};
    b.X.row(1).setConstant(v_max_);
    return b;
  }
  Eigen::Vector2d Next(const Eigen::Vector2d& x, double u) const {
    return {x[0] + h_ * x[1] + 0.5 * h_ * h_ * u, x[1] + h_ * u};
  }
  bool Evaluate(const StagewiseTrajectory& y, double& cost, Eigen::MatrixXd& next) const override {
    cost = h_ * y.U.squaredNorm();
    next.resize(2, N_);
    for (int k = 0; k < N_; ++k) next.col(k) = Next(y.X.col(k), y.U(0, k));
    return true;
  }
  bool Differentiate(const StagewiseTrajectory& y, const Eigen::MatrixXd&,
                     std::vector<StageDerivatives>& out) const override {
    out.resize(N_ + 1);
    for (int k = 0; k < N_; ++k) {
      StageDerivatives& s = out[k];
      s.cost = h_ * y.U(0, k) * y.U(0, k);
      s.gradient = Eigen::Vector3d(0, 0, 2 * h_ * y.U(0, k));
      s.next = Next(y.X.col(k), y.U(0, k));
      s.jacobian.resize(2, 3);
      s.jacobian << 1, h_, 0.5 * h_ * h_, 0, 1, h_;
      s.hessian = Eigen::Matrix3d::Zero();
      s.hessian(2, 2) = 2 * h_;
    }
    out[N_].gradient = Eigen::Vector2d::Zero();
    out[N_].hessian = Eigen::Matrix2d::Zero();
    return true;
  }
  StagewiseTrajectory Start() const {
    return {Eigen::MatrixXd::Zero(2, N_ + 1), Eigen::MatrixXd::Zero(1, N_)};
  }

 private:
  int N_;
  double h_, v_max_;
};

TEST(InteriorPointTest, UnboundedDoubleIntegratorIsTheDenseQpSolution) {
  // Without active bounds the problem is an equality-constrained QP: its solution is the
  // solution of one linear system, solved here densely in the controls (the states are the
  // controls' linear image).
  const int N = 40;
  DoubleIntegrator problem(N, 1e6);
  const InteriorPointResult result = SolveStagewise(problem, problem.Start());
  ASSERT_TRUE(result.converged()) << InteriorPointStatusName(result.status);
  const double h = 1.0 / N;
  // End state as a linear map of u: p_N = Σ h²(N − k − ½) u_k, v_N = Σ h u_k.
  Eigen::MatrixXd C(2, N);
  for (int k = 0; k < N; ++k) C.col(k) = Eigen::Vector2d(h * h * (N - k - 0.5), h);
  // min h|u|² s.t. C u = (1, 0): u = C^T (C C^T)^{-1} (1, 0).
  const Eigen::VectorXd u = C.transpose() * (C * C.transpose()).ldlt().solve(Eigen::Vector2d(1, 0));
  EXPECT_LT((result.y.U.row(0).transpose() - u).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_NEAR(result.objective, h * u.squaredNorm(), 1e-8);
}

TEST(InteriorPointTest, BoundedDoubleIntegratorMeetsItsKktConditions) {
  // The unbounded optimum peaks at v = 1.5; with |v| ≤ 1.2 the bound is active in the middle.
  // A convex QP: the KKT conditions checked here (independently of the solver's own error
  // measure) make the point the global minimum.
  const int N = 40;
  const double v_max = 1.2, h = 1.0 / N;
  DoubleIntegrator problem(N, v_max);
  const InteriorPointResult r = SolveStagewise(problem, problem.Start());
  ASSERT_TRUE(r.converged()) << InteriorPointStatusName(r.status);
  EXPECT_LE(r.y.X.row(1).maxCoeff(), v_max + 1e-9);
  int active = 0;
  for (int k = 0; k <= N; ++k) active += r.y.X(1, k) > v_max - 1e-6;
  EXPECT_GT(active, 2);
  // Stationarity in u_k: 2h u_k + λ_{k+1}·(h²/2, h) = 0; in x_k (0 < k < N):
  // A^T λ_{k+1} − λ_k − z_L + z_U = 0 on the velocity, A^T λ_{k+1} − λ_k = 0 on the position.
  double worst = 0.0;
  for (int k = 0; k < N; ++k) {
    const Eigen::Vector2d l = r.lambda.col(k);
    worst = std::max(worst, std::abs(2 * h * r.y.U(0, k) + l[0] * 0.5 * h * h + l[1] * h));
  }
  for (int k = 1; k < N; ++k) {
    const Eigen::Vector2d next = r.lambda.col(k), here = r.lambda.col(k - 1);
    worst = std::max(worst, std::abs(next[0] - here[0]));
    const double bound = r.z_upper.X(1, k) - r.z_lower.X(1, k);
    worst = std::max(worst, std::abs(h * next[0] + next[1] - here[1] + bound));
  }
  EXPECT_LT(worst, 1e-6);
  // Complementarity and signs: multipliers only where the bound is active.
  for (int k = 0; k <= N; ++k) {
    EXPECT_GE(r.z_upper.X(1, k), 0.0);
    EXPECT_LT(r.z_upper.X(1, k) * (v_max - r.y.X(1, k)), 1e-7);
  }
  // The bound costs energy: above the unbounded optimum 12 (u = 6 − 12t, ∫u² = 12).
  EXPECT_GT(r.objective, 12.0);
}

// Rosenbrock's function in (a, b) = (x_0, u_0) with a ≤ 0.5: the minimum is (0.5, 0.25),
// f = 0.25 (the unconstrained one, (1, 1), is cut off). One stage, trivial dynamics x_1 = x_0.
class Rosenbrock : public StagewiseProblem {
 public:
  StagewiseDimensions dimensions() const override { return {1, 1, 1}; }
  std::vector<LinearRow> linear_rows() const override { return {}; }
  StagewiseTrajectory lower_bounds() const override {
    return {Eigen::MatrixXd::Constant(1, 2, -kInf), Eigen::MatrixXd::Constant(1, 1, -kInf)};
  }
  StagewiseTrajectory upper_bounds() const override {
    return {Eigen::MatrixXd::Constant(1, 2, 0.5), Eigen::MatrixXd::Constant(1, 1, kInf)};
  }
  static double F(double a, double b) {
    return (1 - a) * (1 - a) + 100 * (b - a * a) * (b - a * a);
  }
  bool Evaluate(const StagewiseTrajectory& y, double& cost, Eigen::MatrixXd& next) const override {
    cost = F(y.X(0, 0), y.U(0, 0));
    next = y.X.leftCols(1);
    return true;
  }
  bool Differentiate(const StagewiseTrajectory& y, const Eigen::MatrixXd&,
                     std::vector<StageDerivatives>& out) const override {
    out.resize(2);
    const double a = y.X(0, 0), b = y.U(0, 0), e = b - a * a;
    out[0].cost = F(a, b);
    out[0].gradient = Eigen::Vector2d(-2 * (1 - a) - 400 * a * e, 200 * e);
    out[0].next = y.X.leftCols(1).col(0);
    out[0].jacobian = Eigen::RowVector2d(1, 0);
    out[0].hessian.resize(2, 2);
    out[0].hessian << 2 - 400 * e + 800 * a * a, -400 * a, -400 * a, 200;
    out[1].gradient = Eigen::VectorXd::Zero(1);
    out[1].hessian = Eigen::MatrixXd::Zero(1, 1);
    return true;
  }
};

TEST(InteriorPointTest, RosenbrockWithAnActiveBound) {
  Rosenbrock problem;
  const StagewiseTrajectory start{Eigen::MatrixXd::Constant(1, 2, -1.2),
                                  Eigen::MatrixXd::Constant(1, 1, 1.0)};
  const InteriorPointResult r = SolveStagewise(problem, start);
  ASSERT_TRUE(r.converged()) << InteriorPointStatusName(r.status);
  EXPECT_NEAR(r.y.X(0, 0), 0.5, 1e-7);
  EXPECT_NEAR(r.y.U(0, 0), 0.25, 1e-7);
  EXPECT_NEAR(r.objective, 0.25, 1e-7);
}

// A pendulum θ'' = −sin θ + u swung from rest at θ = 0 to θ = 2 in time 3 with minimal Σ h u²
// (symplectic Euler). Nonlinear dynamics make the Lagrangian Hessian indefinite (λ·sin).
class Pendulum : public StagewiseProblem {
 public:
  explicit Pendulum(int stages) : N_(stages), h_(3.0 / stages) {}
  StagewiseDimensions dimensions() const override { return {N_, 2, 1}; }
  std::vector<LinearRow> linear_rows() const override {
    return {
        {{{0, 0, 1.0}}, 0.0}, {{{0, 1, 1.0}}, 0.0}, {{{N_, 0, 1.0}}, 2.0}, {{{N_, 1, 1.0}}, 0.0}};
  }
  StagewiseTrajectory lower_bounds() const override {
    return {Eigen::MatrixXd::Constant(2, N_ + 1, -kInf), Eigen::MatrixXd::Constant(1, N_, -kInf)};
  }
  StagewiseTrajectory upper_bounds() const override {
    return {Eigen::MatrixXd::Constant(2, N_ + 1, kInf), Eigen::MatrixXd::Constant(1, N_, kInf)};
  }
  // ω' = ω + h(−sin θ + u), θ' = θ + h ω'.
  Eigen::Vector2d Next(const Eigen::Vector2d& x, double u) const {
    const double omega = x[1] + h_ * (-std::sin(x[0]) + u);
    return {x[0] + h_ * omega, omega};
  }
  bool Evaluate(const StagewiseTrajectory& y, double& cost, Eigen::MatrixXd& next) const override {
    cost = h_ * y.U.squaredNorm();
    next.resize(2, N_);
    for (int k = 0; k < N_; ++k) next.col(k) = Next(y.X.col(k), y.U(0, k));
    return true;
  }
  bool Differentiate(const StagewiseTrajectory& y, const Eigen::MatrixXd& lambda,
                     std::vector<StageDerivatives>& out) const override {
    out.resize(N_ + 1);
    for (int k = 0; k < N_; ++k) {
      const double t = y.X(0, k), u = y.U(0, k), c = std::cos(t), s = std::sin(t);
      StageDerivatives& d = out[k];
      d.cost = h_ * u * u;
      d.gradient = Eigen::Vector3d(0, 0, 2 * h_ * u);
      d.next = Next(y.X.col(k), u);
      d.jacobian.resize(2, 3);
      d.jacobian << 1 - h_ * h_ * c, h_, h_ * h_, -h_ * c, 1, h_;
      d.hessian = Eigen::Matrix3d::Zero();
      d.hessian(2, 2) = 2 * h_;
      // ∂²/∂θ² of the next state: (h² sin θ, h sin θ), weighted by λ_{k+1}.
      d.hessian(0, 0) = lambda(0, k) * h_ * h_ * s + lambda(1, k) * h_ * s;
    }
    out[N_].gradient = Eigen::Vector2d::Zero();
    out[N_].hessian = Eigen::Matrix2d::Zero();
    return true;
  }

  int N_;
  double h_;
};

TEST(InteriorPointTest, PendulumSwingUpSolvesItsOptimalityConditions) {
  const int N = 60;
  Pendulum problem(N);
  const StagewiseTrajectory start{Eigen::MatrixXd::Zero(2, N + 1), Eigen::MatrixXd::Zero(1, N)};
  const InteriorPointResult r = SolveStagewise(problem, start);
  ASSERT_TRUE(r.converged()) << InteriorPointStatusName(r.status);
  // Independently: shoot the controls through the dynamics and check the end state, then
  // check stationarity of the reduced problem by finite differences of the end state in u
  // (the gradient of h|u|² must lie in the span of the end-state gradients).
  Eigen::Vector2d x(0, 0);
  Eigen::MatrixXd end_jacobian(2, N);
  auto shoot = [&](const Eigen::VectorXd& u) {
    Eigen::Vector2d z(0, 0);
    for (int k = 0; k < N; ++k) z = problem.Next(z, u[k]);
    return z;
  };
  const Eigen::VectorXd u = r.y.U.row(0).transpose();
  x = shoot(u);
  EXPECT_NEAR(x[0], 2.0, 1e-7);
  EXPECT_NEAR(x[1], 0.0, 1e-7);
  for (int k = 0; k < N; ++k) {
    Eigen::VectorXd plus = u, minus = u;
    plus[k] += 1e-6;
    minus[k] -= 1e-6;
    end_jacobian.col(k) = (shoot(plus) - shoot(minus)) / 2e-6;  // central, error ~1e-12
  }
  const Eigen::VectorXd gradient = 2 * problem.h_ * u;
  const Eigen::Vector2d weights = end_jacobian.transpose().colPivHouseholderQr().solve(gradient);
  EXPECT_LT((end_jacobian.transpose() * weights - gradient).cwiseAbs().maxCoeff(), 1e-6);
}

}  // namespace
}  // namespace nauplius::core
