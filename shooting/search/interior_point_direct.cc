// The direct transcription of direct_transcription.h solved by Ipopt's primal-dual
// interior-point method (docs/box.md, eq. B8), in its lifted (sparse) form: the unknowns of the
// reduced transcription (angles at the nodes, the start pose) plus the pose s_k at every node,
// tied by one RK4 defect per interval, s_{k+1} − s_k − Δ(φ_k, θ_k, θ_{k+1}) = 0. The discrete
// problem is exactly the reduced one (the defects eliminate to the same pose recursion, and the
// boundary equations, gauge rows and energy are shared through direct_transcription_internal.h),
// but every constraint now touches one interval: the Jacobian has 20 entries and the Hessian of
// the Lagrangian one 5×5 block per interval instead of the dense (2N)² of the reduced form,
// whose φ couples every earlier angle (measured: N = 200 4.1 s → see docs/box.md B8).
// The leg box is a set of bounds on the angle unknowns: every iterate stays strictly inside it,
// so a start inside cannot slide onto a motion that needs more leg travel than the box allows;
// the bounds that end active (angles at a face, with positive bound multipliers z_L, z_U) are
// the arc structure's candidates. Ipopt is used only here (its headers stay out of every header).
#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <numbers>

#include "nauplius/core/thread_pool.h"
#include "nauplius/shooting/search/direct_transcription_internal.h"

namespace nauplius::shooting::direct_internal {

namespace {

using Ipopt::Index;
using Ipopt::Number;

// An angle this close to a bound (radians) rests on it: the barrier leaves active bounds
// ≈ μ/z ≈ 1e-8 away at the final barrier parameter, inactive ones orders of magnitude farther.
constexpr double kOnFace = 1e-5;

// DirectOptions::abandon_above_energy applies once an iterate is this feasible with the
// barrier this small (its energy then changes by a few per cent at most: 117.8 → 118.8 over
// 270 iterations on the start that motivated it, 121.2 → 115.6 over 350 on the same start
// under a rounding-level change of the derivatives that was tried and not kept; the box stage's
// bound sits 25 % above its best), and not in the first iterations, whose energies swing widely.
constexpr int kAbandonFromIteration = 30;
constexpr double kAbandonViolation = 1e-6;
constexpr double kAbandonBarrier = 1e-8;
// DirectOptions::abandon_violation_growth multiplies at least this violation.
constexpr double kLeftBasinViolationFloor = 1e-4;

// The lifted unknowns: the reduced layout first (so the shared boundary and gauge rows apply
// unchanged), then s_1 … s_N; s_0 is the reduced layout's start pose.
struct LiftedLayout {
  Layout reduced;
  int size() const { return reduced.size() + 3 * reduced.intervals; }
  int pose(int k, int r) const {
    return k == 0 ? reduced.pose(r) : reduced.size() + 3 * (k - 1) + r;
  }
  // The five unknowns one interval's step depends on: φ_k, θ_k, θ_{k+1}.
  std::array<int, 5> step_inputs(int k) const {
    return {pose(k, 2), reduced.theta(k, 0), reduced.theta(k, 1), reduced.theta(k + 1, 0),
            reduced.theta(k + 1, 1)};
  }
  // Index of state component c at the last node.
  int end(int c) const {
    return c < 3 ? pose(reduced.intervals, c) : reduced.theta(reduced.intervals, c - 3);
  }
};

// One (row, column) entry per Jacobian nonzero, in the order values are written.
struct SparsePattern {
  std::vector<Index> rows, columns;
  void Add(Index row, Index column) {
    rows.push_back(row);
    columns.push_back(column);
  }
  Index size() const { return static_cast<Index>(rows.size()); }
};

class Transcription : public Ipopt::TNLP {
 public:
  Transcription(const ShootingProblem& problem, const DirectOptions& options,
                const Eigen::MatrixXd& theta_guess, const Eigen::Vector3d& pose_guess)
      : problem_(problem),
        options_(options),
        layout_{Layout{options.intervals}},
        h_(problem.horizon / options.intervals),
        equations_(problem.bc.equations()),
        start_(InitialUnknowns(problem, layout_.reduced, theta_guess, pose_guess)),
        gauges_(GaugeRows(problem, options, layout_.reduced, theta_guess)),
        gauge_values_(gauges_ * start_) {
    BuildJacobianPattern();
    BuildHessianPattern();
  }

