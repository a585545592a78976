#include "nauplius/shooting/continuation/continuation.h"

#include <fmt/format.h>

#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <utility>

#include "nauplius/core/errors.h"
#include "nauplius/core/thread_pool.h"
#include "nauplius/hamiltonian/normal_hamiltonian.h"
#include "nauplius/shooting/solver/shooting_system.h"

namespace nauplius::shooting {

namespace {

using Clock = std::chrono::steady_clock;

// A generic parameter value for gauges and phase conditions (the golden section of the
// interval): a special value such as Δφ = 0, where periodic strokes gain the time-shift
// symmetry, then shows as a singular start instead of fixing the wrong gauges for the sweep.
constexpr double kGenericFraction = 0.3819660112501051;
// Relative size of the smallest singular value of ∂R/∂y below which a start is singular.
constexpr double kSingularStart = 1e-10;
// A branch with this many folds within one grid step chatters; at most kMaxRecoveries jumps
// ahead past branches that ended.
constexpr int kChatterFolds = 6;
// An arclength step is accepted when the corrected point lies within this multiple of the
// step length of the predictor, which holds on a smooth branch as the step shrinks.
constexpr double kMaxCorrectionDistance = 1.0;
constexpr int kMaxRecoveries = 50;
// Bisections of a step that locate a fold or branch point on it: 2^-16 of the step, so λ at a
// fold (quadratic there) to ~1e-10 of the step.
constexpr int kTurnBisections = 16;
// A step may land on the next grid value (a grid step) when the corrector of the step before
// converged within this many iterations: where the branch is smooth at the step length. After
// harder steps the λ-plane can cut the branch at a shallow angle (measured on a stroke sweep
// in φ(T) near its branch points: grid steps failed, or took 5–6 iterations where arclength
// steps took 3–4, and the sweep became slower than with arclength steps only).
constexpr int kGridStepAfter = 3;

struct Linearization {
  Eigen::VectorXd residual;
  Eigen::MatrixXd jacobian;  // equations × (unknowns + 1), scaled columns, λ last
};

// Follows one branch of R(y, λ) = 0 from a solution, in scaled coordinates x = (y/scale, λ).
// y: every node value except the symmetry gauges of z(0), then the junction times.
class BranchFollower {
 public:
  BranchFollower(const ShootingProblem& generic, const ArcStructure& structure,
                 const std::vector<SweptEquation>& swept, const Nodes& start, double lambda,
                 const ContinuationOptions& options)
      : system_(generic, structure, start, options.flow, options.threads),
        swept_(swept),
        held_values_(start.col(0)) {
    const std::vector<int>& held = system_.gauges().symmetry_held;
    for (int i = 0; i < 10 * (system_.segments() + 1); ++i) {
      if (i < 10 && std::find(held.begin(), held.end(), i) != held.end()) continue;
      free_.push_back(i);
    }
    n_ = static_cast<int>(free_.size()) + system_.junction_count();
    const Vector10 scales = ResidualScales(start);
    scale_.resize(n_);
    for (std::size_t j = 0; j < free_.size(); ++j) scale_[j] = scales[free_[j] % 10];
    for (int a = 0; a < system_.junction_count(); ++a) scale_[free_.size() + a] = 1.0;
    x_.resize(n_ + 1);
    x_.head(n_) = Pack(start, structure.junctions).cwiseQuotient(scale_);
    x_[n_] = lambda;
  }

  const Eigen::VectorXd& x() const { return x_; }
  double lambda() const { return x_[n_]; }
  double tangent_lambda() const { return tangent_.size() ? tangent_[n_] : 0.0; }
  long integrations() const { return system_.integrations(); }
  ShootingProblem ProblemAt(double lambda) const {
    ShootingProblem p = system_.problem();
    for (const SweptEquation& s : swept_) p.bc.SetValue(s.equation, s.coefficient * lambda);
    return p;
  }
  // The nodes and the structure (with junction times) of a point.
  Nodes NodesOf(const Eigen::VectorXd& x) const {
    const Eigen::VectorXd y = x.head(n_).cwiseProduct(scale_);
    Nodes nodes(10, system_.segments() + 1);
    nodes.col(0) = held_values_;
    for (std::size_t j = 0; j < free_.size(); ++j) nodes.data()[free_[j]] = y[j];
    return nodes;
  }
  ArcStructure StructureOf(const Eigen::VectorXd& x) const {
    ArcStructure structure = system_.structure();
    for (int a = 0; a < system_.junction_count(); ++a) {
      structure.junctions[a] = x[free_.size() + a] * scale_[free_.size() + a];
    }
    return structure;
  }

  // Gauss–Newton at fixed λ (minimum-norm steps) or with the arclength condition
  // normal·(x − anchor) = 0. Returns the iterations used, or −1.
  // Iterates farther than max_distance from the anchor give up at once.
  int Correct(Eigen::VectorXd& x, const Eigen::VectorXd* normal, const Eigen::VectorXd& anchor,
              double max_distance = std::numeric_limits<double>::infinity()) {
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
      const Eigen::VectorXd step = CorrectorStep(x, normal, anchor);
      if (!step.allFinite()) return -1;
      x += step;
      if ((x - anchor).norm() > max_distance) return -1;
    }
    return -1;
  }

