#include "nauplius/core/optimal_control/interior_point.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include "nauplius/core/optimal_control/riccati_kkt.h"

namespace nauplius::core {

namespace {

// Ipopt's defaults (Wächter and Biegler 2006, Table 1 and §3; Nocedal, Wächter and Waltz 2009
// for the adaptive barrier), which docs/interior_point.md IP7–IP10 follow.
constexpr double kTauMin = 0.99;            // fraction to the boundary
constexpr double kMuFactor = 0.2;           // κ_μ
constexpr double kMuPower = 1.5;            // θ_μ
constexpr double kBarrierErrorFactor = 10;  // κ_ε
constexpr double kScalingFloor = 100;       // s_max
constexpr double kSigmaBound = 1e10;        // κ_Σ
constexpr double kSwitchingPhi = 2.3, kSwitchingTheta = 1.1, kSwitchingDelta = 1.0;
constexpr double kArmijo = 1e-8, kGammaTheta = 1e-5, kGammaPhi = 1e-8, kGammaAlpha = 0.05;
constexpr int kMaxSecondOrderCorrections = 4;
constexpr double kSecondOrderProgress = 0.99;  // κ_soc
constexpr double kFirstDeltaW = 1e-4, kMinDeltaW = 1e-20, kMaxDeltaW = 1e40;
constexpr double kDeltaWDecrease = 1.0 / 3, kDeltaWIncrease = 8, kDeltaWFirstIncrease = 100;
constexpr double kDeltaC = 1e-8;
constexpr double kMultiplierEstimateMax = 1e3;  // constr_mult_init_max
constexpr double kFixedMuFactor = 0.8;          // adaptive_mu_monotone_init_factor
constexpr double kProgressMargin = 1e-5;        // filter_margin_fact
constexpr double kMuMaxFactor = 1e3;            // mu_max_fact
constexpr double kMuMax = 1e5;                  // mu_max
constexpr double kSigmaMin = 1e-6, kSigmaMax = 1e2;
constexpr int kQualitySectionSteps = 8;
constexpr int kRestorationIterations = 300;
constexpr double kRestorationTarget = 0.9;  // required_infeasibility_reduction
// The elastic penalty grows by this factor when the penalized problem converges with its rows
// still violated (IP10), up to kMaxPenalty.
constexpr double kPenaltyGrowth = 10, kMaxPenalty = 1e8;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

// All stage variables in one vector: the columns of X, then those of U.
Eigen::VectorXd Flat(const StagewiseTrajectory& y) {
  Eigen::VectorXd v(y.X.size() + y.U.size());
  v.head(y.X.size()) = y.X.reshaped();
  v.tail(y.U.size()) = y.U.reshaped();
  return v;
}
StagewiseTrajectory Shaped(const Eigen::VectorXd& v, const StagewiseDimensions& d) {
  const int nx = d.states * (d.stages + 1);
  return {v.head(nx).reshaped(d.states, d.stages + 1),
          v.tail(v.size() - nx).reshaped(d.controls, d.stages)};
}

// A primal point: stage variables v, elastic slacks p, n (zero for rows that are not elastic).
struct Point {
  Eigen::VectorXd v, p, n;
};

// A point with its values: cost f, defects F_k − x_{k+1}, row values G v − b.
struct Evaluated {
  Point x;
  double cost = 0.0;
  Eigen::MatrixXd defects;
  Eigen::VectorXd rows;
  bool valid = false;
};

// The Newton direction of IP3/IP10 with its multipliers.
struct Direction {
  Point dx;
  Eigen::VectorXd z_lower, z_upper, z_p, z_n;  // bound multiplier steps
  Eigen::MatrixXd lambda;                      // λ⁺
  Eigen::VectorXd nu;                          // ν⁺
};

// Ipopt's restoration problem over the same dynamics, rows and bounds: the cost replaced by
// ζ/2 Σ (D_i (v_i − v_R,i))², D_i = min(1, 1/|v_R,i|). Its stage Hessians are the original's
// with the original cost's curvature taken out (evaluated once with λ and once without).
class RestorationProblem : public StagewiseProblem {
 public:
  RestorationProblem(const StagewiseProblem& original, const Eigen::VectorXd& reference,
                     double zeta)
      : original_(original), reference_(reference), zeta_(zeta), d_(original.dimensions()) {
    weights_ = reference.cwiseAbs().cwiseMax(1.0).cwiseInverse().cwiseAbs2() * zeta;
  }
  StagewiseDimensions dimensions() const override { return d_; }
  std::vector<LinearRow> linear_rows() const override { return original_.linear_rows(); }
  StagewiseTrajectory lower_bounds() const override { return original_.lower_bounds(); }
  StagewiseTrajectory upper_bounds() const override { return original_.upper_bounds(); }
  bool Evaluate(const StagewiseTrajectory& y, double& cost, Eigen::MatrixXd& next) const override {
    double unused = 0.0;
    if (!original_.Evaluate(y, unused, next)) return false;
    const Eigen::VectorXd gap = Flat(y) - reference_;
    cost = 0.5 * gap.dot(weights_.cwiseProduct(gap));
    return true;
  }
  bool Differentiate(const StagewiseTrajectory& y, const Eigen::MatrixXd& lambda,
                     std::vector<StageDerivatives>& out) const override {
    std::vector<StageDerivatives> cost_only;
    if (!original_.Differentiate(y, lambda, out)) return false;
    if (!original_.Differentiate(y, Eigen::MatrixXd::Zero(lambda.rows(), lambda.cols()), cost_only))
      return false;
    const StagewiseTrajectory gap = Shaped(Flat(y) - reference_, d_);
    const StagewiseTrajectory w = Shaped(weights_, d_);
    const int n = d_.states;
    for (int k = 0; k <= d_.stages; ++k) {
      StageDerivatives& s = out[k];
      s.hessian -= cost_only[k].hessian;
      const int size = static_cast<int>(s.gradient.size());
      Eigen::VectorXd g(size), h(size);
      g.head(n) = w.X.col(k).cwiseProduct(gap.X.col(k));
      h.head(n) = w.X.col(k);
      if (k < d_.stages) {
        g.tail(d_.controls) = w.U.col(k).cwiseProduct(gap.U.col(k));
        h.tail(d_.controls) = w.U.col(k);
      }
      s.gradient = g;
      s.hessian.diagonal() += h;
      s.cost = 0.0;
    }
    return true;
  }

