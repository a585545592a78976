#include "nauplius/shooting/continuation/continuation.h"

#include <fmt/format.h>

#include <Eigen/LU>
#include <Eigen/QR>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "nauplius/shooting/solver/shooting_system.h"

namespace nauplius::shooting {

namespace {

using Clock = std::chrono::steady_clock;

struct Linearization {
  Eigen::VectorXd residual;
  Eigen::MatrixXd jacobian;  // equations × (unknowns + 1), scaled columns, λ last
};

// Follows one branch of R(y, λ) = 0 from a solution, in scaled coordinates x = (y/scale, λ).
class BranchFollower {
 public:
  BranchFollower(const ShootingProblem& generic, int parameter_equation, const Nodes& start,
                 double lambda, const ContinuationOptions& options)
      : options_(options),
        system_(generic, parameter_equation, start, options.flow, options.threads),
        n_(system_.unknowns()) {
    Nodes scales(10, generic.segments + 1);
    scales.colwise() = ResidualScales(start);
    scale_ = system_.Pack(scales);
    x_.resize(n_ + 1);
    x_.head(n_) = system_.Pack(start).cwiseQuotient(scale_);
    x_[n_] = lambda;
  }

  const Eigen::VectorXd& x() const { return x_; }
  double lambda() const { return x_[n_]; }
  double tangent_lambda() const { return tangent_.size() ? tangent_[n_] : 0.0; }
  long integrations() const { return system_.integrations(); }
  ShootingProblem ProblemAt(double lambda) const { return system_.ProblemAt(lambda); }
  Nodes NodesOf(const Eigen::VectorXd& x) const {
    return system_.Unpack(x.head(n_).cwiseProduct(scale_));
  }

  // Gauss–Newton at fixed λ (minimum-norm steps) or with the arclength condition
  // normal·(x − anchor) = 0. Returns the iterations used, or −1.
  int Correct(Eigen::VectorXd& x, const Eigen::VectorXd* normal, const Eigen::VectorXd& anchor) {
    double last = std::numeric_limits<double>::infinity();
    for (int iteration = 0; iteration <= kCorrectorIterations; ++iteration) {
      if (!Linearize(x)) return -1;
      const double residual = lin_.residual.cwiseAbs().maxCoeff();
      const double extra = normal ? std::abs(normal->dot(x - anchor)) : 0.0;
      // A growing residual means the predictor left the basin: give up early (a diverging
      // costate also makes every further integration expensive).
      if (!std::isfinite(residual) || residual > 4.0 * last) return -1;
      last = residual;
      if (residual <= kCorrectorTolerance && extra <= 1e-12) return iteration;
      if (iteration == kCorrectorIterations) break;
      Eigen::VectorXd step = Eigen::VectorXd::Zero(n_ + 1);
      if (normal) {
        Eigen::MatrixXd a(lin_.jacobian.rows() + 1, n_ + 1);
        a.topRows(lin_.jacobian.rows()) = lin_.jacobian;
        a.row(lin_.jacobian.rows()) = normal->transpose();
        Eigen::VectorXd b(a.rows());
        b.head(lin_.jacobian.rows()) = -lin_.residual;
        b[lin_.jacobian.rows()] = -normal->dot(x - anchor);
        step = a.colPivHouseholderQr().solve(b);
      } else {
        // Minimum-norm steps do not wander along null directions at singular points.
        step.head(n_) =
            lin_.jacobian.leftCols(n_).completeOrthogonalDecomposition().solve(-lin_.residual);
      }
      if (!step.allFinite()) return -1;
      x += step;
    }
    return -1;
  }

  // Tightens the start on this map; detects a singular start (∂R/∂y rank-deficient beyond
  // the gauges, e.g. the zero-control solution of a rotation problem at Δφ = 0, where any leg
  // angle solves it), where the tangent is not unique.
  int Start(bool& singular) {
    const int iterations = Correct(x_, nullptr, x_);
    if (iterations < 0) return -1;
    singular = Eigen::ColPivHouseholderQR<Eigen::MatrixXd>(lin_.jacobian.leftCols(n_)).rank() < n_;
    return iterations;
  }