  // Tightens the start on this map; `singular` when ∂R/∂y is rank-deficient beyond the gauges
  // (e.g. the zero-control solution of a rotation problem at Δφ = 0, where any leg angle
  // solves it), where the tangent is not unique.
  int Start(bool& singular) {
    const int iterations = Correct(x_, nullptr, x_);
    if (iterations < 0) return -1;
    // Singular means a null direction to rounding (σ_min ≤ kSingularStart·σ_max): near-singular
    // points of a regular branch (σ_min/σ_max ≈ 1e-6 occurs) must not be mistaken for one, or
    // the path would depend on the rounding of a particular build.
    const Eigen::VectorXd sigma =
        Eigen::BDCSVD<Eigen::MatrixXd>(lin_.jacobian.leftCols(n_)).singularValues();
    singular = sigma.size() == 0 || sigma[sigma.size() - 1] <= kSingularStart * sigma[0];
    return iterations;
  }

  // A λ step with λ fixed after it (natural parameter): secant predictor from `previous`.
  int NaturalStep(double target, const Eigen::VectorXd* previous) {
    Eigen::VectorXd trial = x_;
    if (previous) trial.head(n_) += x_.head(n_) - previous->head(n_);
    trial[n_] = target;
    const int iterations = Correct(trial, nullptr, trial);
    if (iterations >= 0) {
      previous_ = x_;
      x_ = trial;
    }
    return iterations;
  }

  // Sets the tangent at the current point, oriented towards increasing direction·λ, and the
  // square row selection of the branch-point test function. False when the linearization
  // fails (an integration does not go through).
  bool InitTangent(double direction) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(n_ + 1);
    e[n_] = direction;
    if (!Linearize(x_)) return false;
    tangent_ = TangentFrom(e);
    if (tangent_[n_] * direction < 0) tangent_ = -tangent_;
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(lin_.jacobian.transpose());
    selected_.clear();
    for (int i = 0; i < n_; ++i) selected_.push_back(qr.colsPermutation().indices()[i]);
    tau_ = TestFunction(tangent_);
    return true;
  }

  struct StepReport {
    int iterations = -1;
    bool fold = false, branch = false;
    double fold_fraction = 0.0;
  };
  // One pseudo-arclength step of length ds. On success x, tangent, test function advance.
  StepReport ArclengthStep(double ds) {
    StepReport report;
    Eigen::VectorXd trial = x_ + ds * tangent_;
    const Eigen::VectorXd anchor = trial;
    report.iterations = Correct(trial, &tangent_, anchor);
    if (report.iterations < 0) return report;
    // The corrector may converge onto another branch the hyperplane cuts (measured: a step
    // from distance 0.17 towards 0.1 landed on the rest state at distance 0, 1.5 ds from the
    // predictor, from which the sweep chattered for 280 s). On a branch followed with a small
    // enough step the corrected point stays near the predictor: otherwise the step is
    // rejected like a failed correction, and halved. (A bound on the tangent's turn as well,
    // cos > 0.7, also rejected sharp but genuine turns and changed which branch a stroke
    // sweep in φ(T) followed; the jumps it was meant for all moved > 1.4 ds.)
    if ((trial - anchor).norm() > kMaxCorrectionDistance * ds) {
      report.iterations = -1;
      return report;
    }
    AdvanceTo(trial, report);
    return report;
  }

  // A step of length ds along the tangent that ends at λ = lambda (a grid value), corrected
  // with λ held there (minimum-norm Gauss–Newton, like a grid point's correction). Accepted on
  // the same distance test as an arclength step, which here also ends the correction as soon
  // as an iterate fails it (measured: corrections that wandered off spent 3× the time of the
  // whole sweep's other integrations); folds and branch points as there.
  StepReport GridStep(double ds, double lambda) {
    StepReport report;
    Eigen::VectorXd trial = x_ + ds * tangent_;
    trial[n_] = lambda;
    const Eigen::VectorXd predictor = trial;
    report.iterations = Correct(trial, nullptr, predictor, kMaxCorrectionDistance * ds);
    if (report.iterations < 0) return report;
    if ((trial - predictor).norm() > kMaxCorrectionDistance * ds) {
      report.iterations = -1;
      return report;
    }
    AdvanceTo(trial, report);
    return report;
  }
  double previous_lambda() const { return previous_[n_]; }

  // The point at λ = target on the secant previous → current, corrected, without moving the
  // follower (grid points between arclength steps). Empty when the corrector fails.
  // The secant start fails when the step went around a fold; then the nearer end of the step.
  std::optional<Eigen::VectorXd> CorrectedAt(double target, int& iterations) {
    const double w = (target - previous_[n_]) / (x_[n_] - previous_[n_]);
    Eigen::VectorXd nearer = w < 0.5 ? previous_ : x_;
    nearer[n_] = target;
    Eigen::VectorXd point = previous_ + w * (x_ - previous_);
    point[n_] = target;
    for (Eigen::VectorXd* start : {&point, &nearer}) {
      iterations = Correct(*start, nullptr, *start);
      if (iterations >= 0) return *start;
    }
    return std::nullopt;
  }

  // Where along the last step (previous → current point) test(tangent) changes sign: bisection
  // over branch points on hyperplanes normal to the step's chord, each tangent oriented along
  // the chord (docs/methods.md §M7). Empty when a correction fails or the sign does not change.
  std::optional<Eigen::VectorXd> LocateInStep(
      const std::function<double(const BranchFollower&, const Eigen::VectorXd&)>& test) {
    const Eigen::VectorXd chord = (x_ - previous_).normalized();
    auto at = [&](double w, Eigen::VectorXd& point) -> std::optional<double> {
      point = previous_ + w * (x_ - previous_);
      const Eigen::VectorXd anchor = point;
      if (Correct(point, &chord, anchor) < 0) return std::nullopt;
      return test(*this, TangentFrom(chord));
    };
    Eigen::VectorXd point;
    const std::optional<double> first = at(0.0, point), last = at(1.0, point);
    if (!first || !last || (*first < 0) == (*last < 0)) return std::nullopt;
    double lo = 0.0, hi = 1.0;
    for (int i = 0; i < kTurnBisections; ++i) {
      const double w = 0.5 * (lo + hi);
      const std::optional<double> value = at(w, point);
      if (!value) return std::nullopt;
      ((*value < 0) == (*first < 0) ? lo : hi) = w;
    }
    return point;
  }
  double TangentLambda(const Eigen::VectorXd& t) const { return t[n_]; }
  double BranchTest(const Eigen::VectorXd& t) const { return TestFunction(t); }

