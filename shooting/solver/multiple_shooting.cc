#include "nauplius/shooting/solver/multiple_shooting.h"

#include <ceres/ceres.h>
#include <fmt/format.h>
#include <glog/logging.h>

#include <Eigen/QR>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>

#include "nauplius/core/errors.h"
#include "nauplius/core/thread_pool.h"
#include "nauplius/shooting/solver/shooting_system.h"

namespace nauplius::shooting {

namespace {

// Start close to Gauss–Newton: the shooting Jacobians have singular values down to ~1e-4 of
// the largest, and Ceres' default radius 1e4 (damping 1e-4·diag(JᵀJ)) throttles those
// directions for many iterations. Measured over six 1e-3 perturbations of each reference
// extremal at K = 10: radius 1e4 → 1e8 took row (a) from 11 to 4 iterations; 1e9 and above
// made the elastica solves erratic (up to 85 iterations).
constexpr double kInitialTrustRegionRadius = 1e8;
// Gauss–Newton steps allowed for polishing (it needs 1–2 from the 1e-9 level on well-
// conditioned extremals; near-symmetric ones need more, and stop when they stall).
constexpr int kPolishIterations = 20;
// The polish starts within kPolishFrom of the target, where Gauss–Newton converges: a trust
// region as wide as the main phase's first (1e8) throttles the steps again. Measured on the
// elastica from a 1e-3-perturbed solution (K = 21): 5 polish iterations with 1e8, 2 with
// 1e10, 1 with 1e12 … 1e16 (solve 0.082 → 0.052 s, energy equal to 1e-12).
constexpr double kPolishTrustRegionRadius = 1e12;
// The main phase's result is polished when it is within this factor of the target.
constexpr double kPolishFrom = 100.0;
// Levenberg–Marquardt ending below this residual, unconverged, hands over to dense
// Gauss–Newton (up to kMaxDenseSegments segments: dense factorizations of 10K unknowns).
constexpr double kGaussNewtonBelow = 1e-2;
constexpr int kMaxDenseSegments = 120;

// Evaluates the whole system once per point Ceres asks for (every segment integrated on the
// thread pool) and hands each residual block its rows. An evaluation with Φ (a Jacobian, or
// any evaluation on the consistent map) is kept with its point and served again wherever one
// is asked for at exactly that point: the Jacobian after the consistent map accepted a trial,
// the polish's start where the main phase ended, the polish's final residual (measured: the
// elastica from a 1e-3 guess, 357 → 294 segment integrations, 0.051 → 0.04 s).
class SharedEvaluation final : public ceres::EvaluationCallback {
 public:
  SharedEvaluation(const ShootingSystem& system, const Nodes& nodes,
                   const std::vector<double>& junctions)
      : system_(system), nodes_(nodes), junctions_(junctions) {}

  void PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) override {
    if (evaluate_jacobians || system_.consistent_map()) {
      if (!FullIsHere()) {
        full_ = system_.Evaluate(nodes_, junctions_, true);
        full_nodes_ = nodes_;
        full_junctions_ = junctions_;
      }
      current_ = &full_;
      return;
    }
    if (!new_evaluation_point && current_ != nullptr) return;
    plain_ = system_.Evaluate(nodes_, junctions_, false);
    current_ = &plain_;
  }
  const SystemEvaluation& evaluation() const { return *current_; }

  // Max |residual| here on the consistent map when it was evaluated here (where the polish
  // ends): what EvaluateWorst would integrate once more.
  std::optional<double> ConsistentWorstHere() const {
    if (!system_.consistent_map() || !FullIsHere()) return std::nullopt;
    if (!full_.ok()) return std::numeric_limits<double>::infinity();
    return full_.residual.size() ? full_.residual.cwiseAbs().maxCoeff() : 0.0;
  }

 private:
  bool FullIsHere() const {
    return full_nodes_.size() == nodes_.size() && (full_nodes_.array() == nodes_.array()).all() &&
           full_junctions_ == junctions_;
  }