  const DirectSolution& solution() const { return solution_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = layout_.size();
    m = constraints();
    nnz_jac_g = jacobian_.size();
    nnz_h_lag = static_cast<Index>(hessian_rows_.size());
    index_style = TNLP::C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    constexpr double kInfinity = 1e20;  // Ipopt's nlp_upper_bound_inf
    constexpr double kPi = std::numbers::pi;
    std::fill(x_l, x_l + n, -kInfinity);
    std::fill(x_u, x_u + n, kInfinity);
    if (options_.box) {
      for (int k = 0; k <= intervals(); ++k) {
        x_l[layout_.reduced.theta(k, 0)] = 0.0;
        x_u[layout_.reduced.theta(k, 0)] = kPi;
        x_l[layout_.reduced.theta(k, 1)] = kPi;
        x_u[layout_.reduced.theta(k, 1)] = 2 * kPi;
      }
    }
    std::fill(g_l, g_l + m, 0.0);
    std::fill(g_u, g_u + m, 0.0);
    return true;
  }

  // The reduced start, its poses integrated: every defect starts at zero.
  bool get_starting_point(Index n, bool, Number* x, bool, Number*, Number*, Index, bool,
                          Number*) override {
    Eigen::Map<Eigen::VectorXd> v(x, n);
    v.head(start_.size()) = start_;
    const Eigen::MatrixXd pose = IntegratePose(Angles(v), start_pose(), problem_.horizon);
    for (int k = 1; k <= intervals(); ++k) {
      for (int r = 0; r < 3; ++r) v[layout_.pose(k, r)] = pose(r, k);
    }
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& value) override {
    value = 0.0;
    for (int k = 0; k < intervals(); ++k) {
      for (int leg = 0; leg < 2; ++leg) {
        const double d = x[layout_.reduced.theta(k + 1, leg)] - x[layout_.reduced.theta(k, leg)];
        value += d * d / h_;
      }
    }
    return true;
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* gradient) override {
    std::fill(gradient, gradient + n, 0.0);
    for (int k = 0; k < intervals(); ++k) {
      for (int leg = 0; leg < 2; ++leg) {
        const int a = layout_.reduced.theta(k, leg), b = layout_.reduced.theta(k + 1, leg);
        const double g = 2 * (x[b] - x[a]) / h_;
        gradient[b] += g;
        gradient[a] -= g;
      }
    }
    return true;
  }

  bool eval_g(Index n, const Number* x, bool, Index, Number* g) override {
    const Eigen::Map<const Eigen::VectorXd> v(x, n);
    const Eigen::VectorXd reduced = v.head(layout_.reduced.size());
    const Eigen::Vector3d final_pose(x[layout_.end(0)], x[layout_.end(1)], x[layout_.end(2)]);
    for (int j = 0; j < boundary_rows(); ++j) {
      g[j] = BoundaryValue(layout_.reduced, equations_[j], reduced, final_pose);
    }
    const Eigen::VectorXd gauge = gauges_ * reduced - gauge_values_;
    for (int j = 0; j < gauge.size(); ++j) g[boundary_rows() + j] = gauge[j];
    for (int k = 0; k < intervals(); ++k) {
      const std::array<int, 5> in = layout_.step_inputs(k);
      const double ta[2] = {x[in[1]], x[in[2]]}, tb[2] = {x[in[3]], x[in[4]]};
      const Eigen::Vector3d delta = StepIncrementValue(h_, x[in[0]], ta, tb);
      for (int r = 0; r < 3; ++r) {
        g[DefectRow(k, r)] = x[layout_.pose(k + 1, r)] - x[layout_.pose(k, r)] - delta[r];
      }
    }
    return std::all_of(g, g + constraints(), [](double value) { return std::isfinite(value); });
  }