  // The branch where the hyperplane normal to the chord from the current point to b crosses it
  // at current + w·(b − current): an arclength correction along the chord. Empty when the
  // corrector fails, or when b holds other gauge values (it was followed from another start).
  std::optional<Eigen::VectorXd> OnChord(const Nodes& b, const std::vector<double>& junctions,
                                         double lambda_b, double w) {
    for (int i : system_.gauges().symmetry_held) {
      if (std::abs(b(i, 0) - held_values_[i]) > 1e-12 * std::max(1.0, std::abs(held_values_[i])))
        return std::nullopt;
    }
    Eigen::VectorXd end(n_ + 1);
    end.head(n_) = Pack(b, junctions).cwiseQuotient(scale_);
    end[n_] = lambda_b;
    const Eigen::VectorXd chord = (end - x_).normalized();
    Eigen::VectorXd point = x_ + w * (end - x_);
    const Eigen::VectorXd anchor = point;
    if (Correct(point, &chord, anchor) < 0) return std::nullopt;
    return point;
  }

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
  Eigen::VectorXd Pack(const Nodes& nodes, const std::vector<double>& junctions) const {
    Eigen::VectorXd y(n_);
    for (std::size_t j = 0; j < free_.size(); ++j) y[j] = nodes.data()[free_[j]];
    for (int a = 0; a < system_.junction_count(); ++a) y[free_.size() + a] = junctions[a];
    return y;
  }

  // Moves the follower to the corrected point `next_x` (linearized there by the corrector's
  // last iteration): its tangent, oriented along the previous one, and the sign changes of
  // the tangent's λ-component (a fold) and of the branch-point test function in between.
  void AdvanceTo(const Eigen::VectorXd& next_x, StepReport& report) {
    const Eigen::VectorXd next = TangentFrom(tangent_);
    const double next_tau = TestFunction(next);
    report.fold = next[n_] * tangent_[n_] < 0.0;
    report.fold_fraction = report.fold ? tangent_[n_] / (tangent_[n_] - next[n_]) : 0.0;
    report.branch = next_tau * tau_ < 0.0;
    previous_ = x_;
    x_ = next_x;
    tangent_ = next;
    tau_ = next_tau;
  }

  Eigen::VectorXd CorrectorStep(const Eigen::VectorXd& x, const Eigen::VectorXd* normal,
                                const Eigen::VectorXd& anchor) const {
    Eigen::VectorXd step = Eigen::VectorXd::Zero(n_ + 1);
    if (normal) {
      Eigen::MatrixXd a(lin_.jacobian.rows() + 1, n_ + 1);
      a.topRows(lin_.jacobian.rows()) = lin_.jacobian;
      a.row(lin_.jacobian.rows()) = normal->transpose();
      Eigen::VectorXd b(a.rows());
      b.head(lin_.jacobian.rows()) = -lin_.residual;
      b[lin_.jacobian.rows()] = -normal->dot(x - anchor);
      return a.colPivHouseholderQr().solve(b);
    }
    // Minimum-norm steps do not wander along null directions at singular points.
    step.head(n_) =
        lin_.jacobian.leftCols(n_).completeOrthogonalDecomposition().solve(-lin_.residual);
    return step;
  }