 private:
  const StagewiseProblem& original_;
  Eigen::VectorXd reference_, weights_;
  double zeta_;
  StagewiseDimensions d_;
};

class InteriorPoint {
 public:
  InteriorPoint(const StagewiseProblem& problem, const InteriorPointOptions& options)
      : problem_(problem),
        options_(options),
        d_(problem.dimensions()),
        rows_(problem.linear_rows()),
        lower_(Flat(problem.lower_bounds())),
        upper_(Flat(problem.upper_bounds())),
        kkt_(d_, rows_),
        stages_(d_.stages + 1) {
    if (lower_.size() != Size() || upper_.size() != Size() ||
        (lower_.array() > upper_.array()).any()) {
      throw std::invalid_argument("SolveStagewise: bounds of the wrong shape or crossed");
    }
    has_lower_ = lower_.array().isFinite();
    has_upper_ = upper_.array().isFinite();
    bounds_ = static_cast<int>(has_lower_.count() + has_upper_.count());
    elastic_ = Eigen::Array<bool, Eigen::Dynamic, 1>::Constant(Rows(), false);
    for (int i = 0; i < Rows(); ++i) elastic_[i] = options.elastic_rows && kkt_.schur_row(i);
    penalty_ = options.elastic_penalty;
  }

  InteriorPointResult Run(const StagewiseTrajectory& start) {
    InteriorPointResult result;
    if (!Initialize(start)) {
      result.status = InteriorPointStatus::kEvaluationFailure;
      return Finish(result);
    }
    for (int iteration = 0;; ++iteration) {
      result.iterations = iteration;
      if (!Differentiate()) {
        result.status = InteriorPointStatus::kEvaluationFailure;
        break;
      }
      const double error = Error(0.0);
      if (error <= options_.tolerance && Violation() <= options_.constraint_tolerance) {
        result.status = InteriorPointStatus::kConverged;
        break;
      }
      if (error <= options_.tolerance) RaisePenalty();
      const StagewiseTrajectory y = Shaped(here_.x.v, d_);
      if (options_.callback &&
          !options_.callback({iteration, here_.cost, Violation(), error, mu_, &y})) {
        result.status = InteriorPointStatus::kStoppedByCallback;
        break;
      }
      if (iteration >= options_.max_iterations) {
        result.status = InteriorPointStatus::kMaxIterations;
        break;
      }
      UpdateBarrier();
      if (!ComputeStep()) {
        result.status = InteriorPointStatus::kFactorizationFailure;
        break;
      }
      const bool moved = LineSearch() || (options_.restoration && Restore());
      Trace(
          fmt::format("{:4d} f {:.8g} violation {:.2e} error {:.2e} mu {:.1e} delta_w {:.1e} "
                      "alpha {:.1e} |d| {:.1e} penalty {:.0e}{}",
                      iteration, here_.cost, Violation(), error, mu_, last_delta_w_, last_alpha_,
                      step_.dx.v.cwiseAbs().maxCoeff(), penalty_, moved ? "" : " (no step)"));
      if (!moved) {
        result.status = InteriorPointStatus::kLineSearchFailure;
        break;
      }
    }
    return Finish(result);
  }

 private:
  Eigen::Index Size() const {
    return Eigen::Index(d_.states) * (d_.stages + 1) + Eigen::Index(d_.controls) * d_.stages;
  }
  int Rows() const { return static_cast<int>(rows_.size()); }
  void Trace(const std::string& line) const {
    if (options_.trace) options_.trace(line);
  }

  // The start moved inside its bounds, the slacks of the elastic rows set to the barrier
  // problem's minimizer for the rows' residuals, z = 1 (or μ/s), the multipliers by least
  // squares.
  bool Initialize(const StagewiseTrajectory& start) {
    if (start.X.rows() != d_.states || start.X.cols() != d_.stages + 1 ||
        start.U.rows() != d_.controls || start.U.cols() != d_.stages) {
      throw std::invalid_argument("SolveStagewise: the start has the wrong shape");
    }
    mu_ = options_.mu_init;
    Point x{Flat(start), Eigen::VectorXd::Zero(Rows()), Eigen::VectorXd::Zero(Rows())};
    PushInside(x.v);
    here_ = Evaluate(x);
    if (!here_.valid) return false;
    SetSlacks(here_);
    z_lower_ = z_upper_ = Eigen::VectorXd::Zero(Size());
    for (Eigen::Index i = 0; i < Size(); ++i) {
      const bool from_mu = options_.mu_based_bound_multipliers;
      if (has_lower_[i]) z_lower_[i] = from_mu ? mu_ / (here_.x.v[i] - lower_[i]) : 1.0;
      if (has_upper_[i]) z_upper_[i] = from_mu ? mu_ / (upper_[i] - here_.x.v[i]) : 1.0;
    }
    z_p_ = z_n_ = Eigen::VectorXd::Zero(Rows());
    for (int i = 0; i < Rows(); ++i) {
      if (!elastic_[i]) continue;
      z_p_[i] = mu_ / here_.x.p[i];
      z_n_[i] = mu_ / here_.x.n[i];
    }
    lambda_ = Eigen::MatrixXd::Zero(d_.states, d_.stages);
    nu_ = Eigen::VectorXd::Zero(Rows());
    if (!Differentiate()) return false;
    EstimateMultipliers();
    if (bounds_ > 0) mu_max_ = std::min(kMuMax, kMuMaxFactor * AverageComplementarity());
    return true;
  }