  bool eval_jac_g(Index n, const Number* x, bool, Index, Index, Index* rows, Index* columns,
                  Number* values) override {
    if (values == nullptr) {
      std::copy(jacobian_.rows.begin(), jacobian_.rows.end(), rows);
      std::copy(jacobian_.columns.begin(), jacobian_.columns.end(), columns);
      return true;
    }
    Number* out = values;
    for (const BoundaryEquation& e : equations_) {
      *out++ = e.at_start;
      *out++ = e.at_end;
    }
    for (double value : gauge_entries_) *out++ = value;
    const std::vector<StepDerivatives>& steps = Steps(n, x);
    for (int k = 0; k < intervals(); ++k) {
      for (int r = 0; r < 3; ++r) {
        const auto& jac = steps[k].jacobian[r];
        *out++ = 1.0;                 // s_{k+1,r}
        if (r < 2) *out++ = -1.0;     // s_{k,r}
        *out++ = -jac[0] - (r == 2);  // φ_k
        for (int c = 1; c < 5; ++c) *out++ = -jac[c];
      }
    }
    return std::all_of(values, out, [](double value) { return std::isfinite(value); });
  }

  bool eval_h(Index n, const Number* x, bool, Number objective_factor, Index, const Number* lambda,
              bool, Index, Index* rows, Index* columns, Number* values) override {
    if (values == nullptr) {
      std::copy(hessian_rows_.begin(), hessian_rows_.end(), rows);
      std::copy(hessian_columns_.begin(), hessian_columns_.end(), columns);
      return true;
    }
    std::fill(values, values + hessian_rows_.size(), 0.0);
    const std::vector<StepDerivatives>& steps = Steps(n, x);
    const double energy = objective_factor * 2 / h_;
    for (int k = 0; k < intervals(); ++k) {
      const std::array<Index, 15>& slot = hessian_slots_[k];
      // Lagrangian term −Σ_r λ_{k,r} ∇²Δ_k^r (the defects carry −Δ; the other rows are linear).
      for (int a = 0, e = 0; a < 5; ++a) {
        for (int b = 0; b <= a; ++b, ++e) {
          double value = 0.0;
          for (int r = 0; r < 3; ++r) value -= lambda[DefectRow(k, r)] * steps[k].hessian[r][a][b];
          values[slot[e]] += value;
        }
      }
      // Energy (θ_{k+1} − θ_k)²/h per leg: inputs (1, 3) and (2, 4) of the step.
      for (int leg = 0; leg < 2; ++leg) {
        values[slot[Pair(1 + leg, 1 + leg)]] += energy;
        values[slot[Pair(3 + leg, 3 + leg)]] += energy;
        values[slot[Pair(3 + leg, 1 + leg)]] -= energy;
      }
    }
    return std::all_of(values, values + hessian_rows_.size(),
                       [](double value) { return std::isfinite(value); });
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Index iteration, Number energy, Number violation,
                             Number, Number mu, Number, Number, Number, Number, Index,
                             const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    iterations_ = iteration;
    if (iteration == 0) start_violation_ = violation;
    const bool crawling = iteration >= kAbandonFromIteration && violation <= kAbandonViolation &&
                          mu <= kAbandonBarrier && energy > options_.abandon_above_energy;
    const bool left_basin = options_.abandon_violation_growth > 0.0 &&
                            violation > options_.abandon_violation_growth *
                                            std::max(start_violation_, kLeftBasinViolationFloor);
    abandoned_ = crawling || left_basin;
    return !abandoned_ && !options_.stop.stop_requested();
  }

  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number* z_l,
                         const Number* z_u, Index, const Number* g, const Number*, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    const Eigen::Map<const Eigen::VectorXd> v(x, n);
    DirectSolution& result = solution_;
    FillPath(problem_, layout_.reduced, v.head(layout_.reduced.size()), result);
    result.iterations = iterations_;
    result.constraint_violation = 0.0;
    for (int j = 0; j < constraints(); ++j) {
      result.constraint_violation = std::max(result.constraint_violation, std::abs(g[j]));
    }
    result.feasible = result.constraint_violation <= options_.constraint_tolerance;
    result.converged =
        result.feasible && (status == Ipopt::SUCCESS || status == Ipopt::STOP_AT_ACCEPTABLE_POINT);
    result.termination = Termination(status, result.converged);
    ReadFaces(x, z_l, z_u, result);
  }