  bool Linearize(const Eigen::VectorXd& x) {
    for (const SweptEquation& s : swept_)
      system_.SetEquationValue(s.equation, s.coefficient * x[n_]);
    const ArcStructure structure = StructureOf(x);
    const SystemEvaluation e = system_.Evaluate(NodesOf(x), structure.junctions, true);
    if (!e.ok()) return false;
    const Eigen::MatrixXd full = system_.DenseJacobian(e);
    lin_.residual = e.residual;
    lin_.jacobian.resize(system_.rows(), n_ + 1);
    for (std::size_t j = 0; j < free_.size(); ++j) {
      lin_.jacobian.col(Eigen::Index(j)) = full.col(free_[j]) * scale_[j];
    }
    const int junction_column = 10 * (system_.segments() + 1);
    for (int a = 0; a < system_.junction_count(); ++a) {
      lin_.jacobian.col(Eigen::Index(free_.size() + a)) =
          full.col(junction_column + a) * scale_[free_.size() + a];
    }
    lin_.jacobian.col(n_).setZero();
    // Each equation is a·c(0) + b·c(T) − coefficient·λ = 0 (weighted).
    for (const SweptEquation& s : swept_) {
      lin_.jacobian(system_.EquationRow(s.equation), n_) =
          -s.coefficient * system_.EquationRowWeight(s.equation);
    }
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

  ShootingSystem system_;
  std::vector<SweptEquation> swept_;
  Vector10 held_values_;
  std::vector<int> free_;  // indices into the 10(K+1) node values
  int n_ = 0;
  Eigen::VectorXd scale_, x_, tangent_, previous_;
  Linearization lin_;
  std::vector<int> selected_;
  double tau_ = 0.0;
};

// The problem at the generic value from + kGenericFraction·(to − from), whose gauges every
// follower of a sweep holds.
ShootingProblem GenericProblem(const ShootingProblem& problem,
                               const std::vector<SweptEquation>& swept,
                               const ContinuationOptions& options) {
  ShootingProblem generic = problem;
  const double value = options.from + kGenericFraction * (options.to - options.from);
  for (const SweptEquation& s : swept) generic.bc.SetValue(s.equation, s.coefficient * value);
  return generic;
}

// The point x of follower f as a sweep reports it: nodes moved into the box where a symmetry
// allows, verified (or, unverified, with the energy from H(z(0)) only, for the turning-point
// bookkeeping of internal homotopies).
ContinuationPoint PointOf(const BranchFollower& f, const Eigen::VectorXd& x,
                          const ContinuationOptions& options) {
  ContinuationPoint point;
  point.value = x[x.size() - 1];
  point.tangent_parameter = f.tangent_lambda();
  const ShootingProblem here = f.ProblemAt(point.value);
  Extremal& e = point.extremal;
  e.structure = f.StructureOf(x);
  e.nodes = f.NodesOf(x);
  e.gauges = ChooseGauges(here.bc, !e.structure.unconstrained(), e.structure.pins_ends());
  if (e.structure.unconstrained()) {
    const auto samples = SampleLegAngles(here, e.nodes, options.flow.integrator.stop);
    if (samples) e.box_shift = FitToBox(here.bc, *samples);
    if (e.box_shift.any()) ApplyBoxShift(e.box_shift, e.nodes);
  }
  if (options.verify_every_point) {
    e.verification = VerifyExtremal(here, e.structure, e.nodes, options.verification);
  } else {
    const hamiltonian::NormalHamiltonian h(core::SwimmerModel{2});
    e.verification.hamiltonian = h.Value(e.nodes.col(0).data());
    e.verification.energy = 2.0 * e.verification.hamiltonian * here.horizon;
  }
  return point;
}

// The nodes of a reported point as its follower held them (before the box shift).
Nodes UnshiftedNodes(const Extremal& e) {
  Nodes nodes = e.nodes;
  BoxShift inverse = e.box_shift;
  inverse.symmetry.body_label = -inverse.symmetry.body_label;
  inverse.symmetry.rotation = -inverse.symmetry.rotation;
  inverse.turns[0] = -inverse.turns[0];
  inverse.turns[1] = -inverse.turns[1];
  if (e.box_shift.any()) ApplyBoxShift(inverse, nodes);
  return nodes;
}

// One sweep: follows branches from the start, records verified points, folds, branch points
// and jumps to lower extremals the probe finds.
class Sweep {
 public:
  Sweep(const ShootingProblem& problem, const std::vector<SweptEquation>& swept,
        const ContinuationOptions& options)
      : problem_(problem),
        swept_(swept),
        options_(options),
        direction_(options.to > options.from ? 1.0 : -1.0),
        span_(std::abs(options.to - options.from)),
        grid_(span_ / options.steps),
        generic_(GenericProblem(problem, swept, options)),
        furthest_(options.from) {}

  ContinuationResult Run(const Extremal& start) {
    const auto started = Clock::now();
    Extremal from = start;
    double from_value = options_.from;
    bool first_segment = true;
    for (;;) {
      BranchFollower f(generic_, from.structure, swept_, from.nodes, from_value, options_);
      std::optional<Extremal> next = FollowBranch(f, first_segment, from_value);
      integrations_ += f.integrations();
      if (!next) break;
      from = std::move(*next);
      first_segment = true;
    }
    for (auto& [index, point] : grid_points_) result_.grid.push_back(std::move(point));
    if (options_.verify_every_point) CheckGridCovered();
    if (result_.message.empty()) result_.message = ContinuationStatusName(result_.status);
    if (!options_.verify_every_point && !result_.points.empty()) {
      ContinuationPoint& last = result_.points.back();
      ShootingProblem here = problem_;
      for (const SweptEquation& s : swept_)
        here.bc.SetValue(s.equation, s.coefficient * last.value);
      last.extremal.verification =
          VerifyExtremal(here, last.extremal.structure, last.extremal.nodes, options_.verification);
    }
    result_.integrations = integrations_;
    result_.seconds = std::chrono::duration<double>(Clock::now() - started).count();
    return std::move(result_);
  }

 private:
  // Follows one branch; returns the extremal to restart from (a jump or a singular start's
  // replacement), or nothing when the sweep is over. `from_value` is updated for restarts.
  std::optional<Extremal> FollowBranch(BranchFollower& f, bool& first_segment, double& from_value) {
    bool singular = false;
    const int first = f.Start(singular);
    if (first < 0) {
      if (Stopped()) return std::nullopt;  // a deadline, not a bad start
      Finish(ContinuationStatus::kStartFailed,
             fmt::format("the start point does not solve the problem at {:.6g} (corrector failed)",
                         from_value));
      return std::nullopt;
    }
    if (first_segment) Record(f, first);
    first_segment = false;
    if (options_.method == ContinuationMethod::kNatural) return FollowNatural(f, from_value);
    if (singular) {
      std::optional<Extremal> replacement = StepOverSingularStart(f, from_value);
      if (replacement || Finished()) return replacement;
    }
    return FollowArclength(f, from_value);
  }

  std::optional<Extremal> FollowNatural(BranchFollower& f, double& from_value) {
    bool have_previous = false;
    Eigen::VectorXd previous;
    for (;;) {
      if (Stopped()) return std::nullopt;
      const int k =
          static_cast<int>(std::llround(std::abs(f.lambda() - options_.from) / grid_)) + 1;
      if (k > options_.steps) {
        Finish(ContinuationStatus::kCompleted, "completed");
        return std::nullopt;
      }
      const double target = options_.from + direction_ * grid_ * k;
      const Eigen::VectorXd before = f.x();
      const int iterations = f.NaturalStep(target, have_previous ? &previous : nullptr);
      if (iterations < 0) {
        Finish(ContinuationStatus::kCorrectorFailed,
               fmt::format("corrector failed at the parameter value {:.6g} (natural-parameter "
                           "step from {:.6g}; a fold is likely: use the arclength method)",
                           target, before[before.size() - 1]));
        return std::nullopt;
      }
      previous = before;
      have_previous = true;
      Record(f, iterations);
      if (ProbeDue()) {
        if (std::optional<Extremal> jump = ProbeForLower(f)) {
          from_value = f.lambda();
          return jump;
        }
      }
    }
  }