  // A λ step with λ fixed after it (natural parameter): secant predictor from `previous`.
  int NaturalStep(double target, const Eigen::VectorXd* previous) {
    Eigen::VectorXd trial = x_;
    if (previous) trial.head(n_) += x_.head(n_) - previous->head(n_);
    trial[n_] = target;
    const int iterations = Correct(trial, nullptr, trial);
    if (iterations >= 0) x_ = trial;
    return iterations;
  }

  // Sets the tangent at the current point, oriented towards increasing direction·λ, and the
  // square row selection of the branch-point test function.
  void InitTangent(double direction) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(n_ + 1);
    e[n_] = direction;
    Linearize(x_);
    tangent_ = TangentFrom(e);
    if (tangent_[n_] * direction < 0) tangent_ = -tangent_;
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(lin_.jacobian.transpose());
    selected_.clear();
    for (int i = 0; i < n_; ++i) selected_.push_back(qr.colsPermutation().indices()[i]);
    tau_ = TestFunction(tangent_);
  }

  // One pseudo-arclength step of length ds. On success x, tangent, test function advance and
  // fold / branch report what was crossed.
  int ArclengthStep(double ds, bool& fold, bool& branch, double& fold_fraction) {
    Eigen::VectorXd trial = x_ + ds * tangent_;
    const Eigen::VectorXd anchor = trial;
    const int iterations = Correct(trial, &tangent_, anchor);
    if (iterations < 0) return -1;
    const Eigen::VectorXd next = TangentFrom(tangent_);
    const double next_tau = TestFunction(next);
    fold = next[n_] * tangent_[n_] < 0.0;
    fold_fraction = fold ? tangent_[n_] / (tangent_[n_] - next[n_]) : 0.0;
    branch = next_tau * tau_ < 0.0;
    previous_ = x_;
    x_ = trial;
    tangent_ = next;
    tau_ = next_tau;
    return iterations;
  }
  const Eigen::VectorXd& previous() const { return previous_; }

  // Replaces the current point by the point at λ = target on the secant previous → current.
  int LandOn(double target) {
    const double w = (target - previous_[n_]) / (x_[n_] - previous_[n_]);
    Eigen::VectorXd landing = previous_ + w * (x_ - previous_);
    landing[n_] = target;
    const int iterations = Correct(landing, nullptr, landing);
    if (iterations >= 0) x_ = landing;
    return iterations;
  }

 private:
  bool Linearize(const Eigen::VectorXd& x) {
    Eigen::MatrixXd jy;
    Eigen::VectorXd jl;
    if (!system_.Evaluate(x.head(n_).cwiseProduct(scale_), x[n_], lin_.residual, &jy, &jl))
      return false;
    lin_.jacobian.resize(system_.equations(), n_ + 1);
    lin_.jacobian.leftCols(n_) = jy * scale_.asDiagonal();
    lin_.jacobian.col(n_) = jl;
    return true;
  }
  // Unit tangent of {R = 0} at the last linearization: [J; previousᵀ] t = (0, 1).
  Eigen::VectorXd TangentFrom(const Eigen::VectorXd& previous) const {
    Eigen::MatrixXd a(lin_.jacobian.rows() + 1, n_ + 1);
    a.topRows(lin_.jacobian.rows()) = lin_.jacobian;
    a.row(lin_.jacobian.rows()) = previous.transpose();
    Eigen::VectorXd b = Eigen::VectorXd::Zero(a.rows());
    b[lin_.jacobian.rows()] = 1.0;
    const Eigen::VectorXd t = a.colPivHouseholderQr().solve(b);
    return t / t.norm();
  }
  double TestFunction(const Eigen::VectorXd& t) const {
    Eigen::MatrixXd b(n_ + 1, n_ + 1);
    for (int i = 0; i < n_; ++i) b.row(i) = lin_.jacobian.row(selected_[i]);
    b.row(n_) = t.transpose();
    return Eigen::PartialPivLU<Eigen::MatrixXd>(b).determinant();
  }

  const ContinuationOptions& options_;
  ShootingSystem system_;
  int n_;
  Eigen::VectorXd scale_, x_, tangent_, previous_;
  Linearization lin_;
  std::vector<int> selected_;
  double tau_ = 0.0;
};

}  // namespace

