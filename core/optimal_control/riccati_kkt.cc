#include "nauplius/core/optimal_control/riccati_kkt.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace nauplius::core {

namespace {

// An eigenvalue this small relative to the largest of its block is a zero pivot: the block is
// numerically singular and the inertia test fails (IP7), so δ_w or δ_c is raised. About 50
// rounding errors: the eigenvalues of a symmetric block are accurate to ε·‖block‖, and blocks
// next to active bounds carry barrier terms z/s of 1e14 and more beside pivots of order 1/h
// (measured: 82 next to 4e14 on the rotation; a relative 1e-12 called it zero and forced
// δ_w ≈ 1e3, gradient-like steps for hundreds of iterations).
constexpr double kSingular = 1e-14;

// The inertia of a symmetric matrix and its (pseudo-)inverse, from its eigendecomposition:
// small blocks (m × m pivots, the free start components, the Schur rows), where robustness
// matters more than the few microseconds.
KktInertia InertiaAndInverse(const Eigen::MatrixXd& matrix, Eigen::MatrixXd& inverse,
                             double nonzero_above = std::numeric_limits<double>::infinity()) {
  KktInertia inertia;
  if (matrix.rows() == 0) {
    inverse.resize(0, 0);
    return inertia;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(matrix);
  const Eigen::VectorXd& values = eigen.eigenvalues();
  const double threshold = std::min(kSingular * values.cwiseAbs().maxCoeff(), nonzero_above);
  Eigen::VectorXd reciprocal(values.size());
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    if (!(std::abs(values[i]) > threshold) || !std::isfinite(values[i])) {
      ++inertia.zero;
      reciprocal[i] = 0.0;
    } else {
      ++(values[i] > 0 ? inertia.positive : inertia.negative);
      reciprocal[i] = 1.0 / values[i];
    }
  }
  inverse = eigen.eigenvectors() * reciprocal.asDiagonal() * eigen.eigenvectors().transpose();
  return inertia;
}

void Add(KktInertia& total, const KktInertia& part) {
  total.positive += part.positive;
  total.negative += part.negative;
  total.zero += part.zero;
}

double& Entry(StagewiseTrajectory& y, int states, const LinearTerm& t) {
  return t.index < states ? y.X(t.index, t.stage) : y.U(t.index - states, t.stage);
}
double Entry(const StagewiseTrajectory& y, int states, const LinearTerm& t) {
  return t.index < states ? y.X(t.index, t.stage) : y.U(t.index - states, t.stage);
}

StagewiseTrajectory Zeros(const StagewiseDimensions& d) {
  return {Eigen::MatrixXd::Zero(d.states, d.stages + 1),
          Eigen::MatrixXd::Zero(d.controls, d.stages)};
}

}  // namespace

RiccatiKkt::RiccatiKkt(const StagewiseDimensions& dimensions, const std::vector<LinearRow>& rows)
    : dimensions_(dimensions), rows_(rows), stages_(dimensions.stages + 1) {
  const int n = dimensions.states, m = dimensions.controls, N = dimensions.stages;
  if (N < 1 || n < 1 || m < 1) throw std::invalid_argument("RiccatiKkt: empty dimensions");
  for (const LinearRow& row : rows_) {
    for (const LinearTerm& t : row.terms) {
      const bool state = t.index >= 0 && t.index < n && t.stage >= 0 && t.stage <= N;
      const bool control = t.index >= n && t.index < n + m && t.stage >= 0 && t.stage < N;
      if (!state && !control) throw std::invalid_argument("RiccatiKkt: a row term is out of range");
    }
  }
  ClassifyRows(rows_);
  pass_p_.resize(n, N + 1);
  pass_kappa_.resize(m, N);
}

void RiccatiKkt::ClassifyRows(const std::vector<LinearRow>& rows) {
  const int n = dimensions_.states;
  std::vector<bool> fixed(n, false);
  for (int i = 0; i < static_cast<int>(rows.size()); ++i) {
    const std::vector<LinearTerm>& terms = rows[i].terms;
    const bool one_start_state = terms.size() == 1 && terms[0].stage == 0 && terms[0].index < n &&
                                 terms[0].coefficient != 0.0;
    if (one_start_state && fixed[terms[0].index]) {
      repeated_.push_back(i);  // a second row fixing the same component says nothing new
    } else if (one_start_state) {
      fixed[terms[0].index] = true;
      fixing_.push_back(i);
      fixed_component_.push_back(terms[0].index);
    } else {
      schur_.push_back(i);
    }
  }
  for (int c = 0; c < n; ++c) {
    if (!fixed[c]) free_.push_back(c);
  }
}

bool RiccatiKkt::Factor(const std::vector<StageDerivatives>& stages,
                        const StagewiseTrajectory& sigma, double delta_w, double delta_c,
                        bool identity_hessian) {
  inertia_ = KktInertia{};
  rows_singular_ = false;
  if (!FactorStages(stages, sigma, delta_w, identity_hessian)) return false;
  if (!FactorStart()) return false;
  if (!FactorSchur(delta_c)) return false;
  return inertia_.zero == 0 && inertia_.negative == schur_rows();
}