  // At a singular start (the branch is not unique here: a symmetry the rest of the sweep
  // lacks, or a degenerate solution) take the probe's solution one grid step on, else a
  // natural step.
  std::optional<Extremal> StepOverSingularStart(BranchFollower& f, double& from_value) {
    const double next = f.lambda() + direction_ * grid_;
    if (options_.probe) {
      std::optional<Extremal> found = options_.probe(f.ProblemAt(next));
      if (found && found->converged()) {
        from_value = next;
        return found;
      }
    }
    const int iterations = f.NaturalStep(next, nullptr);
    if (iterations < 0) {
      Finish(ContinuationStatus::kCorrectorFailed,
             fmt::format("singular start at {:.6g} and the first step failed", f.lambda()));
      return std::nullopt;
    }
    Record(f, iterations);
    return std::nullopt;
  }

  std::optional<Extremal> FollowArclength(BranchFollower& f, double& from_value) {
    if (!f.InitTangent(direction_)) {
      Finish(ContinuationStatus::kCorrectorFailed,
             fmt::format("cannot linearize at the parameter value {:.6g}", f.lambda()));
      return std::nullopt;
    }
    double ds = grid_ / std::max(std::abs(f.tangent_lambda()), 1e-3);
    const double ds_cap = 4.0 * ds, ds_min = ds / 256.0;
    // Grid steps only after an easy step (kGridStepAfter); a failed one is taken again as an
    // arclength step of the same length.
    int last_iterations = kCorrectorIterations;
    bool grid_step_failed = false;
    for (;;) {
      if (Stopped() || PointLimitReached()) return std::nullopt;
      // Never coarser than the requested resolution in λ.
      const double step =
          std::min({ds, ds_cap, grid_ / std::max(std::abs(f.tangent_lambda()), 1e-3)});
      const std::optional<long> landing = last_iterations <= kGridStepAfter && !grid_step_failed
                                              ? GridValueWithin(f, step)
                                              : std::nullopt;
      const BranchFollower::StepReport report = Step(f, step, landing);
      grid_step_failed = landing && report.iterations < 0;
      if (grid_step_failed) continue;  // the same step again, as an arclength step
      if (report.iterations < 0) {
        ds = step * 0.5;
        if (ds < ds_min) {
          Finish(ContinuationStatus::kCorrectorFailed,
                 fmt::format("corrector failed near the parameter value {:.6g} after halving the "
                             "step to {:.2e}",
                             f.lambda(), ds));
          return RecoverAhead(from_value);
        }
        continue;
      }
      for (long j : LandOnCrossedGridValues(f)) {
        if (std::optional<Extremal> jump = JumpAtGridValue(j, from_value)) return jump;
      }
      last_iterations = report.iterations;
      if (LandedOnEnd(f, report)) return std::nullopt;
      Record(f, report.iterations);
      if (landing) {
        if (std::optional<Extremal> jump = JumpAtGridValue(*landing, from_value)) return jump;
      }
      NoteTurningPoints(f, report);
      if (report.fold && Chattering()) {
        Finish(ContinuationStatus::kCorrectorFailed,
               fmt::format("chattering: {} folds within one grid step near {:.6g}", kChatterFolds,
                           f.lambda()));
        return RecoverAhead(from_value);
      }
      if (std::optional<Extremal> jump = ProbeAfterTurningPoint(f, report, from_value)) {
        return jump;
      }
      if (report.iterations <= 2) ds = std::min(1.5 * step, ds_cap);
      if (report.iterations >= 5) ds = step * 0.6;
      if (LeftInterval(f)) return RecoverAhead(from_value);
    }
  }

  bool PointLimitReached() {
    if (static_cast<int>(result_.points.size()) < options_.point_limit()) return false;
    Finish(ContinuationStatus::kMaxPoints,
           fmt::format("stopped after {} points (--max-points)", options_.point_limit()));
    return true;
  }

  // A grid step onto grid value `landing` when there is one, else an arclength step.
  BranchFollower::StepReport Step(BranchFollower& f, double step,
                                  const std::optional<long>& landing) const {
    if (!landing) return f.ArclengthStep(step);
    const double lambda = LandingValue(*landing);
    return f.GridStep((lambda - f.lambda()) / f.tangent_lambda(), lambda);
  }

  // The probe at grid value j; when it finds a lower extremal the sweep restarts from it there.
  std::optional<Extremal> JumpAtGridValue(long j, double& from_value) {
    std::optional<Extremal> jump = ProbeGridValue(j);
    if (jump) from_value = GridValue(j);
    return jump;
  }

  // After a step over a fold or branch point: the probe at the current value, and after a
  // branch point the next grid value's too.
  std::optional<Extremal> ProbeAfterTurningPoint(const BranchFollower& f,
                                                 const BranchFollower::StepReport& report,
                                                 double& from_value) {
    if (!report.fold && !report.branch) return std::nullopt;
    if (std::optional<Extremal> jump = ProbeForLower(f)) {
      from_value = f.lambda();
      return jump;
    }
    // At a branch point the branches meet, so the probe there cannot tell which is lower;
    // one grid value on they have separated (measured: a stroke sweep in φ(T) stayed
    // 0.1–4.8 above the cold starts from a branch point at 2.23 to the end, π).
    if (report.branch) probe_next_grid_value_ = true;
    return std::nullopt;
  }