  // Ipopt's bound push: at least min(κ max(1, |bound|), κ (hi − lo)) inside each finite bound.
  void PushInside(Eigen::VectorXd& v) const {
    const double kappa = options_.bound_push;
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      const double width = upper_[i] - lower_[i];
      double low = -kInfinity, high = kInfinity;
      if (has_lower_[i]) {
        low = lower_[i] + std::min(kappa * std::max(1.0, std::abs(lower_[i])), kappa * width);
      }
      if (has_upper_[i]) {
        high = upper_[i] - std::min(kappa * std::max(1.0, std::abs(upper_[i])), kappa * width);
      }
      v[i] = low <= high ? std::clamp(v[i], low, high) : 0.5 * (lower_[i] + upper_[i]);
    }
  }

  // Slacks with p − n = G v − b minimizing ρ(p + n) − μ(ln p + ln n) (Ipopt's restoration
  // phase initializes its slacks the same way): n = (μ − ρc)/(2ρ) + √(((μ − ρc)/(2ρ))² + μc/(2ρ)).
  void SetSlacks(Evaluated& e) const {
    for (int i = 0; i < Rows(); ++i) {
      if (!elastic_[i]) continue;
      const double c = e.rows[i], a = (mu_ - penalty_ * c) / (2 * penalty_);
      e.x.n[i] = a + std::sqrt(a * a + mu_ * c / (2 * penalty_));
      e.x.p[i] = c + e.x.n[i];
    }
  }

  // λ, ν minimizing ‖∇f + Jᵀλ + Gᵀν − z_L + z_U‖ (the step of IP3′ with H = I and no
  // residuals); dropped when larger than Ipopt's bound.
  void EstimateMultipliers() {
    const StagewiseTrajectory no_sigma = Shaped(Eigen::VectorXd::Zero(Size()), d_);
    kkt_.SetRowRegularization(Eigen::VectorXd());
    if (!kkt_.Factor(stages_, no_sigma, 0.0, 0.0, /*identity_hessian=*/true)) return;
    const StagewiseTrajectory r = Shaped(gradient_ - z_lower_ + z_upper_, d_);
    StagewiseTrajectory step;
    Eigen::MatrixXd lambda;
    Eigen::VectorXd nu;
    kkt_.Solve(r, Eigen::MatrixXd::Zero(d_.states, d_.stages), Eigen::VectorXd::Zero(Rows()), step,
               lambda, nu);
    const double largest =
        std::max(lambda.cwiseAbs().maxCoeff(), nu.size() ? nu.cwiseAbs().maxCoeff() : 0.0);
    if (largest <= kMultiplierEstimateMax && lambda.allFinite() && nu.allFinite()) {
      lambda_ = lambda;
      // Elastic rows' multipliers lie in [−ρ, ρ] (their slacks' stationarity).
      nu_ = nu.cwiseMax(-penalty_).cwiseMin(penalty_);
    }
  }

  Evaluated Evaluate(const Point& x) const {
    Evaluated e;
    e.x = x;
    const StagewiseTrajectory y = Shaped(x.v, d_);
    Eigen::MatrixXd next;
    if (!problem_.Evaluate(y, e.cost, next) || !std::isfinite(e.cost) || !next.allFinite()) {
      return e;
    }
    e.defects = next - y.X.rightCols(d_.stages);
    e.rows.resize(Rows());
    for (int i = 0; i < Rows(); ++i) {
      double sum = -rows_[i].value;
      for (const LinearTerm& t : rows_[i].terms) sum += t.coefficient * x.v[FlatIndex(t)];
      e.rows[i] = sum;
    }
    e.valid = true;
    return e;
  }
  Eigen::Index FlatIndex(const LinearTerm& t) const {
    return t.index < d_.states ? Eigen::Index(t.stage) * d_.states + t.index
                               : Eigen::Index(d_.states) * (d_.stages + 1) +
                                     Eigen::Index(t.stage) * d_.controls + t.index - d_.states;
  }

  // The row residuals of the (elastic) problem: G v − b − p + n.
  Eigen::VectorXd Residuals(const Evaluated& e) const { return e.rows - e.x.p + e.x.n; }
  double Theta(const Evaluated& e) const {
    return e.defects.cwiseAbs().sum() + Residuals(e).cwiseAbs().sum();
  }
  // max |c| of the problem itself (the rows without their slacks).
  double Violation() const {
    double worst = here_.defects.size() ? here_.defects.cwiseAbs().maxCoeff() : 0.0;
    if (Rows()) worst = std::max(worst, here_.rows.cwiseAbs().maxCoeff());
    return worst;
  }

  // The stages' derivatives at the current point with λ_, the objective gradient and ∇L.
  bool Differentiate() {
    if (!problem_.Differentiate(Shaped(here_.x.v, d_), lambda_, stages_)) return false;
    const int n = d_.states, m = d_.controls, N = d_.stages;
    StagewiseTrajectory g{Eigen::MatrixXd(n, N + 1), Eigen::MatrixXd(m, N)};
    StagewiseTrajectory jl{Eigen::MatrixXd::Zero(n, N + 1), Eigen::MatrixXd::Zero(m, N)};
    for (int k = 0; k < N; ++k) {
      g.X.col(k) = stages_[k].gradient.head(n);
      g.U.col(k) = stages_[k].gradient.tail(m);
      const Eigen::VectorXd jt = stages_[k].jacobian.transpose() * lambda_.col(k);
      jl.X.col(k) += jt.head(n);
      jl.U.col(k) += jt.tail(m);
      jl.X.col(k + 1) -= lambda_.col(k);
    }
    g.X.col(N) = stages_[N].gradient.head(n);
    gradient_ = Flat(g);
    lagrangian_gradient_ = gradient_ + Flat(jl) - z_lower_ + z_upper_;
    for (int i = 0; i < Rows(); ++i) {
      for (const LinearTerm& t : rows_[i].terms) {
        lagrangian_gradient_[FlatIndex(t)] += nu_[i] * t.coefficient;
      }
    }
    return gradient_.allFinite() && lagrangian_gradient_.allFinite();
  }

  // The slacks' stationarity ρ − ν − z_p and ρ + ν − z_n (zero for rows that are not elastic).
  Eigen::VectorXd SlackDual(bool lower_slack) const {
    Eigen::VectorXd r = Eigen::VectorXd::Zero(Rows());
    for (int i = 0; i < Rows(); ++i) {
      if (elastic_[i])
        r[i] = lower_slack ? penalty_ - nu_[i] - z_p_[i] : penalty_ + nu_[i] - z_n_[i];
    }
    return r;
  }