// IP4 backward: the pivots R̄_k, gains K_k and cost-to-go Hessians P_k (IP5's inertia).
bool RiccatiKkt::FactorStages(const std::vector<StageDerivatives>& stages,
                              const StagewiseTrajectory& sigma, double delta_w,
                              bool identity_hessian) {
  const int n = dimensions_.states, m = dimensions_.controls, N = dimensions_.stages;
  Eigen::MatrixXd& last = stages_[N].P;
  last = identity_hessian ? Eigen::MatrixXd::Identity(n, n)
                          : Eigen::MatrixXd(stages[N].hessian.topLeftCorner(n, n));
  last.diagonal() += sigma.X.col(N) + Eigen::VectorXd::Constant(n, delta_w);
  Eigen::MatrixXd H(n + m, n + m);
  for (int k = N - 1; k >= 0; --k) {
    Stage& s = stages_[k];
    if (identity_hessian) {
      H.setIdentity();
    } else {
      H = stages[k].hessian;
    }
    H.diagonal().head(n) += sigma.X.col(k);
    H.diagonal().tail(m) += sigma.U.col(k);
    H.diagonal().array() += delta_w;
    s.A = stages[k].jacobian.leftCols(n);
    s.B = stages[k].jacobian.rightCols(m);
    const Eigen::MatrixXd& P = stages_[k + 1].P;
    const Eigen::MatrixXd PA = P * s.A, PB = P * s.B;
    const Eigen::MatrixXd Rbar = H.bottomRightCorner(m, m) + s.B.transpose() * PB;
    s.Sbar = H.bottomLeftCorner(m, n) + s.B.transpose() * PA;
    const KktInertia stage_inertia = InertiaAndInverse(0.5 * (Rbar + Rbar.transpose()), s.Rinv);
    Add(inertia_, stage_inertia);
    if (!s.Rinv.allFinite()) return false;
    s.K = -s.Rinv * s.Sbar;
    s.P = H.topLeftCorner(n, n) + s.A.transpose() * PA + s.Sbar.transpose() * s.K;
    s.P = 0.5 * (s.P + s.P.transpose()).eval();
  }
  return true;
}

// P_0 on the components no row fixes alone.
bool RiccatiKkt::FactorStart() {
  const Eigen::MatrixXd& P = stages_[0].P;
  const int f = static_cast<int>(free_.size());
  Eigen::MatrixXd block(f, f);
  for (int i = 0; i < f; ++i) {
    for (int j = 0; j < f; ++j) block(i, j) = P(free_[i], free_[j]);
  }
  Add(inertia_, InertiaAndInverse(block, start_inverse_));
  return start_inverse_.allFinite();
}

// IP6: the columns of Y, S = −G Y and (S + δ_c I)⁻¹; IP7: In(−(S + δ_c I)).
bool RiccatiKkt::FactorSchur(double delta_c) {
  const int p = schur_rows();
  if (p == 0) return true;
  schur_columns_.resize(p);
  const Eigen::MatrixXd no_defects = Eigen::MatrixXd::Zero(dimensions_.states, dimensions_.stages);
  const Eigen::VectorXd no_fixed = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(fixing_.size()));
  for (int i = 0; i < p; ++i) {
    StagewiseTrajectory g = Zeros(dimensions_);
    for (const LinearTerm& t : rows_[schur_[i]].terms)
      Entry(g, dimensions_.states, t) += t.coefficient;
    SolvePass(g, no_defects, no_fixed, schur_columns_[i], nullptr, nullptr);
  }
  Eigen::MatrixXd S(p, p);
  for (int j = 0; j < p; ++j) {
    for (int i = 0; i < p; ++i) S(j, i) = -RowTimes(schur_[j], schur_columns_[i]);
  }
  S = 0.5 * (S + S.transpose()).eval();
  Eigen::VectorXd added(p);
  for (int j = 0; j < p; ++j) {
    added[j] = delta_c + (row_regularization_.size() ? row_regularization_[schur_[j]] : 0.0);
  }
  Eigen::MatrixXd unused;
  rows_singular_ = InertiaAndInverse(S, unused).zero > 0;
  S.diagonal() += added;
  // A positive diagonal turns the zero eigenvalues of dependent rows positive, whatever S's
  // scale: eigenvalues above half the smallest added entry are not zero pivots.
  const double smallest = added.minCoeff();
  const double nonzero_above =
      smallest > 0.0 ? 0.5 * smallest : std::numeric_limits<double>::infinity();
  const KktInertia of_s = InertiaAndInverse(S, schur_inverse_, nonzero_above);
  Add(inertia_, KktInertia{of_s.negative, of_s.positive, of_s.zero});  // of −(S + δ_c I)
  return schur_inverse_.allFinite();
}