 private:
  int intervals() const { return layout_.reduced.intervals; }
  int boundary_rows() const { return static_cast<int>(equations_.size()); }
  int DefectRow(int k, int r) const { return boundary_rows() + int(gauges_.rows()) + 3 * k + r; }
  int constraints() const { return DefectRow(intervals(), 0); }
  Eigen::Vector3d start_pose() const {
    const Layout& l = layout_.reduced;
    return Eigen::Vector3d(start_[l.pose(0)], start_[l.pose(1)], start_[l.pose(2)]);
  }
  Eigen::MatrixXd Angles(const Eigen::Ref<const Eigen::VectorXd>& v) const {
    Eigen::MatrixXd theta(2, intervals() + 1);
    for (int k = 0; k <= intervals(); ++k) theta.col(k) = v.segment<2>(layout_.reduced.theta(k, 0));
    return theta;
  }
  // Position of (a, b), a ≥ b, in the lower triangle of a 5×5 block, row by row.
  static int Pair(int a, int b) { return a * (a + 1) / 2 + b; }

  // The same order as eval_jac_g writes the values.
  void BuildJacobianPattern() {
    for (int j = 0; j < boundary_rows(); ++j) {
      jacobian_.Add(j, layout_.reduced.start(equations_[j].component));
      jacobian_.Add(j, layout_.end(equations_[j].component));
    }
    for (Eigen::Index j = 0; j < gauges_.rows(); ++j) {
      for (Eigen::Index i = 0; i < gauges_.cols(); ++i) {
        if (gauges_(j, i) == 0.0) continue;
        jacobian_.Add(boundary_rows() + Index(j), Index(i));
        gauge_entries_.push_back(gauges_(j, i));
      }
    }
    for (int k = 0; k < intervals(); ++k) {
      const std::array<int, 5> in = layout_.step_inputs(k);
      for (int r = 0; r < 3; ++r) {
        jacobian_.Add(DefectRow(k, r), layout_.pose(k + 1, r));
        if (r < 2) jacobian_.Add(DefectRow(k, r), layout_.pose(k, r));
        for (int c = 0; c < 5; ++c) jacobian_.Add(DefectRow(k, r), in[c]);
      }
    }
  }

  // The union of the intervals' 5×5 blocks (lower triangle), each global entry once; the
  // energy's entries lie inside them.
  void BuildHessianPattern() {
    std::map<std::pair<int, int>, Index> slots;
    hessian_slots_.resize(intervals());
    for (int k = 0; k < intervals(); ++k) {
      const std::array<int, 5> in = layout_.step_inputs(k);
      for (int a = 0, e = 0; a < 5; ++a) {
        for (int b = 0; b <= a; ++b, ++e) {
          const std::pair<int, int> entry(std::max(in[a], in[b]), std::min(in[a], in[b]));
          auto [it, inserted] = slots.emplace(entry, Index(hessian_rows_.size()));
          if (inserted) {
            hessian_rows_.push_back(entry.first);
            hessian_columns_.push_back(entry.second);
          }
          hessian_slots_[k][e] = it->second;
        }
      }
    }
  }

  // The steps' derivatives at x, computed once for the Jacobian and the Hessian at one point
  // (Ipopt asks for both every iteration).
  const std::vector<StepDerivatives>& Steps(Index n, const Number* x) {
    const Eigen::Map<const Eigen::VectorXd> v(x, n);
    if (steps_.empty() || steps_x_ != v) {
      steps_.resize(intervals());
      // Most of an iteration's own work (measured on the rotation with the box: 12 % of the
      // run, MUMPS 37 %): in contiguous chunks, one per thread.
      core::ParallelForChunks(intervals(), options_.threads, [&](int, int begin, int end) {
        for (int k = begin; k < end; ++k) {
          const std::array<int, 5> in = layout_.step_inputs(k);
          const double ta[2] = {x[in[1]], x[in[2]]}, tb[2] = {x[in[3]], x[in[4]]};
          StepWithDerivatives(h_, x[in[0]], ta, tb, steps_[k]);
        }
      });
      steps_x_ = v;
    }
    return steps_;
  }

