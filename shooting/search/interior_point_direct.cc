// The direct transcription of direct_transcription.h solved by Ipopt's primal-dual
// interior-point method (docs/box.md, eq. B8): the same unknowns, boundary equations, gauge
// rows and energy as the SQP (direct_transcription_internal.h), the leg box as bounds on the
// angle unknowns, the exact Hessian of the Lagrangian from the second-order adjoint
// (FinalPoseWithDerivatives). Every iterate stays strictly inside the box, so a start inside it
// cannot slide onto a motion that needs more leg travel than the box allows; the bounds that
// end active (angles at a face, with positive bound multipliers z_L, z_U) are the arc
// structure's candidates. Ipopt is used only here (its headers stay out of every header).
#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <numbers>

#include "nauplius/shooting/search/direct_transcription_internal.h"

namespace nauplius::shooting::direct_internal {

namespace {

using Ipopt::Index;
using Ipopt::Number;

// An angle this close to a bound (radians) rests on it: the barrier leaves active bounds
// ≈ μ/z ≈ 1e-8 away at the final barrier parameter, inactive ones orders of magnitude farther.
constexpr double kOnFace = 1e-5;

class Transcription : public Ipopt::TNLP {
 public:
  Transcription(const ShootingProblem& problem, const DirectOptions& options,
                const Eigen::MatrixXd& theta_guess, const Eigen::Vector3d& pose_guess)
      : problem_(problem),
        options_(options),
        layout_{options.intervals},
        h_(problem.horizon / options.intervals),
        equations_(problem.bc.equations()),
        start_(InitialUnknowns(problem, layout_, theta_guess, pose_guess)),
        gauges_(GaugeRows(problem, options, layout_, theta_guess)),
        gauge_values_(gauges_ * start_),
        energy_hessian_(EnergyHessian(layout_, h_)),
        pose_(problem.horizon) {}

  const DirectSolution& solution() const { return solution_; }
  int iterations() const { return iterations_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = layout_.size();
    m = constraints();
    nnz_jac_g = n * m;            // dense: m ≤ 11 rows
    nnz_h_lag = n * (n + 1) / 2;  // dense lower triangle: φ couples every earlier angle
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
      for (int k = 0; k <= layout_.intervals; ++k) {
        x_l[layout_.theta(k, 0)] = 0.0;
        x_u[layout_.theta(k, 0)] = kPi;
        x_l[layout_.theta(k, 1)] = kPi;
        x_u[layout_.theta(k, 1)] = 2 * kPi;
      }
    }
    for (Index j = 0; j < m; ++j) g_l[j] = g_u[j] = 0.0;
    return true;
  }

  bool get_starting_point(Index n, bool, Number* x, bool, Number*, Number*, Index, bool,
                          Number*) override {
    std::copy(start_.data(), start_.data() + n, x);
    return true;
  }

  bool eval_f(Index n, const Number* x, bool, Number& value) override {
    const Eigen::Map<const Eigen::VectorXd> v(x, n);
    value = 0.5 * v.dot(energy_hessian_ * v);
    return true;
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* gradient) override {
    const Eigen::Map<const Eigen::VectorXd> v(x, n);
    Eigen::Map<Eigen::VectorXd>(gradient, n) = energy_hessian_ * v;
    return true;
  }

  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    const Eigen::Map<const Eigen::VectorXd> v(x, n);
    const Eigen::Vector3d final_pose = FinalPose(v);
    if (!final_pose.allFinite()) return false;
    for (std::size_t j = 0; j < equations_.size(); ++j) {
      g[j] = BoundaryValue(layout_, equations_[j], v, final_pose);
    }
    const Eigen::VectorXd gauge = gauges_ * v - gauge_values_;
    for (Index j = boundary_rows(); j < m; ++j) g[j] = gauge[j - boundary_rows()];
    return true;
  }

  bool eval_jac_g(Index n, const Number* x, bool, Index m, Index, Index* rows, Index* columns,
                  Number* values) override {
    if (values == nullptr) {
      for (Index j = 0, e = 0; j < m; ++j) {
        for (Index i = 0; i < n; ++i, ++e) {
          rows[e] = j;
          columns[e] = i;
        }
      }
      return true;
    }
    const FinalPoseDerivatives& pose = pose_.At(Eigen::Map<const Eigen::VectorXd>(x, n));
    if (!pose.jacobian.allFinite()) return false;
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> jacobian(
        values, m, n);
    for (int j = 0; j < boundary_rows(); ++j) {
      jacobian.row(j) = BoundaryGradient(layout_, equations_[j], pose.jacobian).transpose();
    }
    jacobian.bottomRows(m - boundary_rows()) = gauges_;
    return true;
  }