  // Passing `to` (no fold in between): land on it exactly and finish.
  bool LandedOnEnd(BranchFollower& f, const BranchFollower::StepReport& report) {
    if ((f.lambda() - options_.to) * direction_ < 0.0 || report.fold) return false;
    const int landed = std::abs(f.lambda() - options_.to) <= 1e-12 * span_ ? report.iterations
                                                                           : f.LandOn(options_.to);
    if (landed < 0) return false;
    Record(f, landed);
    ProbeGridValue(options_.steps);  // a lower extremal at `to` only replaces the grid point
    Finish(ContinuationStatus::kCompleted, "completed");
    return true;
  }

  // Folds and branch points of the last step: located on the branch by bisection when the
  // sweep reports its points (a user's sweep), else interpolated (internal homotopies, which
  // only need to know that one was passed).
  void NoteTurningPoints(BranchFollower& f, const BranchFollower::StepReport& report) {
    const int last = static_cast<int>(result_.points.size()) - 1;
    const double before = f.previous_lambda();
    const double e0 = result_.points[last - 1].extremal.energy();
    const double e1 = result_.points[last].extremal.energy();
    if (report.fold) {
      const double w = report.fold_fraction;
      TurningPoint fold;
      fold.value = before + w * (f.lambda() - before);
      fold.energy = e0 * (1 - w) + e1 * w;
      fold.after_point = last - 1;
      if (options_.verify_every_point) Locate(f, &BranchFollower::TangentLambda, fold);
      result_.folds.push_back(fold);
    }
    if (report.branch) {
      TurningPoint branch;
      branch.value = 0.5 * (before + f.lambda());
      branch.energy = 0.5 * (e0 + e1);
      branch.after_point = last - 1;
      if (options_.verify_every_point) Locate(f, &BranchFollower::BranchTest, branch);
      result_.branch_points.push_back(branch);
    }
  }

  static void Locate(BranchFollower& f,
                     double (BranchFollower::*test)(const Eigen::VectorXd&) const,
                     TurningPoint& turn) {
    const std::optional<Eigen::VectorXd> x = f.LocateInStep(
        [test](const BranchFollower& g, const Eigen::VectorXd& t) { return (g.*test)(t); });
    if (!x) return;
    turn.value = (*x)[x->size() - 1];
    const hamiltonian::NormalHamiltonian h(core::SwimmerModel{2});
    turn.energy = 2.0 * h.Value(f.NodesOf(*x).col(0).data()) * f.ProblemAt(turn.value).horizon;
    turn.located = true;
  }

  // The sweep's verdict is the grid's: every grid value reached with a converged point means
  // the interval is covered, whatever branch ends came in between; a missing one means not.
  void CheckGridCovered() {
    if (result_.status == ContinuationStatus::kStopped) return;
    std::string missing;
    for (long j = 0; j <= options_.steps; ++j) {
      const bool covered =
          std::any_of(result_.grid.begin(), result_.grid.end(), [&](const ContinuationPoint& p) {
            return std::abs(p.value - GridValue(j)) <= 1e-9 * span_ && p.extremal.converged();
          });
      if (!covered) missing += fmt::format("{}{:.6g}", missing.empty() ? "" : ", ", GridValue(j));
    }
    if (missing.empty()) {
      result_.status = ContinuationStatus::kCompleted;
      result_.message = result_.jumps.empty() ? "completed" : "completed (with jumps)";
    } else if (result_.status == ContinuationStatus::kCompleted) {
      result_.status = ContinuationStatus::kGridIncomplete;
      result_.message = "reached the end, but no converged extremal at " + missing;
    }
  }

  // Many folds within one grid step: the branch zigzags (chattering) instead of advancing.
  bool Chattering() const {
    const std::size_t n = result_.folds.size();
    if (n < static_cast<std::size_t>(kChatterFolds)) return false;
    return std::abs(result_.folds[n - 1].value - result_.folds[n - kChatterFolds].value) < grid_;
  }

  bool LeftInterval(const BranchFollower& f) {
    const double low = std::min(options_.from, options_.to) - span_;
    const double high = std::max(options_.from, options_.to) + span_;
    if (f.lambda() >= low && f.lambda() <= high) return false;
    Finish(ContinuationStatus::kLeftInterval,
           fmt::format("the branch left the interval (parameter {:.6g})", f.lambda()));
    return true;
  }

  void Record(const BranchFollower& f, int iterations) { Record(f, f.x(), iterations, false); }

  void Record(const BranchFollower& f, const Eigen::VectorXd& x, int iterations, bool grid_only) {
    ContinuationPoint point = PointOf(f, x, options_);
    point.corrector_iterations = iterations;
    const Extremal& e = point.extremal;
    furthest_ = direction_ * (point.value - furthest_) > 0.0 ? point.value : furthest_;
    if (grid_only) {
      AddGridPoint(std::move(point));
      return;
    }
    AddGridPoint(point);
    if (options_.progress) {
      options_.progress(static_cast<int>(result_.points.size()), point.value, e.energy());
    }
    result_.points.push_back(std::move(point));
  }

  // Keeps, for each requested grid value, the lowest verified point found exactly there.
  void AddGridPoint(const ContinuationPoint& point) {
    const double position = (point.value - options_.from) / (direction_ * grid_);
    const long index = std::lround(position);
    if (index < 0 || index > options_.steps || std::abs(position - index) > 1e-9) return;
    ContinuationPoint& slot = grid_points_[index];
    if (slot.extremal.nodes.size() == 0 ||
        (point.extremal.converged() &&
         (!slot.extremal.converged() || point.extremal.energy() < slot.extremal.energy()))) {
      slot = point;
    }
  }