  // E_μ of IP9, over the stage variables and the elastic slacks.
  double Error(double mu) const {
    const int slacks = 2 * static_cast<int>(elastic_.count());
    const double multipliers = lambda_.size() + nu_.size() + bounds_ + slacks;
    const double z_sum = z_lower_.cwiseAbs().sum() + z_upper_.cwiseAbs().sum() +
                         z_p_.cwiseAbs().sum() + z_n_.cwiseAbs().sum();
    const double s_d =
        std::max(kScalingFloor, (lambda_.cwiseAbs().sum() + nu_.cwiseAbs().sum() + z_sum) /
                                    std::max(1.0, multipliers)) /
        kScalingFloor;
    const double s_c =
        std::max(kScalingFloor, z_sum / std::max(1, bounds_ + slacks)) / kScalingFloor;
    double complementarity = 0.0;
    ForEachComplementarity([&](double product) {
      complementarity = std::max(complementarity, std::abs(product - mu));
    });
    double dual = lagrangian_gradient_.cwiseAbs().maxCoeff();
    if (slacks)
      dual = std::max(
          {dual, SlackDual(true).cwiseAbs().maxCoeff(), SlackDual(false).cwiseAbs().maxCoeff()});
    double primal = here_.defects.size() ? here_.defects.cwiseAbs().maxCoeff() : 0.0;
    if (Rows()) primal = std::max(primal, Residuals(here_).cwiseAbs().maxCoeff());
    return std::max({dual / s_d, primal, complementarity / s_c});
  }

  // Calls f(s·z) for every bound and every elastic slack.
  template <typename F>
  void ForEachComplementarity(F f) const {
    const Eigen::VectorXd& v = here_.x.v;
    for (Eigen::Index i = 0; i < Size(); ++i) {
      if (has_lower_[i]) f((v[i] - lower_[i]) * z_lower_[i]);
      if (has_upper_[i]) f((upper_[i] - v[i]) * z_upper_[i]);
    }
    for (int i = 0; i < Rows(); ++i) {
      if (!elastic_[i]) continue;
      f(here_.x.p[i] * z_p_[i]);
      f(here_.x.n[i] * z_n_[i]);
    }
  }
  double AverageComplementarity() const {
    double sum = 0.0;
    int count = 0;
    ForEachComplementarity([&](double product) {
      sum += product;
      ++count;
    });
    return count ? sum / count : 0.0;
  }
  bool HasBarrier() const { return bounds_ > 0 || elastic_.any(); }

  // IP10: the elastic problem converged with its rows still violated: a larger penalty.
  void RaisePenalty() {
    if (!elastic_.any() || penalty_ >= kMaxPenalty) return;
    penalty_ *= kPenaltyGrowth;
    Trace(fmt::format("penalty raised to {:.0e}", penalty_));
  }

  // The barrier parameter (IP8). Monotone: μ falls while the barrier problem is solved to κ_ε μ.
  // Adaptive (Nocedal, Wächter, Waltz 2009; Ipopt's mu_strategy adaptive with its default
  // obj-constr-filter globalization): in free mode μ comes from the quality-function oracle
  // (ComputeStep) as long as each iterate improves the objective f or the violation θ on every
  // earlier free-mode iterate (a filter of (f, θ) pairs with margin 1e-5 min(1, θ)); otherwise
  // μ is fixed at 0.8 × the average complementarity and updated monotonically until an iterate
  // passes that filter again.
  void UpdateBarrier() {
    const double floor = options_.tolerance / 10;
    if (options_.adaptive_barrier && HasBarrier()) {
      const bool progress = SufficientProgress();
      if (free_mode_ && !progress) {
        free_mode_ = false;
        mu_ = std::max(floor, kFixedMuFactor * AverageComplementarity());
        filter_.clear();
        return;
      }
      if (free_mode_ || progress) {
        free_mode_ = true;
        RememberProgress();
        return;
      }
    }
    while (mu_ > floor && Error(mu_) <= kBarrierErrorFactor * mu_) {
      mu_ = std::max(floor, std::min(kMuFactor * mu_, std::pow(mu_, kMuPower)));
      filter_.clear();
    }
  }
  double ProgressMargin() const { return kProgressMargin * std::min(1.0, Theta(here_)); }
  bool SufficientProgress() const {
    const double f = here_.cost + ProgressMargin(), theta = Theta(here_) + ProgressMargin();
    return std::none_of(progress_filter_.begin(), progress_filter_.end(),
                        [&](const auto& e) { return f >= e.first && theta >= e.second; });
  }
  void RememberProgress() {
    progress_filter_.emplace_back(here_.cost - ProgressMargin(), Theta(here_) - ProgressMargin());
  }

  // φ_μ: the objective with the elastic penalty and the barrier terms.
  double Barrier(const Point& x, double cost) const {
    double phi = cost;
    for (Eigen::Index i = 0; i < Size(); ++i) {
      if (has_lower_[i]) phi -= mu_ * std::log(x.v[i] - lower_[i]);
      if (has_upper_[i]) phi -= mu_ * std::log(upper_[i] - x.v[i]);
    }
    for (int i = 0; i < Rows(); ++i) {
      if (elastic_[i])
        phi += penalty_ * (x.p[i] + x.n[i]) - mu_ * (std::log(x.p[i]) + std::log(x.n[i]));
    }
    return phi;
  }

  // ∇φ_μ·Δ, over the stage variables and the slacks.
  double Slope(const Direction& d) const {
    const Eigen::VectorXd& v = here_.x.v;
    double slope = gradient_.dot(d.dx.v);
    for (Eigen::Index i = 0; i < Size(); ++i) {
      if (has_lower_[i]) slope -= mu_ / (v[i] - lower_[i]) * d.dx.v[i];
      if (has_upper_[i]) slope += mu_ / (upper_[i] - v[i]) * d.dx.v[i];
    }
    for (int i = 0; i < Rows(); ++i) {
      if (!elastic_[i]) continue;
      slope +=
          (penalty_ - mu_ / here_.x.p[i]) * d.dx.p[i] + (penalty_ - mu_ / here_.x.n[i]) * d.dx.n[i];
    }
    return slope;
  }