  void ReadFaces(const Number* x, const Number* z_l, const Number* z_u,
                 DirectSolution& result) const {
    const int nodes = intervals() + 1;
    result.on_face = Eigen::MatrixXi::Zero(2, nodes);
    result.bound_multipliers = Eigen::MatrixXd::Zero(2, nodes);
    if (!options_.box) return;
    constexpr double kPi = std::numbers::pi;
    for (int k = 0; k < nodes; ++k) {
      for (int leg = 0; leg < 2; ++leg) {
        const int i = layout_.reduced.theta(k, leg);
        const double lower = leg == 0 ? 0.0 : kPi, upper = lower + kPi;
        result.on_face(leg, k) = x[i] <= lower + kOnFace || x[i] >= upper - kOnFace;
        result.bound_multipliers(leg, k) = z_l[i] - z_u[i];
      }
    }
  }

  DirectTermination Termination(Ipopt::SolverReturn status, bool converged) const {
    if (converged) return DirectTermination::kConverged;
    if (abandoned_) return DirectTermination::kAbandoned;
    if (options_.stop.stop_requested()) return DirectTermination::kStopped;
    if (status == Ipopt::MAXITER_EXCEEDED) return DirectTermination::kMaxIterations;
    return DirectTermination::kSolverFailure;
  }

  const ShootingProblem& problem_;
  const DirectOptions& options_;
  LiftedLayout layout_;
  double h_;
  const std::vector<BoundaryEquation>& equations_;
  Eigen::VectorXd start_;  // reduced unknowns
  Eigen::MatrixXd gauges_;
  Eigen::VectorXd gauge_values_;
  SparsePattern jacobian_;
  std::vector<double> gauge_entries_;
  std::vector<Index> hessian_rows_, hessian_columns_;
  std::vector<std::array<Index, 15>> hessian_slots_;  // per interval, by Pair(a, b)
  std::vector<StepDerivatives> steps_;
  Eigen::VectorXd steps_x_;
  DirectSolution solution_;
  int iterations_ = 0;
  bool abandoned_ = false;
  double start_violation_ = 0.0;  // at iteration 0
};

// Debian's Ipopt factorizes with sequential MUMPS, whose Fortran state is shared by all
// threads: one solve at a time.
std::mutex& IpoptMutex() {
  static std::mutex mutex;
  return mutex;
}

}  // namespace

DirectSolution SolveInteriorPoint(const ShootingProblem& problem,
                                  const Eigen::MatrixXd& theta_guess,
                                  const Eigen::Vector3d& pose_guess, const DirectOptions& options) {
  // Held until Ipopt and MUMPS are torn down too: their destructors call into MUMPS as well.
  std::lock_guard<std::mutex> lock(IpoptMutex());
  Ipopt::SmartPtr<Transcription> nlp = new Transcription(problem, options, theta_guess, pose_guess);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");  // no banner
  app->Options()->SetIntegerValue("max_iter", options.max_iterations);
  app->Options()->SetNumericValue("tol", options.optimality_tolerance);
  app->Options()->SetNumericValue("constr_viol_tol", options.constraint_tolerance);
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  DirectSolution failed;
  failed.termination = DirectTermination::kSolverFailure;
  // No options file: an ipopt.opt in the working directory must not change the results.
  if (app->Initialize("") != Ipopt::Solve_Succeeded) return failed;
  app->OptimizeTNLP(nlp);
  if (nlp->solution().times.size() == 0) return failed;
  return nlp->solution();
}

}  // namespace nauplius::shooting::direct_internal
