// The Riccati factorization of docs/interior_point.md (IP4–IP7) against a dense solve of the
// same KKT system, and its inertia against the dense KKT matrix's eigenvalues.
#include "nauplius/core/optimal_control/riccati_kkt.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

namespace nauplius::core {
namespace {

struct RandomSystem {
  StagewiseDimensions d{5, 3, 2};
  std::vector<StageDerivatives> stages;
  std::vector<LinearRow> rows;
  StagewiseTrajectory sigma, r;
  Eigen::MatrixXd defects;
  Eigen::VectorXd row_residuals;
};

// Random stage Hessians (symmetric, `shift` added to the diagonal: negative for indefinite
// ones), dynamics, and rows: x_0[0] fixed (a fixing row), x_N[1] + x_0[1] coupled, a row on a
// control of stage 2 and one over every stage's x[2] (like a phase condition).
RandomSystem MakeSystem(unsigned seed, double shift) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto random = [&](int rows, int cols) {
    Eigen::MatrixXd m(rows, cols);
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < cols; ++j) m(i, j) = normal(rng);
    }
    return m;
  };
  RandomSystem s;
  const int n = s.d.states, m = s.d.controls, N = s.d.stages;
  s.stages.resize(N + 1);
  for (int k = 0; k <= N; ++k) {
    const int size = k < N ? n + m : n;
    const Eigen::MatrixXd a = random(size, size);
    s.stages[k].hessian = a * a.transpose() / size + shift * Eigen::MatrixXd::Identity(size, size);
    if (k < N) s.stages[k].jacobian = random(n, n + m);
  }
  s.rows.push_back({{{0, 0, 1.0}}, 0.0});
  s.rows.push_back({{{0, 1, 1.0}, {N, 1, -1.0}}, 0.0});
  s.rows.push_back({{{2, n + 1, 2.0}}, 0.0});
  LinearRow phase;
  for (int k = 0; k <= N; ++k) phase.terms.push_back({k, 2, 0.5 + 0.1 * k});
  s.rows.push_back(phase);
  s.sigma = {random(n, N + 1).cwiseAbs(), random(m, N).cwiseAbs()};
  s.r = {random(n, N + 1), random(m, N)};
  s.defects = random(n, N);
  s.row_residuals = random(int(s.rows.size()), 1);
  return s;
}

// The dense KKT matrix over (v, λ, ν): v = (x_0, u_0, x_1, u_1, …, x_N).
struct Dense {
  Eigen::MatrixXd kkt;
  Eigen::VectorXd rhs;
  int variables = 0, dynamics = 0;
};
int Var(const StagewiseDimensions& d, int stage, int index) {
  return stage * (d.states + d.controls) + index;
}
Dense DenseSystem(const RandomSystem& s, double delta_w, double delta_c) {
  const int n = s.d.states, m = s.d.controls, N = s.d.stages;
  Dense dense;
  dense.variables = N * (n + m) + n;
  dense.dynamics = N * n;
  const int p = static_cast<int>(s.rows.size());
  const int size = dense.variables + dense.dynamics + p;
  dense.kkt = Eigen::MatrixXd::Zero(size, size);
  dense.rhs = Eigen::VectorXd::Zero(size);
  for (int k = 0; k <= N; ++k) {
    const int width = k < N ? n + m : n;
    const int at = Var(s.d, k, 0);
    dense.kkt.block(at, at, width, width) = s.stages[k].hessian;
    for (int i = 0; i < n; ++i) {
      dense.kkt(at + i, at + i) += s.sigma.X(i, k) + delta_w;
      dense.rhs[at + i] = -s.r.X(i, k);
    }
    if (k < N) {
      for (int i = 0; i < m; ++i) {
        dense.kkt(at + n + i, at + n + i) += s.sigma.U(i, k) + delta_w;
        dense.rhs[at + n + i] = -s.r.U(i, k);
      }
    }
  }
  // Dynamics rows: A Δx_k + B Δu_k − Δx_{k+1} = −d_k.
  for (int k = 0; k < N; ++k) {
    for (int r = 0; r < n; ++r) {
      const int row = dense.variables + k * n + r;
      for (int j = 0; j < n + m; ++j) {
        dense.kkt(row, Var(s.d, k, j)) = s.stages[k].jacobian(r, j);
        dense.kkt(Var(s.d, k, j), row) = s.stages[k].jacobian(r, j);
      }
      dense.kkt(row, Var(s.d, k + 1, r)) = -1.0;
      dense.kkt(Var(s.d, k + 1, r), row) = -1.0;
      dense.rhs[row] = -s.defects(r, k);
    }
  }
  for (int i = 0; i < p; ++i) {
    const int row = dense.variables + dense.dynamics + i;
    for (const LinearTerm& t : s.rows[i].terms) {
      dense.kkt(row, Var(s.d, t.stage, t.index)) += t.coefficient;
      dense.kkt(Var(s.d, t.stage, t.index), row) += t.coefficient;
    }
    dense.rhs[row] = -s.row_residuals[i];
  }
  // δ_c on the rows the Schur complement carries (all but the fixing row 0).
  for (int i = 1; i < p; ++i) {
    dense.kkt(dense.variables + dense.dynamics + i, dense.variables + dense.dynamics + i) =
        -delta_c;
  }
  return dense;
}