  // IP3/IP10: the inertia-corrected factorization (IP7) and the step for the chosen μ.
  bool ComputeStep() {
    Eigen::VectorXd sigma = Eigen::VectorXd::Zero(Size());
    const Eigen::VectorXd& v = here_.x.v;
    for (Eigen::Index i = 0; i < Size(); ++i) {
      if (has_lower_[i]) sigma[i] += z_lower_[i] / (v[i] - lower_[i]);
      if (has_upper_[i]) sigma[i] += z_upper_[i] / (upper_[i] - v[i]);
    }
    Eigen::VectorXd regularization = Eigen::VectorXd::Zero(Rows());
    for (int i = 0; i < Rows(); ++i) {
      if (elastic_[i]) regularization[i] = here_.x.p[i] / z_p_[i] + here_.x.n[i] / z_n_[i];
    }
    kkt_.SetRowRegularization(regularization);
    if (!FactorWithInertiaCorrection(Shaped(sigma, d_))) return false;
    if (options_.adaptive_barrier && free_mode_ && HasBarrier()) {
      const double chosen = QualityFunctionBarrier();
      if (chosen != mu_) filter_.clear();
      mu_ = chosen;
    }
    step_ = DirectionFor(mu_, here_.defects, Residuals(here_));
    return step_.dx.v.allFinite() && step_.dx.p.allFinite() && step_.dx.n.allFinite();
  }

  // The step for barrier μ with the constraint residuals `defects` and `residuals` (the
  // current ones, or a second-order correction's): the Riccati solve with the slacks
  // eliminated (IP10), then the slacks' and the bound multipliers' steps.
  Direction DirectionFor(double mu, const Eigen::MatrixXd& defects,
                         const Eigen::VectorXd& residuals) {
    const Point& x = here_.x;
    Eigen::VectorXd r = gradient_;
    for (Eigen::Index i = 0; i < Size(); ++i) {
      if (has_lower_[i]) r[i] -= mu / (x.v[i] - lower_[i]);
      if (has_upper_[i]) r[i] += mu / (upper_[i] - x.v[i]);
    }
    Eigen::VectorXd rows = residuals;
    for (int i = 0; i < Rows(); ++i) {
      if (!elastic_[i]) continue;
      const double sp = z_p_[i] / x.p[i], sn = z_n_[i] / x.n[i];
      rows[i] -= (mu / x.p[i] - penalty_) / sp - (mu / x.n[i] - penalty_) / sn;
    }
    Direction d;
    StagewiseTrajectory shaped;
    kkt_.Solve(Shaped(r, d_), defects, rows, shaped, d.lambda, d.nu);
    d.dx.v = Flat(shaped);
    d.dx.p = d.dx.n = Eigen::VectorXd::Zero(Rows());
    for (int i = 0; i < Rows(); ++i) {
      if (!elastic_[i]) continue;
      const double sp = z_p_[i] / x.p[i], sn = z_n_[i] / x.n[i];
      d.dx.p[i] = (d.nu[i] - penalty_ + mu / x.p[i]) / sp;
      d.dx.n[i] = (-d.nu[i] - penalty_ + mu / x.n[i]) / sn;
    }
    SetMultiplierSteps(mu, d);
    return d;
  }

  // Δz of IP3 for the step Δx and barrier μ.
  void SetMultiplierSteps(double mu, Direction& d) const {
    const Point& x = here_.x;
    d.z_lower = d.z_upper = Eigen::VectorXd::Zero(Size());
    for (Eigen::Index i = 0; i < Size(); ++i) {
      if (has_lower_[i]) {
        const double s = x.v[i] - lower_[i];
        d.z_lower[i] = mu / s - z_lower_[i] - z_lower_[i] / s * d.dx.v[i];
      }
      if (has_upper_[i]) {
        const double s = upper_[i] - x.v[i];
        d.z_upper[i] = mu / s - z_upper_[i] + z_upper_[i] / s * d.dx.v[i];
      }
    }
    d.z_p = d.z_n = Eigen::VectorXd::Zero(Rows());
    for (int i = 0; i < Rows(); ++i) {
      if (!elastic_[i]) continue;
      d.z_p[i] = mu / x.p[i] - z_p_[i] - z_p_[i] / x.p[i] * d.dx.p[i];
      d.z_n[i] = mu / x.n[i] - z_n_[i] - z_n_[i] / x.n[i] * d.dx.n[i];
    }
  }

  // Ipopt's quality-function oracle: the step is affine in μ, Δ(μ) = Δ_aff + μ Δ_cen, so one
  // factorization gives every candidate μ = σ × average complementarity; σ ∈ [1e-6, 100]
  // minimizes the predicted KKT error of the step taken to its fraction-to-the-boundary
  // lengths α_P, α_D:
  //   q(σ) = (1 − α_D)² ‖∇L‖²/n + (1 − α_P)² ‖c‖²/m + ‖(s + α_PΔs)(z + α_DΔz)‖²/#bounds,
  // by golden section in log σ.
  double QualityFunctionBarrier() {
    const double floor = options_.tolerance / 10;
    const Direction affine = DirectionFor(0.0, here_.defects, Residuals(here_));
    const Direction unit = DirectionFor(1.0, here_.defects, Residuals(here_));
    const double average = AverageComplementarity();
    const double dual = lagrangian_gradient_.squaredNorm() / std::max<Eigen::Index>(1, Size());
    const double primal = (here_.defects.squaredNorm() + Residuals(here_).squaredNorm()) /
                          std::max<Eigen::Index>(1, here_.defects.size() + Rows());
    auto quality = [&](double log_sigma) {
      const double mu = std::exp(log_sigma) * average;
      const Direction d = Combine(affine, unit, mu);
      const double alpha_p = PrimalStepLength(d, mu), alpha_d = DualStepLength(d, mu);
      double complementarity = 0.0;
      int count = 0;
      ForEachComplementarityAfter(d, alpha_p, alpha_d, [&](double product) {
        complementarity += product * product;
        ++count;
      });
      return std::pow(1 - alpha_d, 2) * dual + std::pow(1 - alpha_p, 2) * primal +
             complementarity / std::max(1, count);
    };
    double low = std::log(kSigmaMin), high = std::log(kSigmaMax);
    if (quality(0.0) <= quality(1e-2)) {
      high = 0.0;
    } else {
      low = 0.0;
    }
    const double golden = 0.5 * (std::sqrt(5.0) - 1);
    double a = high - golden * (high - low), b = low + golden * (high - low);
    double qa = quality(a), qb = quality(b);
    for (int i = 0; i < kQualitySectionSteps; ++i) {
      if (qa <= qb) {
        high = b, b = a, qb = qa;
        a = high - golden * (high - low);
        qa = quality(a);
      } else {
        low = a, a = b, qa = qb;
        b = low + golden * (high - low);
        qb = quality(b);
      }
    }
    double best = qa <= qb ? a : b;
    if (quality(std::log(kSigmaMin)) < std::min(qa, qb)) best = std::log(kSigmaMin);
    return std::clamp(std::exp(best) * average, floor, mu_max_);
  }