void RiccatiKkt::SolvePass(const StagewiseTrajectory& r, const Eigen::MatrixXd& defects,
                           const Eigen::VectorXd& fixed, StagewiseTrajectory& step,
                           Eigen::MatrixXd* lambda, Eigen::VectorXd* start_gradient) const {
  const int n = dimensions_.states, m = dimensions_.controls, N = dimensions_.stages;
  Eigen::MatrixXd& p = pass_p_;
  Eigen::MatrixXd& kappa = pass_kappa_;
  p.col(N) = r.X.col(N);
  Eigen::VectorXd e(n);
  for (int k = N - 1; k >= 0; --k) {
    const Stage& s = stages_[k];
    e.noalias() = stages_[k + 1].P * defects.col(k);
    e += p.col(k + 1);
    const Eigen::VectorXd rbar = r.U.col(k) + s.B.transpose() * e;
    kappa.col(k).noalias() = -s.Rinv * rbar;
    p.col(k) = r.X.col(k) + s.A.transpose() * e + s.Sbar.transpose() * kappa.col(k);
  }
  step.X.resize(n, N + 1);
  step.U.resize(m, N);
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(n);
  for (std::size_t i = 0; i < fixing_.size(); ++i) x0[fixed_component_[i]] = fixed[Eigen::Index(i)];
  const Eigen::VectorXd g_fixed = stages_[0].P * x0 + p.col(0);  // gradient before the free part
  Eigen::VectorXd rhs(static_cast<Eigen::Index>(free_.size()));
  for (std::size_t i = 0; i < free_.size(); ++i) rhs[Eigen::Index(i)] = g_fixed[free_[i]];
  const Eigen::VectorXd free_part = -start_inverse_ * rhs;
  for (std::size_t i = 0; i < free_.size(); ++i) x0[free_[i]] = free_part[Eigen::Index(i)];
  step.X.col(0) = x0;
  for (int k = 0; k < N; ++k) {
    const Stage& s = stages_[k];
    step.U.col(k).noalias() = s.K * step.X.col(k);
    step.U.col(k) += kappa.col(k);
    step.X.col(k + 1).noalias() = s.A * step.X.col(k);
    step.X.col(k + 1).noalias() += s.B * step.U.col(k);
    step.X.col(k + 1) += defects.col(k);
  }
  if (lambda) {
    lambda->resize(n, N);
    for (int k = 1; k <= N; ++k) {
      lambda->col(k - 1).noalias() = stages_[k].P * step.X.col(k);
      lambda->col(k - 1) += p.col(k);
    }
  }
  if (start_gradient) *start_gradient = stages_[0].P * step.X.col(0) + p.col(0);
}

void RiccatiKkt::AddRows(const Eigen::VectorXd& weights, StagewiseTrajectory& r) const {
  for (int i = 0; i < schur_rows(); ++i) {
    for (const LinearTerm& t : rows_[schur_[i]].terms) {
      Entry(r, dimensions_.states, t) += weights[i] * t.coefficient;
    }
  }
}

bool RiccatiKkt::schur_row(int row) const {
  return std::find(schur_.begin(), schur_.end(), row) != schur_.end();
}

double RiccatiKkt::RowTimes(int row, const StagewiseTrajectory& y) const {
  double sum = 0.0;
  for (const LinearTerm& t : rows_[row].terms)
    sum += t.coefficient * Entry(y, dimensions_.states, t);
  return sum;
}

void RiccatiKkt::Solve(const StagewiseTrajectory& r, const Eigen::MatrixXd& defects,
                       const Eigen::VectorXd& row_residuals, StagewiseTrajectory& step,
                       Eigen::MatrixXd& lambda, Eigen::VectorXd& nu) const {
  Eigen::VectorXd fixed(static_cast<Eigen::Index>(fixing_.size()));
  for (std::size_t i = 0; i < fixing_.size(); ++i) {
    const LinearTerm& t = rows_[fixing_[i]].terms[0];
    fixed[Eigen::Index(i)] = -row_residuals[fixing_[i]] / t.coefficient;
  }
  nu = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(rows_.size()));
  Eigen::VectorXd start_gradient;
  if (schur_rows() == 0) {
    SolvePass(r, defects, fixed, step, &lambda, &start_gradient);
  } else {
    StagewiseTrajectory first;
    SolvePass(r, defects, fixed, first, nullptr, nullptr);
    Eigen::VectorXd rhs(schur_rows());
    for (int j = 0; j < schur_rows(); ++j) {
      rhs[j] = RowTimes(schur_[j], first) + row_residuals[schur_[j]];
    }
    const Eigen::VectorXd weights = schur_inverse_ * rhs;
    StagewiseTrajectory with_rows = r;
    AddRows(weights, with_rows);
    SolvePass(with_rows, defects, fixed, step, &lambda, &start_gradient);
    for (int j = 0; j < schur_rows(); ++j) nu[schur_[j]] = weights[j];
  }
  for (std::size_t i = 0; i < fixing_.size(); ++i) {
    const LinearTerm& t = rows_[fixing_[i]].terms[0];
    nu[fixing_[i]] = -start_gradient[fixed_component_[i]] / t.coefficient;
  }
}

}  // namespace nauplius::core