  const ShootingSystem& system_;
  const Nodes& nodes_;  // Ceres writes each trial point into these
  const std::vector<double>& junctions_;
  SystemEvaluation full_, plain_;
  const SystemEvaluation* current_ = nullptr;
  Nodes full_nodes_;
  std::vector<double> full_junctions_;
};

// The rows of one group (shooting_system.h) as a Ceres residual block.
class GroupResidual final : public ceres::CostFunction {
 public:
  GroupResidual(const ShootingSystem& system, const SharedEvaluation& shared, int group)
      : shared_(shared), group_(group), spec_(system.groups()[group]) {
    set_num_residuals(spec_.rows);
    for (int id : spec_.parameters)
      mutable_parameter_block_sizes()->push_back(system.parameter_size(id));
  }

  bool Evaluate(double const* const* /*parameters*/, double* residuals,
                double** jacobians) const override {
    const SystemEvaluation& e = shared_.evaluation();
    // A failed integration anywhere makes the whole point unusable: Ceres rejects the step.
    if (!e.ok()) return false;
    for (int i = 0; i < spec_.rows; ++i) residuals[i] = e.residual[spec_.first_row + i];
    if (jacobians == nullptr) return true;
    for (std::size_t p = 0; p < spec_.parameters.size(); ++p) {
      if (jacobians[p] == nullptr) continue;
      const Eigen::MatrixXd& block = e.blocks[group_][p];
      // Ceres blocks are row-major: J[i·size + j] = ∂r_i/∂x_j.
      for (int i = 0; i < block.rows(); ++i) {
        for (int j = 0; j < block.cols(); ++j) jacobians[p][i * block.cols() + j] = block(i, j);
      }
    }
    return true;
  }

 private:
  const SharedEvaluation& shared_;
  int group_;
  RowGroup spec_;
};

// Every early stop returns SOLVER_TERMINATE_SUCCESSFULLY, never SOLVER_ABORT: with an
// evaluation callback Ceres writes trial points into the parameter blocks, and only a
// successful termination restores the last accepted iterate (an abort left the last rejected
// trial there). Why it stopped is recorded here.
class ProgressCallback final : public ceres::IterationCallback {
 public:
  ProgressCallback(double target, const ShootingOptions& options)
      : target_(target), options_(options) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    // cost = ½‖r‖², so ‖r‖∞ ≤ √(2·cost).
    const double bound = std::sqrt(2.0 * summary.cost);
    if (options_.progress) options_.progress(summary.iteration, bound);
    if (bound <= target_) return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    if (options_.flow.integrator.stop.stop_requested()) {
      stopped_ = true;
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    if (options_.abandon_after > 0 && summary.iteration >= options_.abandon_after &&
        bound > options_.abandon_above) {
      abandoned_ = true;
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    // Stalled near a solution: less than 10 % decrease over the last kStallWindow iterations.
    // Ill-conditioned extremals (near the singular set S2) converge slowly but steadily and
    // go on; far from a solution the abandon rule and the iteration limit decide.
    history_.push_back(bound);
    const std::size_t n = history_.size();
    if (bound < kStallBelow && n > kStallWindow && bound > 0.9 * history_[n - 1 - kStallWindow]) {
      stalled_ = true;
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }
  bool stopped() const { return stopped_; }
  bool abandoned() const { return abandoned_; }
  bool stalled() const { return stalled_; }

 private:
  static constexpr std::size_t kStallWindow = 15;
  static constexpr double kStallBelow = 1e-3;
  double target_;
  const ShootingOptions& options_;
  bool stopped_ = false, abandoned_ = false, stalled_ = false;
  std::vector<double> history_;
};

ceres::Solver::Options SolverOptions(const ShootingOptions& options) {
  ceres::Solver::Options solver;
  solver.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  // Block-banded Jacobian: sparse Cholesky of the normal equations was faster than dense QR
  // at K = 12–20 and converged in every measured case (docs/methods.md §M3); the
  // verification re-checks every solution independently of how it was found.
  solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  // Non-monotonic steps let LM cross the curved, nearly flat valleys of near-symmetric
  // problems (measured: φ offsets ≈ 0.2 from a symmetric problem converged only with them).
  solver.use_nonmonotonic_steps = true;
  solver.max_num_iterations = options.max_iterations;
  solver.num_threads = 1;  // the segments run on the process's pool, in SharedEvaluation
  solver.function_tolerance = 1e-20;
  solver.gradient_tolerance = 1e-30;
  solver.parameter_tolerance = 1e-16;
  solver.initial_trust_region_radius = kInitialTrustRegionRadius;
  solver.logging_type = ceres::SILENT;
  solver.minimizer_progress_to_stdout = false;
  return solver;
}

// Ceres reports through glog even when SILENT ("Terminating: Residual and Jacobian evaluation
// failed." after a deadline or a failed integration): every outcome is already in the typed
// summary, so below FATAL nothing is logged — unless the host program set glog up itself.
void SilenceCeresLogging() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (!google::IsGoogleLoggingInitialized()) FLAGS_minloglevel = google::GLOG_FATAL;
  });
}

