#include "nauplius/shooting/solver/multiple_shooting.h"

#include <ceres/ceres.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "nauplius/shooting/solver/flow_pool.h"
#include "nauplius/shooting/solver/shooting_residuals.h"

namespace nauplius::shooting {

namespace {

// Start close to Gauss–Newton: the shooting Jacobians have singular values down to ~1e-4 of
// the largest, and Ceres' default radius 1e4 (damping 1e-4·diag(JᵀJ)) throttles those
// directions for many iterations. Measured over six 1e-3 perturbations of each reference
// extremal at K = 10: radius 1e4 → 1e8 took row (a) from 11 to 4 iterations; 1e9 and above
// made the elastica solves erratic (up to 85 iterations).
constexpr double kInitialTrustRegionRadius = 1e8;
// Gauss–Newton steps allowed for polishing (it needs 1–2 from the 1e-9 level).
constexpr int kPolishIterations = 5;

// Ceres view of SegmentMismatch (shooting_residuals.h) on the blocks (z_k, z_{k+1}).
class SegmentResidual final : public ceres::SizedCostFunction<10, 10, 10> {
 public:
  // consistent: integrate with Φ also when only residuals are needed, so that residual and
  // Jacobian evaluations see the same step sequence (the same numerical flow map).
  SegmentResidual(FlowPool& pool, double t0, double t1, const Vector10& weights,
                  std::atomic<long>& integrations, const bool& consistent)
      : pool_(pool),
        t0_(t0),
        t1_(t1),
        weights_(weights),
        integrations_(integrations),
        consistent_(consistent) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const bool need_stm = consistent_ || (jacobians != nullptr && jacobians[0] != nullptr);
    double stm[100];
    auto flow = pool_.Acquire();
    const hamiltonian::IntegrationStatus status =
        SegmentMismatch(*flow, t0_, t1_, parameters[0], parameters[1], weights_, residuals,
                        need_stm ? stm : nullptr);
    ++integrations_;
    if (!status.ok()) return false;  // Ceres rejects the step and shrinks the trust region
    if (jacobians == nullptr) return true;
    // Ceres Jacobians are row-major: J[i * 10 + j] = ∂r_i/∂x_j; stm is column-major.
    if (jacobians[0]) {
      for (int i = 0; i < 10; ++i) {
        for (int j = 0; j < 10; ++j) jacobians[0][i * 10 + j] = -weights_[i] * stm[i + 10 * j];
      }
    }
    if (jacobians[1]) {
      for (int i = 0; i < 100; ++i) jacobians[1][i] = 0.0;
      for (int i = 0; i < 10; ++i) jacobians[1][i * 10 + i] = weights_[i];
    }
    return true;
  }

 private:
  FlowPool& pool_;
  double t0_, t1_;
  Vector10 weights_;
  std::atomic<long>& integrations_;
  const bool& consistent_;
};

// Ceres view of BoundaryMismatch on the blocks (z(0), z(T)).
class BoundaryResidual final : public ceres::CostFunction {
 public:
  explicit BoundaryResidual(const ShootingEquations& equations)
      : equations_(equations),
        start_(BoundaryJacobian(equations, false)),
        end_(BoundaryJacobian(equations, true)) {
    set_num_residuals(equations.boundary_rows());
    mutable_parameter_block_sizes()->push_back(10);
    mutable_parameter_block_sizes()->push_back(10);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    BoundaryMismatch(equations_, Eigen::Map<const Vector10>(parameters[0]),
                     Eigen::Map<const Vector10>(parameters[1]), residuals);
    if (jacobians == nullptr) return true;
    for (int block = 0; block < 2; ++block) {
      if (!jacobians[block]) continue;
      const Eigen::MatrixXd& d = block == 0 ? start_ : end_;
      for (int i = 0; i < d.rows(); ++i) {
        for (int j = 0; j < 10; ++j) jacobians[block][i * 10 + j] = d(i, j);
      }
    }
    return true;
  }