ContinuationResult Continue(const ShootingProblem& problem, int parameter_equation,
                            const Nodes& start, const ContinuationOptions& options) {
  if (options.steps < 1) throw std::invalid_argument("--steps must be at least 1");
  if (!(options.to != options.from)) throw std::invalid_argument("--from and --to must differ");
  if (parameter_equation < 0 ||
      parameter_equation >= static_cast<int>(problem.bc.equations().size())) {
    throw std::invalid_argument("the swept equation does not exist");
  }
  const auto started = Clock::now();
  ContinuationResult result;
  // Gauges and phase conditions must hold along the whole sweep: take them from a generic
  // parameter value; a special value (e.g. Δφ = 0, where periodic strokes gain the
  // time-shift symmetry) then shows as a singular start.
  ShootingProblem generic = problem;
  generic.bc.SetValue(parameter_equation,
                      options.from + 0.3819660112501051 * (options.to - options.from));
  const double direction = options.to > options.from ? 1.0 : -1.0;
  const double span = std::abs(options.to - options.from);
  const double grid = span / options.steps;
  const int max_points = options.max_points > 0 ? options.max_points : 20 * options.steps;
  long integrations = 0;

  auto record = [&](const BranchFollower& f, int iterations) {
    ContinuationPoint point;
    point.value = f.lambda();
    point.tangent_parameter = f.tangent_lambda();
    point.corrector_iterations = iterations;
    const ShootingProblem here = f.ProblemAt(point.value);
    Nodes nodes = f.NodesOf(f.x());
    point.extremal.gauges = ChooseGauges(here.bc);
    point.extremal.box_shift = FitToBox(here.bc, SampleLegAngles(here, nodes));
    if (point.extremal.box_shift.any()) ApplyBoxShift(point.extremal.box_shift, nodes);
    point.extremal.verification = VerifyExtremal(here, nodes, options.verification);
    point.extremal.nodes = std::move(nodes);
    if (options.progress) {
      options.progress(static_cast<int>(result.points.size()), point.value,
                       point.extremal.energy());
    }
    result.points.push_back(std::move(point));
  };
  // A lower extremal at the current value from the probe (global search), if any.
  auto probe = [&](const BranchFollower& f) -> std::optional<Extremal> {
    if (!options.probe) return std::nullopt;
    std::optional<Extremal> found = options.probe(f.ProblemAt(f.lambda()));
    const double current = result.points.back().extremal.energy();
    if (found && found->converged() &&
        found->energy() < current - 1e-6 * std::abs(current) - 1e-12) {
      return found;
    }
    return std::nullopt;
  };

  Nodes from_nodes = start;
  double from_value = options.from;
  bool first_segment = true;
  while (true) {
    BranchFollower f(generic, parameter_equation, from_nodes, from_value, options);
    bool singular = false;
    const int first = f.Start(singular);
    if (first < 0) {
      result.status = fmt::format(
          "the start point does not solve the problem at {:.6g} (corrector failed)", from_value);
      break;
    }
    if (first_segment) record(f, first);
    first_segment = false;
    std::optional<Extremal> jump;
    bool finished = false;

    if (options.method == ContinuationMethod::kNatural) {
      std::optional<Eigen::VectorXd> previous;
      while (!finished && !jump) {
        const int k =
            static_cast<int>(std::llround(std::abs(f.lambda() - options.from) / grid)) + 1;
        if (k > options.steps) {
          finished = true;
          result.completed = true;
          break;
        }
        const double target = options.from + direction * grid * k;
        const Eigen::VectorXd before = f.x();
        const int iterations = f.NaturalStep(target, previous ? &*previous : nullptr);
        if (iterations < 0) {
          result.status = fmt::format(
              "corrector failed at the parameter value {:.6g} (natural-parameter "
              "step from {:.6g}; a fold is likely: use the arclength method)",
              target, before[before.size() - 1]);
          finished = true;
          break;
        }
        previous = before;
        record(f, iterations);
        if (options.probe_every > 0 &&
            static_cast<int>(result.points.size()) % options.probe_every == 0)
          jump = probe(f);
      }
    } else {
      if (singular) {
        // The branch is not unique here (a symmetry that the rest of the sweep does not have,
        // or a degenerate solution): take the probe's solution one grid step on, else a
        // natural step.
        const double next = f.lambda() + direction * grid;
        if (options.probe) {
          std::optional<Extremal> found = options.probe(f.ProblemAt(next));
          if (found && found->converged()) {
            from_nodes = found->nodes;
            from_value = next;
            first_segment = true;
            integrations += f.integrations();
            continue;
          }
        }
        const int iterations = f.NaturalStep(next, nullptr);
        if (iterations < 0) {
          result.status =
              fmt::format("singular start at {:.6g} and the first step failed", f.lambda());
          break;
        }
        record(f, iterations);
      }
      f.InitTangent(direction);
      double ds = grid / std::max(std::abs(f.tangent_lambda()), 1e-3);
      const double ds_cap = 4.0 * ds, ds_min = ds / 256.0;
      while (!finished && !jump) {
        if (static_cast<int>(result.points.size()) >= max_points) {
          result.status = fmt::format("stopped after {} points (--max-points)", max_points);
          finished = true;
          break;
        }
        // Never coarser than the requested resolution in λ.
        const double step =
            std::min({ds, ds_cap, grid / std::max(std::abs(f.tangent_lambda()), 1e-3)});
        bool fold = false, branch = false;
        double fraction = 0.0;
        const double before_tangent = f.tangent_lambda();
        const int iterations = f.ArclengthStep(step, fold, branch, fraction);
        if (iterations < 0) {
          ds = step * 0.5;
          if (ds < ds_min) {
            result.status = fmt::format(
                "corrector failed near the parameter value {:.6g} after halving "
                "the step to {:.2e}",
                f.lambda(), ds);
            finished = true;
          }
          continue;
        }
        // Passing `to` (no fold in between): land on it exactly.
        if ((f.lambda() - options.to) * direction >= 0.0 && !fold) {
          const int landed =
              std::abs(f.lambda() - options.to) <= 1e-12 * span ? iterations : f.LandOn(options.to);
          if (landed >= 0) {
            record(f, landed);
            result.completed = true;
            finished = true;
            break;
          }
        }
        record(f, iterations);
        const int last = static_cast<int>(result.points.size()) - 1;
        if (fold) {
          const double value = f.previous()[f.previous().size() - 1] +
                               fraction * (f.lambda() - f.previous()[f.previous().size() - 1]);
          result.folds.push_back({value,
                                  result.points[last - 1].extremal.energy() * (1 - fraction) +
                                      result.points[last].extremal.energy() * fraction,
                                  last - 1});
          (void)before_tangent;
        }
        if (branch) {
          result.branch_points.push_back(
              {0.5 * (f.previous()[f.previous().size() - 1] + f.lambda()),
               0.5 * (result.points[last - 1].extremal.energy() +
                      result.points[last].extremal.energy()),
               last - 1});
        }
        // Probes: right after a fold or branch point, and every probe_every points.
        const bool due = options.probe_every > 0 && (last % options.probe_every == 0);
        if ((fold || branch) && options.probe) {
          jump = probe(f);
        } else if (due) {
          jump = probe(f);
        }
        if (iterations <= 2) ds = std::min(1.5 * step, ds_cap);
        if (iterations >= 5) ds = step * 0.6;
        const double low = std::min(options.from, options.to) - span;
        const double high = std::max(options.from, options.to) + span;
        if (f.lambda() < low || f.lambda() > high) {
          result.status =
              fmt::format("the branch left the interval (parameter {:.6g})", f.lambda());
          finished = true;
        }
      }
    }
    integrations += f.integrations();
    if (jump) {
      result.jumps.push_back({f.lambda(), result.points.back().extremal.energy(), jump->energy(),
                              static_cast<int>(result.points.size()) - 1});
      from_nodes = jump->nodes;
      from_value = f.lambda();
      first_segment = true;
      continue;
    }
    break;
  }
  if (result.completed) result.status = "completed";
  if (result.status.empty()) result.status = "stopped";
  result.integrations = integrations;
  result.seconds = std::chrono::duration<double>(Clock::now() - started).count();
  return result;
}

}  // namespace nauplius::shooting