  double GridValue(long j) const { return options_.from + direction_ * grid_ * j; }
  // A grid step's λ: the grid value, the interval's ends exactly.
  double LandingValue(long j) const {
    return j == 0 ? options_.from : j == options_.steps ? options_.to : GridValue(j);
  }

  // The next grid value in the tangent's direction when a step of length `step` along it
  // reaches that value: the step is then shortened to land there (BranchFollower::GridStep),
  // so the branch's points are the grid's and no extra correction per grid value is needed.
  // Near a fold the tangent's λ-component shrinks, the grid value moves out of reach, and the
  // follower takes ordinary arclength steps.
  std::optional<long> GridValueWithin(const BranchFollower& f, double step) const {
    const double t = f.tangent_lambda();
    if (!options_.land_on_grid || t == 0.0) return std::nullopt;
    const double position = (f.lambda() - options_.from) / (direction_ * grid_);
    const long j = t * direction_ > 0.0 ? std::lround(std::floor(position + 1e-6)) + 1
                                        : std::lround(std::ceil(position - 1e-6)) - 1;
    if (j < 0 || j > options_.steps) return std::nullopt;
    // (The slack: at the largest step, grid/|t|, a grid value exactly one grid step away must
    // count as reached despite rounding.)
    if (std::abs(LandingValue(j) - f.lambda()) > (1.0 + 1e-9) * step * std::abs(t)) {
      return std::nullopt;
    }
    return j;
  }

  // Grid values crossed by the last arclength step get their own corrected points; returns
  // their indices in the order crossed.
  std::vector<long> LandOnCrossedGridValues(BranchFollower& f) {
    const double a = f.previous_lambda(), b = f.lambda();
    std::vector<long> crossed;
    for (long j = 0; j <= options_.steps; ++j) {
      const double g = GridValue(j);
      if (!(g > std::min(a, b) && g < std::max(a, b))) continue;
      int iterations = 0;
      if (std::optional<Eigen::VectorXd> x = f.CorrectedAt(g, iterations)) {
        Record(f, *x, iterations, true);
      }
      crossed.push_back(j);
    }
    if ((b - a) * direction_ < 0.0) std::reverse(crossed.begin(), crossed.end());
    return crossed;
  }

  // The probe at grid value j (every probe_every-th): a converged extremal lower than the
  // grid's point there (or where the branch gave none) replaces it, is recorded as a jump
  // and returned.
  std::optional<Extremal> ProbeGridValue(long j) {
    auto slot = grid_points_.find(j);
    const bool have = slot != grid_points_.end() && slot->second.extremal.converged();
    // A grid value without a converged point is always probed: the grid must be covered.
    const bool after_branch_point = std::exchange(probe_next_grid_value_, false);
    const bool scheduled =
        (options_.probe_every > 0 && j % options_.probe_every == 0) || after_branch_point;
    if (!options_.probe || (have && !scheduled)) return std::nullopt;
    ShootingProblem at = problem_;
    for (const SweptEquation& s : swept_) at.bc.SetValue(s.equation, s.coefficient * GridValue(j));
    std::optional<Extremal> found = options_.probe(at);
    const double current =
        have ? slot->second.extremal.energy() : std::numeric_limits<double>::infinity();
    if (!found || !found->converged() || !Lower(found->energy(), current)) return std::nullopt;
    result_.jumps.push_back({GridValue(j), have ? current : std::nan(""), found->energy(),
                             static_cast<int>(result_.points.size()) - 1});
    ContinuationPoint point;
    point.value = GridValue(j);
    point.extremal = *found;
    AddGridPoint(point);
    return found;
  }

  static bool Lower(double candidate, double current) {
    if (std::isinf(current)) return current > 0.0;
    return candidate < current - 1e-6 * std::abs(current) - 1e-12;
  }

  // Past a branch that ended or turned back: the lowest extremal the probe finds one grid
  // value beyond the furthest value reached, from which the sweep goes on.
  std::optional<Extremal> RecoverAhead(double& from_value) {
    if (!options_.probe || recoveries_ >= kMaxRecoveries) return std::nullopt;
    const double reached = (furthest_ - options_.from) / (direction_ * grid_);
    const int next = static_cast<int>(std::floor(reached + 1e-9)) + 1;
    if (next > options_.steps) return std::nullopt;
    const double value = GridValue(next);
    ShootingProblem at = problem_;
    for (const SweptEquation& s : swept_) at.bc.SetValue(s.equation, s.coefficient * value);
    std::optional<Extremal> found = options_.probe(at);
    if (!found || !found->converged()) return std::nullopt;
    ++recoveries_;
    result_.jumps.push_back({value,
                             result_.points.empty() ? 0.0 : result_.points.back().extremal.energy(),
                             found->energy(), static_cast<int>(result_.points.size()) - 1});
    finished_ = false;
    from_value = value;
    return found;
  }

  // A probe every probe_every points; `offset` 1 counts the start point out.
  bool ProbeDue(int offset = 0) const {
    return options_.probe && options_.probe_every > 0 &&
           (static_cast<int>(result_.points.size()) - offset) % options_.probe_every == 0;
  }

  // A lower extremal at the current value from the probe (global search), if any; the jump
  // is recorded.
  std::optional<Extremal> ProbeForLower(const BranchFollower& f) {
    if (!options_.probe) return std::nullopt;
    std::optional<Extremal> found = options_.probe(f.ProblemAt(f.lambda()));
    const double current = result_.points.back().extremal.energy();
    if (!found || !found->converged() || !Lower(found->energy(), current)) {
      return std::nullopt;
    }
    result_.jumps.push_back(
        {f.lambda(), current, found->energy(), static_cast<int>(result_.points.size()) - 1});
    return found;
  }