  bool eval_h(Index n, const Number* x, bool, Number objective_factor, Index, const Number* lambda,
              bool, Index, Index* rows, Index* columns, Number* values) override {
    if (values == nullptr) {
      for (Index i = 0, e = 0; i < n; ++i) {
        for (Index j = 0; j <= i; ++j, ++e) {
          rows[e] = i;
          columns[e] = j;
        }
      }
      return true;
    }
    const Eigen::Vector3d nu = PoseMultiplierWeights(equations_, lambda);
    const Eigen::MatrixXd& hessian = pose_.Hessian(Eigen::Map<const Eigen::VectorXd>(x, n), nu);
    if (!hessian.allFinite()) return false;
    for (Index i = 0, e = 0; i < n; ++i) {
      for (Index j = 0; j <= i; ++j, ++e) {
        values[e] = objective_factor * energy_hessian_(i, j) + hessian(i, j);
      }
    }
    return true;
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Index iteration, Number, Number, Number, Number,
                             Number, Number, Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    iterations_ = iteration;
    return !options_.stop.stop_requested();
  }

  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number* z_l,
                         const Number* z_u, Index, const Number* g, const Number*, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    const Eigen::Map<const Eigen::VectorXd> v(x, n);
    DirectSolution& result = solution_;
    FillPath(problem_, layout_, v, result);
    result.iterations = iterations_;
    result.constraint_violation = 0.0;
    for (int j = 0; j < constraints(); ++j) {
      result.constraint_violation = std::max(result.constraint_violation, std::abs(g[j]));
    }
    result.feasible = result.constraint_violation <= options_.constraint_tolerance;
    result.converged =
        result.feasible && (status == Ipopt::SUCCESS || status == Ipopt::STOP_AT_ACCEPTABLE_POINT);
    result.termination = Termination(status, result.converged);
    const int nodes = layout_.intervals + 1;
    result.on_face = Eigen::MatrixXi::Zero(2, nodes);
    result.bound_multipliers = Eigen::MatrixXd::Zero(2, nodes);
    if (!options_.box) return;
    constexpr double kPi = std::numbers::pi;
    for (int k = 0; k < nodes; ++k) {
      for (int leg = 0; leg < 2; ++leg) {
        const int i = layout_.theta(k, leg);
        const double lower = leg == 0 ? 0.0 : kPi, upper = lower + kPi;
        result.on_face(leg, k) = x[i] <= lower + kOnFace || x[i] >= upper - kOnFace;
        result.bound_multipliers(leg, k) = z_l[i] - z_u[i];
      }
    }
  }

 private:
  int boundary_rows() const { return static_cast<int>(equations_.size()); }
  int constraints() const { return boundary_rows() + static_cast<int>(gauges_.rows()); }

  Eigen::Vector3d FinalPose(const Eigen::Map<const Eigen::VectorXd>& v) const {
    Eigen::MatrixXd theta(2, layout_.intervals + 1);
    for (int k = 0; k <= layout_.intervals; ++k) theta.col(k) = v.segment<2>(layout_.theta(k, 0));
    const Eigen::Vector3d pose0(v[layout_.pose(0)], v[layout_.pose(1)], v[layout_.pose(2)]);
    return IntegratePose(theta, pose0, problem_.horizon).col(layout_.intervals);
  }

  DirectTermination Termination(Ipopt::SolverReturn status, bool converged) const {
    if (converged) return DirectTermination::kConverged;
    if (options_.stop.stop_requested()) return DirectTermination::kStopped;
    if (status == Ipopt::MAXITER_EXCEEDED) return DirectTermination::kMaxIterations;
    return DirectTermination::kSolverFailure;
  }

  const ShootingProblem& problem_;
  const DirectOptions& options_;
  Layout layout_;
  double h_;
  const std::vector<BoundaryEquation>& equations_;
  Eigen::VectorXd start_;
  Eigen::MatrixXd gauges_;
  Eigen::VectorXd gauge_values_;
  Eigen::MatrixXd energy_hessian_;
  FinalPoseEvaluator pose_;  // one forward pass for the Jacobian and the Hessian at one x
  DirectSolution solution_;
  int iterations_ = 0;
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
  std::lock_guard<std::mutex> lock(IpoptMutex());
  // No options file: an ipopt.opt in the working directory must not change the results.
  if (app->Initialize("") != Ipopt::Solve_Succeeded) return failed;
  app->OptimizeTNLP(nlp);
  if (nlp->solution().times.size() == 0) return failed;
  return nlp->solution();
}

}  // namespace nauplius::shooting::direct_internal