// Ceres' problem over the node and junction blocks; held components of z(0) fixed.
struct CeresSetup {
  std::unique_ptr<SharedEvaluation> shared;
  std::unique_ptr<ceres::Problem> problem;
};

CeresSetup BuildCeresProblem(const ShootingSystem& system, Nodes& nodes,
                             std::vector<double>& junctions) {
  CeresSetup setup;
  setup.shared = std::make_unique<SharedEvaluation>(system, nodes, junctions);
  ceres::Problem::Options problem_options;
  problem_options.evaluation_callback = setup.shared.get();
  setup.problem = std::make_unique<ceres::Problem>(problem_options);
  const int segments = system.segments();
  auto block = [&](int id) -> double* {
    return id <= segments ? nodes.col(id).data() : &junctions[id - segments - 1];
  };
  for (std::size_t g = 0; g < system.groups().size(); ++g) {
    std::vector<double*> blocks;
    for (int id : system.groups()[g].parameters) blocks.push_back(block(id));
    setup.problem->AddResidualBlock(new GroupResidual(system, *setup.shared, int(g)), nullptr,
                                    blocks);
  }
  std::vector<int> held = system.gauges().held;
  std::sort(held.begin(), held.end());
  held.erase(std::unique(held.begin(), held.end()), held.end());
  if (!held.empty()) {
    setup.problem->SetManifold(nodes.col(0).data(), new ceres::SubsetManifold(10, held));
  }
  return setup;
}

// Max |residual| at the current point (+∞ when an integration fails).
double EvaluateWorst(ceres::Problem& problem) {
  double cost = 0.0;
  std::vector<double> residuals;
  if (!problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, &residuals, nullptr, nullptr)) {
    return std::numeric_limits<double>::infinity();
  }
  double worst = 0.0;
  for (double r : residuals) worst = std::max(worst, std::abs(r));
  return worst;
}

void SetTermination(const ProgressCallback& callback, const ShootingOptions& options, double worst,
                    const std::string& ceres_message, ShootingSummary& summary) {
  // A deadline aborts the integrations it interrupts, so it is asked first: a stopped run is
  // not an integration failure.
  if (worst <= options.target_residual) {
    summary.termination = ShootingTermination::kConverged;
    summary.message = fmt::format("residual {:.2e} <= {:.0e}", worst, options.target_residual);
  } else if (callback.stopped() || options.flow.integrator.stop.stop_requested()) {
    summary.termination = ShootingTermination::kStopped;
    summary.message = std::string("stopped: ") + options.flow.integrator.stop.reason();
  } else if (!std::isfinite(worst)) {
    summary.termination = ShootingTermination::kIntegrationFailure;
    summary.message = "a segment cannot be integrated at the last iterate";
  } else if (callback.abandoned()) {
    summary.termination = ShootingTermination::kAbandoned;
    summary.message = fmt::format("abandoned: residual {:.2e} > {:.0e} after {} iterations", worst,
                                  options.abandon_above, options.abandon_after);
  } else {
    summary.termination = ShootingTermination::kNoConvergence;
    summary.message = fmt::format(
        "residual {:.2e} > {:.0e}: {}", worst, options.target_residual,
        callback.stalled() ? "stalled (less than 10 % decrease in 15 iterations)" : ceres_message);
  }
}

