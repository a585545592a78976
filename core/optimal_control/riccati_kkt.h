// The Newton system of the stage-wise interior point (docs/interior_point.md, eq. IP3′) solved in
// O(N): a Riccati recursion over the stages (IP4) with the rows that fix one start state imposed
// at stage 0 and the other linear rows by a Schur complement (IP6); the inertia of the reduced
// KKT matrix from the recursion's pivots and the Schur complement's eigenvalues (IP5, IP7). A
// row that fixes a start component another row already fixes is redundant: it gets multiplier 0.
// Thread-compatible: an object touches only its own workspace.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "nauplius/core/optimal_control/stagewise_problem.h"

namespace nauplius::core {

struct KktInertia {
  int positive = 0, negative = 0, zero = 0;
};

class RiccatiKkt {
 public:
  // rows: the problem's linear rows (their coefficients; the values are not used).
  RiccatiKkt(const StagewiseDimensions& dimensions, const std::vector<LinearRow>& rows);

  // Factors the system whose stage blocks are H_k = hessian_k + diag(sigma_k) + δ_w I
  // (identity_hessian: I in place of hessian_k, for the least-squares multiplier estimate and
  // the minimum-norm steps of the restoration phase), with the dynamics
  // Jacobians of `stages` and δ_c on the Schur rows. Returns true when the reduced KKT matrix has
  // the inertia of a minimizer (IP7); false when it has not or is numerically singular.
  bool Factor(const std::vector<StageDerivatives>& stages, const StagewiseTrajectory& sigma,
              double delta_w, double delta_c, bool identity_hessian = false);
  const KktInertia& inertia() const { return inertia_; }
  // Adds D_i to the diagonal of the Schur system of row i (its δ_c), e.g. 1/Σ_p + 1/Σ_n of the
  // elastic slacks of docs/interior_point.md IP10. Size: one per row; rows that fix a start
  // component must have 0. Takes effect at the next Factor.
  void SetRowRegularization(const Eigen::VectorXd& d) { row_regularization_ = d; }
  // Row i is carried by the Schur complement (it does not fix one start component alone).
  bool schur_row(int row) const;
  // The last factorization's Schur complement S had a (near-)zero eigenvalue: δ_c > 0 needed.
  bool rows_singular() const { return rows_singular_; }
  int schur_rows() const { return static_cast<int>(schur_.size()); }

  // The step of IP3′ for linear terms r (trajectory-shaped), defects d_k = F_k − x_{k+1}
  // (n × N) and row residuals c = G v − b (one per row, in the rows' order). Outputs the step,
  // the new dynamics multipliers λ⁺ (n × N, column k − 1 for x_k) and row multipliers ν⁺.
  void Solve(const StagewiseTrajectory& r, const Eigen::MatrixXd& defects,
             const Eigen::VectorXd& row_residuals, StagewiseTrajectory& step,
             Eigen::MatrixXd& lambda, Eigen::VectorXd& nu) const;

 private:
  struct Stage {
    Eigen::MatrixXd A, B, K, Sbar, Rinv, P;  // P: cost-to-go Hessian P_k
  };
  // The rows that fix one component of x_0 alone, and the others (Schur rows).
  void ClassifyRows(const std::vector<LinearRow>& rows);
  bool FactorStages(const std::vector<StageDerivatives>& stages, const StagewiseTrajectory& sigma,
                    double delta_w, bool identity_hessian);
  bool FactorStart();
  bool FactorSchur(double delta_c);
  // Backward linear pass, the stage-0 solve with the fixed components `fixed`, forward pass.
  void SolvePass(const StagewiseTrajectory& r, const Eigen::MatrixXd& defects,
                 const Eigen::VectorXd& fixed, StagewiseTrajectory& step, Eigen::MatrixXd* lambda,
                 Eigen::VectorXd* start_gradient) const;
  // Adds Σ_i weight_i g_i to r (the Schur rows' terms).
  void AddRows(const Eigen::VectorXd& weights, StagewiseTrajectory& r) const;
  double RowTimes(int row, const StagewiseTrajectory& y) const;

  StagewiseDimensions dimensions_;
  std::vector<LinearRow> rows_;
  std::vector<int> fixing_;           // row indices fixing a start component
  std::vector<int> fixed_component_;  // the component each fixing row fixes
  std::vector<int> free_;             // the other start components
  std::vector<int> repeated_;         // rows fixing a component a fixing row already fixes
  std::vector<int> schur_;            // the remaining rows
  std::vector<Stage> stages_;         // 0 … N (stage N: P only)
  Eigen::MatrixXd start_inverse_;     // (P_0 restricted to the free components)⁻¹
  Eigen::MatrixXd schur_inverse_;     // (S + δ_c I)⁻¹
  std::vector<StagewiseTrajectory> schur_columns_;  // Y's columns (IP6)
  KktInertia inertia_;
  bool rows_singular_ = false;
  Eigen::VectorXd row_regularization_;  // per row, 0 if empty
  // SolvePass's p_k and κ_k (IP4), kept to avoid allocating them on every pass.
  mutable Eigen::MatrixXd pass_p_, pass_kappa_;
};

}  // namespace nauplius::core