  // The direction for μ from those for μ = 0 and μ = 1 (the step is affine in μ).
  static Direction Combine(const Direction& affine, const Direction& unit, double mu) {
    Direction d;
    auto mix = [mu](const auto& a, const auto& u) { return (a + mu * (u - a)).eval(); };
    d.dx.v = mix(affine.dx.v, unit.dx.v);
    d.dx.p = mix(affine.dx.p, unit.dx.p);
    d.dx.n = mix(affine.dx.n, unit.dx.n);
    d.z_lower = mix(affine.z_lower, unit.z_lower);
    d.z_upper = mix(affine.z_upper, unit.z_upper);
    d.z_p = mix(affine.z_p, unit.z_p);
    d.z_n = mix(affine.z_n, unit.z_n);
    d.lambda = mix(affine.lambda, unit.lambda);
    d.nu = mix(affine.nu, unit.nu);
    return d;
  }

  template <typename F>
  void ForEachComplementarityAfter(const Direction& d, double alpha_p, double alpha_d, F f) const {
    const Point& x = here_.x;
    for (Eigen::Index i = 0; i < Size(); ++i) {
      const double dv = alpha_p * d.dx.v[i];
      if (has_lower_[i]) f((x.v[i] - lower_[i] + dv) * (z_lower_[i] + alpha_d * d.z_lower[i]));
      if (has_upper_[i]) f((upper_[i] - x.v[i] - dv) * (z_upper_[i] + alpha_d * d.z_upper[i]));
    }
    for (int i = 0; i < Rows(); ++i) {
      if (!elastic_[i]) continue;
      f((x.p[i] + alpha_p * d.dx.p[i]) * (z_p_[i] + alpha_d * d.z_p[i]));
      f((x.n[i] + alpha_p * d.dx.n[i]) * (z_n_[i] + alpha_d * d.z_n[i]));
    }
  }

  bool FactorWithInertiaCorrection(const StagewiseTrajectory& sigma) {
    double delta_c = 0.0;
    if (kkt_.Factor(stages_, sigma, 0.0, delta_c)) return true;
    Trace(fmt::format("  inertia at delta_w 0: +{} -{} 0:{} (schur rows {}, singular {})",
                      kkt_.inertia().positive, kkt_.inertia().negative, kkt_.inertia().zero,
                      kkt_.schur_rows(), kkt_.rows_singular()));
    if (kkt_.rows_singular()) {
      delta_c = kDeltaC * std::pow(mu_, 0.25);
      if (kkt_.Factor(stages_, sigma, 0.0, delta_c)) return true;
    }
    double delta_w =
        last_delta_w_ == 0.0 ? kFirstDeltaW : std::max(kMinDeltaW, kDeltaWDecrease * last_delta_w_);
    const double increase = last_delta_w_ == 0.0 ? kDeltaWFirstIncrease : kDeltaWIncrease;
    while (delta_w <= kMaxDeltaW) {
      if (kkt_.Factor(stages_, sigma, delta_w, delta_c)) {
        last_delta_w_ = delta_w;
        return true;
      }
      delta_w *= increase;
    }
    return false;
  }

  // The largest α ≤ 1 keeping a fraction τ of each distance to a bound (stage variables and
  // slacks), and the same for the bound multipliers.
  double PrimalStepLength(const Direction& d, double mu) const {
    const double tau = std::max(kTauMin, 1.0 - mu);
    const Point& x = here_.x;
    double alpha = 1.0;
    for (Eigen::Index i = 0; i < Size(); ++i) {
      const double dv = d.dx.v[i];
      if (has_lower_[i] && dv < 0) alpha = std::min(alpha, -tau * (x.v[i] - lower_[i]) / dv);
      if (has_upper_[i] && dv > 0) alpha = std::min(alpha, tau * (upper_[i] - x.v[i]) / dv);
    }
    for (int i = 0; i < Rows(); ++i) {
      if (!elastic_[i]) continue;
      if (d.dx.p[i] < 0) alpha = std::min(alpha, -tau * x.p[i] / d.dx.p[i]);
      if (d.dx.n[i] < 0) alpha = std::min(alpha, -tau * x.n[i] / d.dx.n[i]);
    }
    return alpha;
  }
  double DualStepLength(const Direction& d, double mu) const {
    const double tau = std::max(kTauMin, 1.0 - mu);
    double alpha = 1.0;
    auto limit = [&](const Eigen::VectorXd& z, const Eigen::VectorXd& dz) {
      for (Eigen::Index i = 0; i < z.size(); ++i) {
        if (dz[i] < 0 && z[i] > 0) alpha = std::min(alpha, -tau * z[i] / dz[i]);
      }
    };
    limit(z_lower_, d.z_lower);
    limit(z_upper_, d.z_upper);
    limit(z_p_, d.z_p);
    limit(z_n_, d.z_n);
    return alpha;
  }