 private:
  const ShootingEquations& equations_;
  Eigen::MatrixXd start_, end_;
};

class ProgressCallback final : public ceres::IterationCallback {
 public:
  ProgressCallback(double target, const ShootingOptions& options)
      : target_(target), options_(options) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    // cost = ½‖r‖², so ‖r‖∞ ≤ √(2·cost).
    const double bound = std::sqrt(2.0 * summary.cost);
    if (options_.progress) options_.progress(summary.iteration, bound);
    if (bound <= target_) return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    if (options_.abandon_after > 0 && summary.iteration >= options_.abandon_after &&
        bound > options_.abandon_above) {
      return ceres::SOLVER_ABORT;
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  double target_;
  const ShootingOptions& options_;
};

}  // namespace

ShootingSummary SolveShooting(const ShootingProblem& problem, Nodes& nodes,
                              const ShootingOptions& options) {
  problem.Validate();
  const int segments = problem.segments;
  if (nodes.cols() != segments + 1) {
    throw std::invalid_argument("shooting guess has " + std::to_string(nodes.cols()) +
                                " nodes, expected " + std::to_string(segments + 1));
  }
  if (!nodes.allFinite()) throw std::invalid_argument("shooting guess is not finite");
  const auto started = std::chrono::steady_clock::now();
  ShootingSummary summary;
  ApplyFixedStartValues(problem.bc, nodes);

  // Weights and phase condition fixed from the guess for the whole solve.
  const ShootingEquations equations = ShootingEquations::For(problem, nodes);
  FlowPool pool(core::SwimmerModel{2}, options.flow);
  std::atomic<long> integrations{0};
  bool consistent = false;
  ceres::Problem::Options problem_options;
  ceres::Problem ceres_problem(problem_options);
  for (int k = 0; k < segments; ++k) {
    ceres_problem.AddResidualBlock(
        new SegmentResidual(pool, problem.node_time(k), problem.node_time(k + 1), equations.weights,
                            integrations, consistent),
        nullptr, nodes.col(k).data(), nodes.col(k + 1).data());
  }
  ceres_problem.AddResidualBlock(new BoundaryResidual(equations), nullptr, nodes.col(0).data(),
                                 nodes.col(segments).data());
  const Gauges& gauges = equations.gauges;
  if (!gauges.held.empty()) {
    std::vector<int> held = gauges.held;
    std::sort(held.begin(), held.end());
    held.erase(std::unique(held.begin(), held.end()), held.end());
    ceres_problem.SetManifold(nodes.col(0).data(), new ceres::SubsetManifold(10, held));
  }

  ceres::Solver::Options solver_options;
  solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  // Block-banded Jacobian: sparse Cholesky of the normal equations was faster than dense QR
  // at K = 12–20 and converged in every measured case (README, "Shooting"); the
  // verification re-checks every solution independently of how it was found.
  solver_options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.num_threads = options.threads;
  solver_options.function_tolerance = 1e-20;
  solver_options.gradient_tolerance = 1e-30;
  solver_options.parameter_tolerance = 1e-16;
  solver_options.initial_trust_region_radius = kInitialTrustRegionRadius;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  ProgressCallback callback(options.target_residual, options);
  solver_options.callbacks.push_back(&callback);
  solver_options.update_state_every_iteration = false;

  double initial_cost = 0.0;
  ceres_problem.Evaluate(ceres::Problem::EvaluateOptions(), &initial_cost, nullptr, nullptr,
                         nullptr);
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(solver_options, &ceres_problem, &ceres_summary);
  summary.iterations += static_cast<int>(ceres_summary.iterations.size()) - 1;
  summary.message = ceres_summary.message;
  if (std::sqrt(2.0 * ceres_summary.final_cost) <= options.target_residual) {
    // Polish on one consistent numerical map: residual-only evaluations otherwise integrate
    // without Φ on other steps, a ~1e-10 noise that LM cannot get below.
    consistent = true;
    ProgressCallback polish_callback(options.polish_residual, options);
    solver_options.callbacks = {&polish_callback};
    solver_options.max_num_iterations = kPolishIterations;
    ceres::Solver::Summary polish;
    ceres::Solve(solver_options, &ceres_problem, &polish);
    summary.iterations += static_cast<int>(polish.iterations.size()) - 1;
  }

  double final_cost = 0.0;
  std::vector<double> residuals;
  const bool evaluated = ceres_problem.Evaluate(ceres::Problem::EvaluateOptions(), &final_cost,
                                                &residuals, nullptr, nullptr);
  double worst = 0.0;
  for (double r : residuals) worst = std::max(worst, std::abs(r));
  summary.initial_residual = std::sqrt(2.0 * initial_cost);
  summary.final_residual = evaluated ? worst : std::numeric_limits<double>::infinity();
  summary.integrations = integrations.load();
  summary.solved = evaluated && worst <= options.target_residual;
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return summary;
}

}  // namespace nauplius::shooting