TEST(RiccatiKktTest, StepAndMultipliersEqualTheDenseSolve) {
  for (unsigned seed : {1u, 2u, 3u}) {
    for (double shift : {0.5, -0.3}) {
      const RandomSystem s = MakeSystem(seed, shift);
      RiccatiKkt kkt(s.d, s.rows);
      const double delta_c = 1e-3;
      kkt.Factor(s.stages, s.sigma, 0.0, delta_c);
      StagewiseTrajectory step;
      Eigen::MatrixXd lambda;
      Eigen::VectorXd nu;
      kkt.Solve(s.r, s.defects, s.row_residuals, step, lambda, nu);
      const Dense dense = DenseSystem(s, 0.0, delta_c);
      const Eigen::VectorXd exact = dense.kkt.fullPivLu().solve(dense.rhs);
      const int n = s.d.states, m = s.d.controls, N = s.d.stages;
      double worst = 0.0;
      for (int k = 0; k <= N; ++k) {
        for (int i = 0; i < n; ++i)
          worst = std::max(worst, std::abs(step.X(i, k) - exact[Var(s.d, k, i)]));
        if (k < N) {
          for (int i = 0; i < m; ++i) {
            worst = std::max(worst, std::abs(step.U(i, k) - exact[Var(s.d, k, n + i)]));
          }
        }
      }
      for (int k = 0; k < N; ++k) {
        for (int r = 0; r < n; ++r) {
          worst = std::max(worst, std::abs(lambda(r, k) - exact[dense.variables + k * n + r]));
        }
      }
      for (int i = 0; i < static_cast<int>(s.rows.size()); ++i) {
        worst = std::max(worst, std::abs(nu[i] - exact[dense.variables + dense.dynamics + i]));
      }
      // Both are backward-stable solves of a system with condition number ~1e3–1e5.
      EXPECT_LT(worst, 1e-8 * std::max(1.0, exact.cwiseAbs().maxCoeff()))
          << "seed " << seed << " shift " << shift;
    }
  }
}

TEST(RiccatiKktTest, InertiaIsTheDenseKktMatrixsLessTheEliminatedRows) {
  int correct = 0, wrong = 0;
  for (unsigned seed = 1; seed <= 12; ++seed) {
    for (double shift : {1.0, -0.2, -0.6}) {
      const RandomSystem s = MakeSystem(seed, shift);
      RiccatiKkt kkt(s.d, s.rows);
      const double delta_c = 1e-6;
      const bool minimizer = kkt.Factor(s.stages, s.sigma, 0.0, delta_c);
      const Dense dense = DenseSystem(s, 0.0, delta_c);
      const Eigen::VectorXd values =
          Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(dense.kkt).eigenvalues();
      const int positive = int((values.array() > 0).count());
      const int negative = int((values.array() < 0).count());
      // The dynamics rows and the fixing row are eliminated: each removes one positive and one
      // negative eigenvalue from the dense matrix (docs/interior_point.md IP7).
      const int eliminated = dense.dynamics + 1;
      EXPECT_EQ(kkt.inertia().positive, positive - eliminated) << seed << " " << shift;
      EXPECT_EQ(kkt.inertia().negative, negative - eliminated) << seed << " " << shift;
      EXPECT_EQ(minimizer, negative == eliminated + kkt.schur_rows());
      (minimizer ? correct : wrong)++;
    }
  }
  // The draws cover both outcomes, so the test checks the decision and not only one branch.
  EXPECT_GT(correct, 0);
  EXPECT_GT(wrong, 0);
}

}  // namespace
}  // namespace nauplius::core