  Point Moved(const Point& x, const Point& dx, double alpha) const {
    return {x.v + alpha * dx.v, x.p + alpha * dx.p, x.n + alpha * dx.n};
  }

  bool InFilter(double theta, double phi) const {
    return std::any_of(filter_.begin(), filter_.end(), [&](const std::pair<double, double>& f) {
      return theta >= f.first && phi >= f.second;
    });
  }

  // IP8: the filter's acceptance test of a trial point at step length α; `f_type` says whether
  // the filter stays as it is.
  bool Acceptable(const Evaluated& t, double alpha, double theta, double phi, double slope,
                  bool& f_type) const {
    f_type = false;
    if (!t.valid) return false;
    const double trial_theta = Theta(t), trial_phi = Barrier(t.x, t.cost);
    if (!std::isfinite(trial_phi) || trial_theta > theta_max_ || InFilter(trial_theta, trial_phi)) {
      return false;
    }
    const bool switching = slope < 0 && alpha * std::pow(-slope, kSwitchingPhi) >
                                            kSwitchingDelta * std::pow(theta, kSwitchingTheta);
    if (switching && theta <= theta_min_) {
      f_type = trial_phi <= phi + kArmijo * alpha * slope;
      return f_type;
    }
    return trial_theta <= (1 - kGammaTheta) * theta || trial_phi <= phi - kGammaPhi * theta;
  }

  double MinimumStep(double theta, double slope) const {
    if (slope >= 0) return kGammaAlpha * kGammaTheta;
    double alpha = std::min(kGammaTheta, kGammaPhi * theta / -slope);
    if (theta <= theta_min_) {
      alpha = std::min(alpha, kSwitchingDelta * std::pow(theta, kSwitchingTheta) /
                                  std::pow(-slope, kSwitchingPhi));
    }
    return kGammaAlpha * alpha;
  }

  // Backtracking from the fraction-to-the-boundary length, with second-order corrections when
  // the first trial point raises the violation; accepts the point and updates the multipliers.
  bool LineSearch() {
    const double theta = Theta(here_), phi = Barrier(here_.x, here_.cost);
    if (theta_max_ < 0) {
      theta_max_ = 1e4 * std::max(1.0, theta);
      theta_min_ = 1e-4 * std::max(1.0, theta);
    }
    const double slope = Slope(step_);
    const double alpha_z = DualStepLength(step_, mu_);
    const double alpha_max = PrimalStepLength(step_, mu_);
    const double alpha_min = MinimumStep(theta, slope);
    bool f_type = false;
    if (TinyStep()) {
      return Accept(Evaluate(Moved(here_.x, step_.dx, alpha_max)), alpha_max, alpha_z, true, theta,
                    phi);
    }
    for (double alpha = alpha_max; alpha >= alpha_min; alpha /= 2) {
      const Evaluated t = Evaluate(Moved(here_.x, step_.dx, alpha));
      if (Acceptable(t, alpha, theta, phi, slope, f_type)) {
        return Accept(t, alpha, alpha_z, f_type, theta, phi);
      }
      if (alpha == alpha_max && t.valid && Theta(t) >= theta) {
        Evaluated corrected;
        if (SecondOrderCorrection(t, alpha, theta, phi, slope, corrected, f_type)) {
          return Accept(corrected, alpha, alpha_z, f_type, theta, phi);
        }
      }
    }
    return false;
  }

  bool TinyStep() const {
    const double epsilon = std::numeric_limits<double>::epsilon();
    for (Eigen::Index i = 0; i < Size(); ++i) {
      if (std::abs(step_.dx.v[i]) > 10 * epsilon * (1 + std::abs(here_.x.v[i]))) return false;
    }
    return true;
  }

  // Ipopt's second-order correction: the step's constraints re-linearized with the residual of
  // the rejected trial point, c_soc = α c(x) + c(x + αΔ), accumulated over up to four tries.
  bool SecondOrderCorrection(const Evaluated& first, double alpha, double theta, double phi,
                             double slope, Evaluated& accepted, bool& f_type) {
    Eigen::MatrixXd defects = alpha * here_.defects + first.defects;
    Eigen::VectorXd residuals = alpha * Residuals(here_) + Residuals(first);
    double previous = Theta(first);
    for (int i = 0; i < kMaxSecondOrderCorrections; ++i) {
      const Direction corrected = DirectionFor(mu_, defects, residuals);
      const double alpha_soc = PrimalStepLength(corrected, mu_);
      const Evaluated t = Evaluate(Moved(here_.x, corrected.dx, alpha_soc));
      if (Acceptable(t, alpha, theta, phi, slope, f_type)) {
        accepted = t;
        return true;
      }
      if (!t.valid || Theta(t) > kSecondOrderProgress * previous) break;
      previous = Theta(t);
      defects = alpha_soc * defects + t.defects;
      residuals = alpha_soc * residuals + Residuals(t);
    }
    return false;
  }

  bool Accept(const Evaluated& t, double alpha, double alpha_z, bool f_type, double theta,
              double phi) {
    if (!t.valid) return false;
    if (!f_type) filter_.emplace_back((1 - kGammaTheta) * theta, phi - kGammaPhi * theta);
    last_alpha_ = alpha;
    here_ = t;
    lambda_ += alpha * (step_.lambda - lambda_);
    nu_ += alpha * (step_.nu - nu_);
    z_lower_ += alpha_z * step_.z_lower;
    z_upper_ += alpha_z * step_.z_upper;
    z_p_ += alpha_z * step_.z_p;
    z_n_ += alpha_z * step_.z_n;
    SafeguardMultipliers();
    return true;
  }