  bool Stopped() {
    if (!options_.flow.integrator.stop.stop_requested()) return false;
    Finish(ContinuationStatus::kStopped,
           std::string("stopped: ") + options_.flow.integrator.stop.reason());
    return true;
  }
  bool Finished() const { return finished_; }
  void Finish(ContinuationStatus status, std::string message) {
    result_.status = status;
    result_.message = std::move(message);
    finished_ = true;
  }

  const ShootingProblem& problem_;
  std::vector<SweptEquation> swept_;
  const ContinuationOptions& options_;
  double direction_, span_, grid_;
  ShootingProblem generic_;
  ContinuationResult result_;
  bool finished_ = false;
  long integrations_ = 0;
  double furthest_ = 0.0;  // the furthest value reached in the sweep's direction
  int recoveries_ = 0;
  bool probe_next_grid_value_ = false;  // a branch point was passed since the last grid value
  std::map<long, ContinuationPoint> grid_points_;
};

}  // namespace

void ContinuationOptions::Validate() const {
  if (steps < 1 || steps > kMaxContinuationSteps) {
    throw core::InputError(fmt::format("--steps must be between 1 and {}", kMaxContinuationSteps));
  }
  if (!std::isfinite(from) || !std::isfinite(to)) {
    throw core::InputError("--from and --to must be finite numbers");
  }
  if (!(to != from)) throw core::InputError("--from and --to must differ");
  if (max_points < 0 || max_points > kMaxContinuationPoints) {
    throw core::InputError(
        fmt::format("--max-points must be between 0 and {}", kMaxContinuationPoints));
  }
  if (threads < 1 || threads > core::kMaxThreads) {
    throw core::InputError(fmt::format("--threads must be between 1 and {}", core::kMaxThreads));
  }
  if (probe_every < 0) throw core::InputError("--probe-every must not be negative");
  hamiltonian::ValidateOptions(flow.integrator);
}

int ContinuationOptions::point_limit() const {
  if (max_points > 0) return max_points;
  // 20 points per grid step, and at least kMinPointLimit: a coarse grid over a branch with
  // folds needs the points of the folds whatever the grid (measured: 4 steps over a branch
  // with 3 folds hit 80 points). Computed in 64 bits, then capped.
  return static_cast<int>(
      std::min<long long>(std::max(20LL * steps, kMinPointLimit), kMaxContinuationPoints));
}

const char* StructureEventName(StructureEventKind kind) {
  switch (kind) {
    case StructureEventKind::kArcAppears:
      return "boundary arc appears";
    case StructureEventKind::kArcVanishes:
      return "boundary arc vanishes";
    case StructureEventKind::kArcsChange:
      return "arcs change";
  }
  return "unknown";
}

const char* ContinuationStatusName(ContinuationStatus status) {
  switch (status) {
    case ContinuationStatus::kCompleted:
      return "completed";
    case ContinuationStatus::kStartFailed:
      return "start failed";
    case ContinuationStatus::kCorrectorFailed:
      return "corrector failed";
    case ContinuationStatus::kLeftInterval:
      return "left the interval";
    case ContinuationStatus::kMaxPoints:
      return "point limit";
    case ContinuationStatus::kStopped:
      return "stopped";
    case ContinuationStatus::kGridIncomplete:
      return "grid incomplete";
  }
  return "unknown";
}

std::optional<ContinuationPoint> PointOnChord(const ShootingProblem& problem, int equation,
                                              const ContinuationPoint& a,
                                              const ContinuationPoint& b, double w,
                                              const ContinuationOptions& options) {
  const Extremal &from = a.extremal, &to = b.extremal;
  if (from.nodes.cols() != to.nodes.cols() || !from.structure.SameArcsAs(to.structure)) {
    return std::nullopt;
  }
  const std::vector<SweptEquation> swept{{equation, 1.0}};
  BranchFollower f(GenericProblem(problem, swept, options), from.structure, swept,
                   UnshiftedNodes(from), a.value, options);
  const std::optional<Eigen::VectorXd> x =
      f.OnChord(UnshiftedNodes(to), to.structure.junctions, b.value, w);
  if (!x) return std::nullopt;
  ContinuationOptions verified = options;
  verified.verify_every_point = true;
  return PointOf(f, *x, verified);
}

ContinuationResult Continue(const ShootingProblem& problem, int parameter_equation,
                            const Nodes& start, const ContinuationOptions& options) {
  Extremal extremal;
  extremal.structure = ArcStructure::SingleInterior(problem.segments);
  extremal.nodes = start;
  return Continue(problem, parameter_equation, extremal, options);
}

ContinuationResult Continue(const ShootingProblem& problem, int parameter_equation,
                            const Extremal& start, const ContinuationOptions& options) {
  return Continue(problem, std::vector<SweptEquation>{{parameter_equation, 1.0}}, start, options);
}

ContinuationResult Continue(const ShootingProblem& problem, const std::vector<SweptEquation>& swept,
                            const Extremal& start, const ContinuationOptions& options) {
  options.Validate();
  problem.Validate();
  if (swept.empty()) throw core::InputError("a sweep needs an equation to vary");
  for (const SweptEquation& s : swept) {
    if (s.equation < 0 || s.equation >= static_cast<int>(problem.bc.equations().size())) {
      throw core::InputError("the swept equation does not exist");
    }
  }
  if (start.nodes.cols() != start.structure.total_segments() + 1) {
    throw core::InputError("continuation start has the wrong number of nodes");
  }
  Sweep sweep(problem, swept, options);
  return sweep.Run(start);
}

}  // namespace nauplius::shooting