// The free unknowns of the dense Gauss–Newton fallback: every node value except the held
// components of z(0), then the junction times.
std::vector<int> FreeColumns(const ShootingSystem& system) {
  std::vector<int> held = system.gauges().held;
  std::vector<int> free;
  const int columns = 10 * (system.segments() + 1) + system.junction_count();
  for (int c = 0; c < columns; ++c) {
    if (c < 10 && std::find(held.begin(), held.end(), c) != held.end()) continue;
    free.push_back(c);
  }
  return free;
}

double MaxAbs(const Eigen::VectorXd& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }

// Dense Gauss–Newton with minimum-norm steps and backtracking, on the consistent map: the
// fallback when Levenberg–Marquardt stalls close to a solution of an ill-conditioned system
// (σ_min/σ_max ≈ 1e-6 measured on strokes of energy ≳ 70, and near-symmetric problems),
// where the trust region keeps the steps along the nearly null directions far too long or
// far too short. The continuation's corrector does the same. Returns the iterations used.
int DenseGaussNewton(ShootingSystem& system, Nodes& nodes, std::vector<double>& junctions,
                     const ShootingOptions& options) {
  constexpr int kIterations = 30;
  system.set_consistent_map(true);
  const std::vector<int> free = FreeColumns(system);
  const int node_values = 10 * (system.segments() + 1);
  auto apply = [&](const Eigen::VectorXd& step, double alpha, Nodes& n, std::vector<double>& j) {
    for (std::size_t c = 0; c < free.size(); ++c) {
      if (free[c] < node_values) {
        n.data()[free[c]] += alpha * step[Eigen::Index(c)];
      } else {
        j[free[c] - node_values] += alpha * step[Eigen::Index(c)];
      }
    }
  };
  int iteration = 0;
  for (; iteration < kIterations; ++iteration) {
    if (options.flow.integrator.stop.stop_requested()) break;
    const SystemEvaluation e = system.Evaluate(nodes, junctions, true);
    if (!e.ok() || MaxAbs(e.residual) <= options.polish_residual) break;
    const Eigen::MatrixXd full = system.DenseJacobian(e);
    Eigen::MatrixXd jacobian(full.rows(), Eigen::Index(free.size()));
    for (std::size_t c = 0; c < free.size(); ++c) jacobian.col(Eigen::Index(c)) = full.col(free[c]);
    const Eigen::VectorXd step = jacobian.completeOrthogonalDecomposition().solve(-e.residual);
    const double norm = e.residual.norm();
    bool accepted = false;
    for (double alpha = 1.0; alpha >= 1.0 / 64; alpha *= 0.5) {
      Nodes trial_nodes = nodes;
      std::vector<double> trial_junctions = junctions;
      apply(step, alpha, trial_nodes, trial_junctions);
      const SystemEvaluation t = system.Evaluate(trial_nodes, trial_junctions, false);
      if (t.ok() && t.residual.norm() < norm) {
        // Copied into the existing storage (not moved): Ceres holds pointers into it.
        nodes = trial_nodes;
        std::copy(trial_junctions.begin(), trial_junctions.end(), junctions.begin());
        accepted = true;
        break;
      }
    }
    if (!accepted) break;
  }
  return iteration;
}

}  // namespace