  // z within [μ/(κ_Σ s), κ_Σ μ/s] (Ipopt's kappa_sigma).
  void SafeguardMultipliers() {
    const Point& x = here_.x;
    auto clamp = [&](double& z, double s) {
      z = std::clamp(z, mu_ / (kSigmaBound * s), kSigmaBound * mu_ / s);
    };
    for (Eigen::Index i = 0; i < Size(); ++i) {
      if (has_lower_[i]) clamp(z_lower_[i], x.v[i] - lower_[i]);
      if (has_upper_[i]) clamp(z_upper_[i], upper_[i] - x.v[i]);
    }
    for (int i = 0; i < Rows(); ++i) {
      if (!elastic_[i]) continue;
      clamp(z_p_[i], x.p[i]);
      clamp(z_n_[i], x.n[i]);
    }
  }

  // The restoration phase (IP8), as Ipopt's: the nearest point, in the scaled distance
  // ζ/2 ‖D_R(v − v_R)‖² (ζ = √μ, D_R = min(1, 1/|v_R|)), that satisfies the dynamics and the
  // linear rows as elastic rows (penalty 1000), solved by this method itself from the current
  // point, stopped as soon as the point reduces θ to kRestorationTarget of its start and is
  // acceptable to the filter (which the start enters first). Then the bound multipliers are
  // set to μ/s and the constraint multipliers estimated anew.
  bool Restore() {
    const double theta0 = Theta(here_), phi0 = Barrier(here_.x, here_.cost);
    filter_.emplace_back((1 - kGammaTheta) * theta0, phi0 - kGammaPhi * theta0);
    const RestorationProblem restoration(problem_, here_.x.v, std::sqrt(mu_));
    InteriorPointOptions nested;
    nested.max_iterations = kRestorationIterations;
    nested.tolerance = options_.tolerance;
    nested.constraint_tolerance = options_.constraint_tolerance;
    nested.mu_init = std::max(mu_, Violation());
    nested.bound_push = 1e-12;
    nested.elastic_rows = true;
    nested.restoration = false;
    nested.trace = options_.trace
                       ? [this](const std::string& line) { Trace("  restoration " + line); }
                       : std::function<void(const std::string&)>();
    Evaluated reached;
    bool done = false;
    nested.callback = [&](const InteriorPointOptions::Iteration& it) {
      Evaluated e =
          Evaluate({Flat(*it.y), Eigen::VectorXd::Zero(Rows()), Eigen::VectorXd::Zero(Rows())});
      if (!e.valid) return true;
      SetSlacks(e);
      const double theta = Theta(e);
      done = theta <= kRestorationTarget * theta0 && !InFilter(theta, Barrier(e.x, e.cost));
      if (done) reached = std::move(e);
      return !done;
    };
    SolveStagewise(restoration, Shaped(here_.x.v, d_), nested);
    if (!done) return false;
    here_ = std::move(reached);
    ResetMultipliersToBarrier();
    if (!Differentiate()) return false;
    EstimateMultipliers();
    Trace(fmt::format("restoration: violation {:.2e} -> {:.2e}", theta0, Theta(here_)));
    return true;
  }

  void ResetMultipliersToBarrier() {
    const Point& x = here_.x;
    for (Eigen::Index j = 0; j < Size(); ++j) {
      if (has_lower_[j]) z_lower_[j] = mu_ / (x.v[j] - lower_[j]);
      if (has_upper_[j]) z_upper_[j] = mu_ / (upper_[j] - x.v[j]);
    }
    for (int i = 0; i < Rows(); ++i) {
      if (!elastic_[i]) continue;
      z_p_[i] = mu_ / x.p[i];
      z_n_[i] = mu_ / x.n[i];
    }
  }

  InteriorPointResult& Finish(InteriorPointResult& result) const {
    result.y = Shaped(here_.x.v, d_);
    result.z_lower = Shaped(z_lower_, d_);
    result.z_upper = Shaped(z_upper_, d_);
    result.lambda = lambda_;
    result.nu = nu_;
    result.objective = here_.cost;
    result.violation = here_.valid ? Violation() : kInfinity;
    result.error = lagrangian_gradient_.size() ? Error(0.0) : kInfinity;
    return result;
  }

  const StagewiseProblem& problem_;
  const InteriorPointOptions& options_;
  StagewiseDimensions d_;
  std::vector<LinearRow> rows_;
  Eigen::VectorXd lower_, upper_;
  Eigen::Array<bool, Eigen::Dynamic, 1> has_lower_, has_upper_, elastic_;
  int bounds_ = 0;
  RiccatiKkt kkt_;
  std::vector<StageDerivatives> stages_;
  // The iterate with its values, its multipliers and the barrier parameter.
  Evaluated here_;
  Eigen::VectorXd z_lower_, z_upper_, z_p_, z_n_;
  Eigen::MatrixXd lambda_;
  Eigen::VectorXd nu_;
  double mu_ = 0.1, penalty_ = 1e3;
  // At here_: ∇f and ∇L over the stage variables.
  Eigen::VectorXd gradient_, lagrangian_gradient_;
  Direction step_;
  double last_delta_w_ = 0.0, last_alpha_ = 0.0;
  std::vector<std::pair<double, double>> filter_;
  double theta_max_ = -1.0, theta_min_ = 0.0;
  // The adaptive barrier: free or monotone mode, the (f, θ) filter of free-mode iterates, the
  // largest μ the oracle may choose.
  bool free_mode_ = true;
  std::vector<std::pair<double, double>> progress_filter_;
  double mu_max_ = kMuMax;
};

}  // namespace

const char* InteriorPointStatusName(InteriorPointStatus status) {
  switch (status) {
    case InteriorPointStatus::kConverged:
      return "converged";
    case InteriorPointStatus::kMaxIterations:
      return "iteration limit";
    case InteriorPointStatus::kLineSearchFailure:
      return "line search failure";
    case InteriorPointStatus::kStoppedByCallback:
      return "stopped";
    case InteriorPointStatus::kEvaluationFailure:
      return "evaluation failure";
    case InteriorPointStatus::kFactorizationFailure:
      return "factorization failure";
  }
  return "unknown";
}

InteriorPointResult SolveStagewise(const StagewiseProblem& problem,
                                   const StagewiseTrajectory& start,
                                   const InteriorPointOptions& options) {
  InteriorPoint solver(problem, options);
  return solver.Run(start);
}

}  // namespace nauplius::core
