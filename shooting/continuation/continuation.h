// Continuation of normal extremals in the value λ of one boundary equation (docs/methods.md
// §M7: the energy as a function of the required rotation Δφ, or of any other BC value).
//
// Pseudo-arclength (default): on the shooting system R(y, λ) = 0 (solver/shooting_system.h),
// in coordinates scaled like the residuals, the tangent t solves [∂R/∂(y,λ); t_prevᵀ] t = e and
// is normalized; the predictor steps ds along it and Gauss–Newton corrects on
// {R = 0, t·(x − x_pred) = 0}; ds adapts to the corrector's iterations and is halved on
// failure. Turning points (folds) are where the λ-component of t changes sign; branch points
// where det[J_sq; tᵀ] changes sign, J_sq being a fixed square selection of the (redundant)
// rows. A step that reaches the next grid value lands on it, λ held there in the correction
// ("grid steps", docs/methods.md §M7), so on smooth branches the path is the grid.
// Natural-parameter stepping (λ on an equal grid, secant predictor) is the option.
// Every reported point is verified (verification.h) like a `shoot` result.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "nauplius/shooting/solver/extremal.h"

namespace nauplius::shooting {

enum class ContinuationMethod { kPseudoArclength, kNatural };

// Gauss–Newton stops when every scaled residual is below this (the same map as the solve's
// polishing phase, so ~1e-13 is reachable); kCorrectorIterations bounds a correction.
inline constexpr double kCorrectorTolerance = 1e-10;
inline constexpr int kCorrectorIterations = 8;
// Bounds on the grid (docs/guarantees.md, "Limits").
inline constexpr int kMaxContinuationSteps = 100000;
inline constexpr int kMaxContinuationPoints = 1000000;
inline constexpr long long kMinPointLimit = 400;

// The BC values a sweep moves: equation j takes the value coefficient_j·λ (one equation with
// coefficient 1 for an ordinary sweep; x(T) and y(T) with the target's components to scale a
// target).
struct SweptEquation {
  int equation = 0;
  double coefficient = 1.0;
};

struct ContinuationOptions {
  ContinuationMethod method = ContinuationMethod::kPseudoArclength;
  double from = 0.0, to = 1.0;
  int steps = 20;      // grid steps (natural) or the initial step (span/steps) in λ
  int max_points = 0;  // 0: 20 × steps, at least kMinPointLimit (capped at kMaxContinuationPoints)
  int threads = 2;
  hamiltonian::FlowOptions flow = ShootingOptions{}.flow;  // flow.integrator.stop: deadline
  VerificationOptions verification;
  std::function<void(int point, double lambda, double energy)> progress;
  // Optional probe, e.g. a global search at the current value: if it returns a converged
  // extremal of lower energy, the sweep jumps to it and goes on from there (reported in
  // ContinuationResult::jumps). Called at every probe_every-th grid value from + k·(to −
  // from)/steps (0: never on a schedule) and right after each fold or branch point.
  std::function<std::optional<Extremal>(const ShootingProblem&)> probe;
  int probe_every = 0;
  // Verify every point (as `sweep` reports them); false: only the last one (internal
  // homotopies, which only need where they arrive).
  bool verify_every_point = true;
  // Arclength steps that reach the next grid value are shortened to land on it, λ held there
  // in the correction (docs/methods.md §M7, "Grid steps"); false: every step is an arclength
  // step and crossed grid values are corrected separately.
  bool land_on_grid = true;

  // Throws core::InputError for steps outside 1..kMaxContinuationSteps, equal or non-finite
  // ends, max_points or threads out of range.
  void Validate() const;
  int point_limit() const;
};

struct ContinuationPoint {
  double value = 0.0;
  Extremal extremal;               // nodes moved into the box where a symmetry allows; verified
  double tangent_parameter = 0.0;  // λ-component of the unit tangent (pseudo-arclength)
  int corrector_iterations = 0;
};

struct TurningPoint {
  // Where the tangent's λ-component (folds) or the branch-point test function changes sign:
  // located on the branch by bisection over the step (`located`), else interpolated.
  double value = 0.0, energy = 0.0;
  int after_point = 0;  // between points after_point and after_point + 1
  bool located = false;
};

struct Jump {
  double value = 0.0;                         // where the probe found a lower extremal
  double from_energy = 0.0, to_energy = 0.0;  // from_energy NaN: the branch had no point there
  int after_point = 0;                        // the point before the jump; the next is its target
};

// With the leg box: where the arc structure of consecutive grid points differs (docs/box.md,
// "Sweeps with the box").
enum class StructureEventKind {
  kArcAppears,   // a boundary arc or end face more: an interior arc came to touch a face
  kArcVanishes,  // one fewer: a boundary arc shrank to zero, or a multiplier reached zero
  kArcsChange,   // as many, on other faces
};
const char* StructureEventName(StructureEventKind kind);  // "boundary arc appears", ...

struct StructureEvent {
  double from_value = 0.0, to_value = 0.0;  // between these grid values
  StructureEventKind kind = StructureEventKind::kArcsChange;
  std::string before, after;  // ArcStructure::Describe()-like, without junction times
};

// Why a sweep ended.
enum class ContinuationStatus {
  kCompleted,        // reached `to`
  kStartFailed,      // the start does not solve the problem at `from`
  kCorrectorFailed,  // even after halving the step
  kLeftInterval,     // the branch left [from − span, to + span]
  kMaxPoints,        // the point limit
  kStopped,          // deadline or cancellation
  kGridIncomplete,   // reached `to`, but some grid values have no converged point
};
const char* ContinuationStatusName(ContinuationStatus status);  // "completed", ...

struct ContinuationResult {
  std::vector<ContinuationPoint> points;  // in the order followed
  // One point per requested grid value from + k·(to − from)/steps that was reached: the
  // lowest converged one found there (on any branch followed).
  std::vector<ContinuationPoint> grid;
  std::vector<TurningPoint> folds;
  std::vector<TurningPoint> branch_points;
  std::vector<Jump> jumps;
  std::vector<StructureEvent> structure_events;  // sweeps with the box (sweep.h)
  ContinuationStatus status = ContinuationStatus::kCompleted;
  std::string message;  // why it stopped, readable
  bool completed() const { return status == ContinuationStatus::kCompleted; }
  long integrations = 0;
  double seconds = 0.0;
};

// start: a solution of `problem` with equation `parameter_equation` at value options.from.
// Throws core::InputError for bad arguments.
ContinuationResult Continue(const ShootingProblem& problem, int parameter_equation,
                            const Extremal& start, const ContinuationOptions& options);
// The same moving several equations at once (values coefficient·λ, λ from options.from).
ContinuationResult Continue(const ShootingProblem& problem, const std::vector<SweptEquation>& swept,
                            const Extremal& start, const ContinuationOptions& options);
// Between two consecutive points a and b of one followed branch (docs/methods.md §M7,
// "Verdict events"): the branch where the hyperplane normal to the chord a → b (scaled
// coordinates, as the sweep followed it) crosses it at a + w·(b − a), 0 < w < 1, corrected like
// an arclength step and verified. Goes around folds. Empty when the corrector fails or a and b
// are not of one follower (other structures, box shifts or gauge values).
std::optional<ContinuationPoint> PointOnChord(const ShootingProblem& problem, int equation,
                                              const ContinuationPoint& a,
                                              const ContinuationPoint& b, double w,
                                              const ContinuationOptions& options);
// The same from the nodes of an unconstrained extremal.
ContinuationResult Continue(const ShootingProblem& problem, int parameter_equation,
                            const Nodes& start, const ContinuationOptions& options);

}  // namespace nauplius::shooting