void ShootingOptions::Validate() const {
  hamiltonian::ValidateOptions(flow.integrator);
  if (max_iterations < 1 || max_iterations > kMaxLmIterations) {
    throw core::InputError(
        fmt::format("--max-iterations must be between 1 and {}", kMaxLmIterations));
  }
  if (threads < 1 || threads > core::kMaxThreads) {
    throw core::InputError(fmt::format("--threads must be between 1 and {}", core::kMaxThreads));
  }
  if (!(target_residual > 0.0) || !(polish_residual > 0.0)) {
    throw core::InputError("shooting residual targets must be positive");
  }
}

const char* TerminationName(ShootingTermination termination) {
  switch (termination) {
    case ShootingTermination::kConverged:
      return "converged";
    case ShootingTermination::kNoConvergence:
      return "no convergence";
    case ShootingTermination::kAbandoned:
      return "abandoned";
    case ShootingTermination::kIntegrationFailure:
      return "integration failure";
    case ShootingTermination::kStopped:
      return "stopped";
  }
  return "unknown";
}

ShootingSummary SolveShooting(const ShootingProblem& problem, Nodes& nodes,
                              const ShootingOptions& options) {
  problem.Validate();
  ArcStructure structure = ArcStructure::SingleInterior(problem.segments);
  return SolveShooting(problem, structure, nodes, options);
}

ShootingSummary SolveShooting(const ShootingProblem& problem, ArcStructure& structure, Nodes& nodes,
                              const ShootingOptions& options) {
  problem.Validate();
  options.Validate();
  structure.Validate(problem.horizon);
  if (nodes.cols() != structure.total_segments() + 1) {
    throw core::InputError(fmt::format("shooting guess has {} nodes, expected {}", nodes.cols(),
                                       structure.total_segments() + 1));
  }
  if (!nodes.allFinite()) throw core::InputError("shooting guess is not finite");
  const auto started = std::chrono::steady_clock::now();
  ApplyFixedStartValues(problem.bc, nodes);
  // Weights and phase condition fixed from the guess for the whole solve.
  ShootingSystem equations(problem, structure, nodes, options.flow, options.threads);
  equations.set_consistent_map(false);
  CeresSetup setup = BuildCeresProblem(equations, nodes, structure.junctions);

  ShootingSummary summary;
  summary.initial_residual = EvaluateWorst(*setup.problem);
  SilenceCeresLogging();
  ceres::Solver::Options solver = SolverOptions(options);
  ProgressCallback callback(options.target_residual, options);
  solver.callbacks.push_back(&callback);
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(solver, setup.problem.get(), &ceres_summary);
  summary.iterations = static_cast<int>(ceres_summary.iterations.size()) - 1;
  double worst = EvaluateWorst(*setup.problem);
  if (options.dense_fallback && worst > options.target_residual && worst < kGaussNewtonBelow &&
      !callback.abandoned() && equations.segments() <= kMaxDenseSegments) {
    summary.iterations += DenseGaussNewton(equations, nodes, structure.junctions, options);
    equations.set_consistent_map(false);
    worst = EvaluateWorst(*setup.problem);
  }
  if (worst <= kPolishFrom * options.target_residual) {
    // Polish on one consistent numerical map: residual-only evaluations otherwise integrate
    // without Φ on other steps, a ~1e-10 noise that LM cannot get below (and the main phase
    // may stop just above its target for that reason: its last cost came from a Jacobian
    // evaluation, this check from the plain map).
    equations.set_consistent_map(true);
    ProgressCallback polish_callback(options.polish_residual, options);
    solver.callbacks = {&polish_callback};
    solver.max_num_iterations = kPolishIterations;
    solver.initial_trust_region_radius = kPolishTrustRegionRadius;
    ceres::Solver::Summary polish;
    ceres::Solve(solver, setup.problem.get(), &polish);
    summary.iterations += static_cast<int>(polish.iterations.size()) - 1;
    const std::optional<double> cached = setup.shared->ConsistentWorstHere();
    worst = cached ? *cached : EvaluateWorst(*setup.problem);
  }
  summary.final_residual = worst;
  summary.integrations = equations.integrations();
  SetTermination(callback, options, worst, ceres_summary.message, summary);
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return summary;
}

}  // namespace nauplius::shooting
