#include "nauplius/shooting/search/sweep.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <utility>

#include "nauplius/core/errors.h"
#include "nauplius/core/thread_pool.h"

namespace nauplius::shooting {

bool SweepOutcome::all_converged() const {
  if (!started || result.points.empty()) return false;
  for (const auto& p : result.points) {
    if (!p.extremal.converged()) return false;
  }
  for (const auto& p : result.grid) {
    if (!p.extremal.converged()) return false;
  }
  return true;
}

namespace {

// How a sweep solves one point from a neighbour's extremal: the continuation's flow, threads
// and verification (with require_box for sweeps with the box).
ExtremalOptions PointOptions(const ContinuationOptions& c) {
  ExtremalOptions local;
  local.shooting.flow = c.flow;
  local.shooting.threads = c.threads;
  local.verification = c.verification;
  return local;
}

// The structure without junction times: "interior | boundary theta1=pi | interior; end faces
// theta1=0 at 0".
std::string StructureSignature(const ArcStructure& s) {
  std::string text;
  for (std::size_t a = 0; a < s.arcs.size(); ++a) {
    if (a > 0) text += " | ";
    text += s.arcs[a].kind == ArcKind::kInterior ? "interior" : "boundary " + s.arcs[a].face.name();
  }
  for (const EndFace& e : s.end_faces) {
    text += fmt::format("; {} at {}", e.face.name(), e.at_end ? "T" : "0");
  }
  return text;
}

int PinnedCount(const ArcStructure& s) {
  int count = static_cast<int>(s.end_faces.size());
  for (const Arc& arc : s.arcs) count += arc.kind == ArcKind::kBoundary;
  return count;
}

// Points a gap-filling follow may take between two grid values (measured on the rotation with
// the box: Δφ from 2.11 to 2.10 in 7 points, from 2.12 to 2.10 in 26, as the step shrinks
// towards the branch's vertical tangent near 2π/3).
constexpr int kGapFillPoints = 200;

// The constrained sweep (docs/box.md, "Sweeps with the box"): natural steps over the grid, each
// point solved from the previous one with its arc structure, the global search (with its box
// stage) at every probe_every-th value and wherever the warm start fails; the lower converged
// extremal is kept, and a change of structure between grid points is an event.
class BoxSweep {
 public:
  BoxSweep(const ShootingProblem& problem, const SweepRequest& request,
           const ContinuationOptions& c,
           std::function<std::optional<Extremal>(const ShootingProblem&)> global)
      : problem_(problem),
        request_(request),
        c_(c),
        global_(std::move(global)),
        local_(PointOptions(c)) {}

  ContinuationResult Run(const Extremal& start) {
    const auto started = std::chrono::steady_clock::now();
    ContinuationResult result;
    std::optional<Extremal> previous = start;
    for (int k = 0; k <= c_.steps; ++k) {
      if (c_.flow.integrator.stop.stop_requested()) {
        result.status = ContinuationStatus::kStopped;
        result.message = std::string("stopped: ") + c_.flow.integrator.stop.reason();
        break;
      }
      const double value = c_.from + (c_.to - c_.from) * k / c_.steps;
      ContinuationPoint point;
      point.value = value;
      point.extremal = k == 0 ? start : SolveAt(value, previous, k);
      if (c_.progress) c_.progress(k, value, point.extremal.energy());
      if (point.extremal.converged()) previous = point.extremal;
      result.points.push_back(point);
      result.grid.push_back(std::move(point));
    }
    FillGaps(result);
    NoteEvents(result);
    Finish(result);
    result.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return result;
  }

 private:
  Extremal SolveAt(double value, const std::optional<Extremal>& previous, int k) {
    ShootingProblem at = problem_;
    at.bc.SetValue(request_.equation, value);
    std::optional<Extremal> best, warm;
    if (previous) {
      warm = SolveExtremal(at, previous->structure, previous->nodes, local_);
      if (warm->converged()) best = std::move(warm);
    }
    const bool due = c_.probe_every > 0 && k % c_.probe_every == 0;
    if (global_ && (due || !best)) {
      std::optional<Extremal> found = global_(at);
      if (found && found->converged() &&
          (!best || found->energy() < best->energy() * (1.0 - 1e-9))) {
        best = std::move(found);
      }
    }
    if (best) return std::move(*best);
    if (warm) return std::move(*warm);  // the failed attempt from the previous point, reported
    Extremal failed;
    failed.verification.message = "no converged extremal at this value";
    return failed;
  }

  // A structure event between consecutive converged grid points of different structures.
  static void NoteEvents(ContinuationResult& result) {
    const ContinuationPoint* previous = nullptr;
    for (const ContinuationPoint& p : result.grid) {
      if (!p.extremal.converged()) continue;
      if (previous) NoteEvent(result, previous->value, p.value, previous->extremal, p.extremal);
      previous = &p;
    }
  }

  static void NoteEvent(ContinuationResult& result, double from_value, double value,
                        const Extremal& before, const Extremal& after) {
    const std::string a = StructureSignature(before.structure),
                      b = StructureSignature(after.structure);
    if (a == b) return;
    const int pa = PinnedCount(before.structure), pb = PinnedCount(after.structure);
    const StructureEventKind kind = pb > pa   ? StructureEventKind::kArcAppears
                                    : pb < pa ? StructureEventKind::kArcVanishes
                                              : StructureEventKind::kArcsChange;
    result.structure_events.push_back({from_value, value, kind, a, b});
  }

  // Grid values without a converged extremal, reached along the branch of a converged
  // neighbour's arc structure by pseudo-arclength (the nearer neighbour first). Natural steps
  // and the search fail where the branch turns nearly vertical in λ (the shooting Jacobian
  // nearly singular at fixed λ); the augmented system of the arclength step is regular there
  // (measured: rotation with the box, Δφ = 2.10, 0.0056 past the fold-like end of the loop
  // branch at 2π/3 — the shooting stalls at residual 6e-9 from any start, the branch from
  // Δφ = 2.11 reaches it converged at 4.8272626525, the direct chain's Richardson limit
  // 4.82726).
  void FillGaps(ContinuationResult& result) {
    const int n = static_cast<int>(result.grid.size());
    for (int k = 0; k < n; ++k) {
      if (result.grid[k].extremal.converged() || c_.flow.integrator.stop.stop_requested()) continue;
      for (int j : NeighboursByDistance(result.grid, k)) {
        std::optional<Extremal> reached = AlongBranch(result.grid[j], result.grid[k].value);
        if (!reached) continue;
        result.grid[k].extremal = *reached;
        result.points[k].extremal = std::move(*reached);
        ++filled_;
        break;
      }
    }
  }

  // The converged grid points nearest to k on either side, nearer first.
  static std::vector<int> NeighboursByDistance(const std::vector<ContinuationPoint>& grid, int k) {
    std::vector<int> found;
    for (int step : {-1, 1}) {
      for (int j = k + step; j >= 0 && j < static_cast<int>(grid.size()); j += step) {
        if (grid[j].extremal.converged()) {
          found.push_back(j);
          break;
        }
      }
    }
    std::sort(found.begin(), found.end(),
              [k](int a, int b) { return std::abs(a - k) < std::abs(b - k); });
    return found;
  }

  std::optional<Extremal> AlongBranch(const ContinuationPoint& from, double value) const {
    ShootingProblem at = problem_;
    at.bc.SetValue(request_.equation, from.value);
    ContinuationOptions follow = c_;
    follow.method = ContinuationMethod::kPseudoArclength;
    follow.from = from.value;
    follow.to = value;
    follow.steps = 1;
    follow.max_points = kGapFillPoints;
    follow.probe = nullptr;
    follow.probe_every = 0;
    follow.progress = nullptr;
    follow.verify_every_point = true;  // the grid end is reported only when verified
    follow.verification.require_box = true;
    const ContinuationResult r = Continue(at, request_.equation, from.extremal, follow);
    if (r.grid.size() != 2 || !r.grid.back().extremal.converged()) return std::nullopt;
    return r.grid.back().extremal;
  }

  void Finish(ContinuationResult& result) const {
    if (result.status == ContinuationStatus::kStopped) return;
    const bool all = std::all_of(result.grid.begin(), result.grid.end(),
                                 [](const ContinuationPoint& p) { return p.extremal.converged(); });
    result.status = all ? ContinuationStatus::kCompleted : ContinuationStatus::kGridIncomplete;
    result.message = all ? "completed (constrained sweep)"
                         : "grid incomplete: some values have no converged extremal inside the box";
    if (filled_ > 0) {
      result.message += fmt::format(
          "; {} grid value{} reached along a neighbouring point's branch (pseudo-arclength on "
          "its arc structure)",
          filled_, filled_ == 1 ? "" : "s");
    }
  }

  const ShootingProblem& problem_;
  const SweepRequest& request_;
  const ContinuationOptions& c_;
  std::function<std::optional<Extremal>(const ShootingProblem&)> global_;
  ExtremalOptions local_;
  int filled_ = 0;  // grid values reached by FillGaps
};

// Narrows a verdict change between two consecutive points of the branch path (docs/methods.md
// §M7, "Verdict events") by bisection, each probe solved and analyzed. Along one followed
// branch the probes are points on the chord's normal hyperplanes (PointOnChord), which go
// around folds — where a verdict generically changes, the second variation being singular
// exactly where the shooting Jacobian is. Between points of different structures (the box),
// the probes are the problem at the midpoint value, solved from the bracket's `before` end.
// The energies at the final ends must join — otherwise the change is where the sweep moved
// to another branch, and the event says so.
class VerdictLocator {
 public:
  VerdictLocator(const ShootingProblem& problem, int equation, const ContinuationOptions& c,
                 const SecondOrderOptions& options)
      : problem_(problem), equation_(equation), c_(c), options_(options) {}

  void Locate(VerdictEvent& event, const ContinuationPoint& a, const ContinuationPoint& b) const {
    if (!AlongChord(event, a, b)) AlongValue(event, a, b);
  }

 private:
  struct Bracket {
    double at;  // chord fraction or value
    ContinuationPoint point;
  };

  // False when a and b are not of one followed branch (then nothing is set).
  bool AlongChord(VerdictEvent& event, const ContinuationPoint& a,
                  const ContinuationPoint& b) const {
    Bracket lo{0.0, a}, hi{1.0, b};
    bool first = true;
    while (hi.at - lo.at > kVerdictEventWidth && !Stopped(event)) {
      const double w = 0.5 * (lo.at + hi.at);
      std::optional<ContinuationPoint> probe = PointOnChord(problem_, equation_, a, b, w, c_);
      if (!probe || !probe->extremal.converged()) {
        if (first) return false;
        event.note = fmt::format("no converged point on the branch at chord fraction {:.6g}", w);
        break;
      }
      first = false;
      const bool same = Verdict(probe->value, probe->extremal) == event.before;
      (same ? lo : hi) = Bracket{w, std::move(*probe)};
    }
    Finish(event, lo.point, hi.point, a, b);
    return true;
  }

  void AlongValue(VerdictEvent& event, const ContinuationPoint& a,
                  const ContinuationPoint& b) const {
    Bracket lo{a.value, a}, hi{b.value, b};
    const double width = kVerdictEventWidth * std::abs(b.value - a.value);
    while (std::abs(hi.at - lo.at) > width && !Stopped(event)) {
      const double mid = 0.5 * (lo.at + hi.at);
      std::optional<ContinuationPoint> probe = SolveAt(mid, lo.point.extremal, hi.point.extremal);
      if (!probe) {
        event.note = fmt::format("no converged extremal at {:.17g}", mid);
        break;
      }
      const bool same = Verdict(mid, probe->extremal) == event.before;
      (same ? lo : hi) = Bracket{mid, std::move(*probe)};
    }
    Finish(event, lo.point, hi.point, a, b);
  }

  bool Stopped(VerdictEvent& event) const {
    if (!options_.stop.stop_requested()) return false;
    event.note = std::string("stopped: ") + options_.stop.reason();
    return true;
  }

  static void Finish(VerdictEvent& event, const ContinuationPoint& lo, const ContinuationPoint& hi,
                     const ContinuationPoint& a, const ContinuationPoint& b) {
    event.lo = lo.value;
    event.hi = hi.value;
    event.value = 0.5 * (lo.value + hi.value);
    event.energy = lo.extremal.energy();
    if (!event.note.empty()) return;
    // An energy gap between the ends, on a bracket ~1e-6 of the step, is not one branch.
    const double step_change = std::abs(b.extremal.energy() - a.extremal.energy());
    const double gap = std::abs(hi.extremal.energy() - lo.extremal.energy());
    if (gap > 1e-3 * step_change + 1e-8 * std::max(1.0, std::abs(lo.extremal.energy()))) {
      event.note = fmt::format(
          "the verdict changes where the sweep moved to another branch (energy {:.10g} -> "
          "{:.10g})",
          lo.extremal.energy(), hi.extremal.energy());
      return;
    }
    event.located = true;
  }

  ShootingProblem At(double value) const {
    ShootingProblem at = problem_;
    at.bc.SetValue(equation_, value);
    return at;
  }

  std::optional<ContinuationPoint> SolveAt(double value, const Extremal& first,
                                           const Extremal& second) const {
    const ShootingProblem at = At(value);
    for (const Extremal* from : {&first, &second}) {
      ContinuationPoint point;
      point.value = value;
      point.extremal = SolveExtremal(at, from->structure, from->nodes, PointOptions(c_));
      if (point.extremal.converged()) return point;
    }
    return std::nullopt;
  }

  SecondOrderVerdict Verdict(double value, const Extremal& extremal) const {
    return AnalyzeSecondOrder(At(value), extremal, options_).verdict;
  }

  const ShootingProblem& problem_;
  int equation_;
  const ContinuationOptions& c_;
  SecondOrderOptions options_;
};

// Verdicts of `points` (each on the problem at its value), on the sweep's threads (validated
// with the continuation options, also when no search runs), each in its own slot (measured: a
// 100-point sweep's verdicts 2.5 s on one thread).
std::vector<SecondOrder> Verdicts(const ShootingProblem& problem, int equation,
                                  const std::vector<ContinuationPoint>& points, int threads,
                                  const SecondOrderOptions& options) {
  std::vector<SecondOrder> verdicts(points.size());
  core::ParallelFor(static_cast<int>(points.size()), threads, [&](int i) {
    ShootingProblem at = problem;
    at.bc.SetValue(equation, points[i].value);
    verdicts[i] = AnalyzeSecondOrder(at, points[i].extremal, options);
  });
  return verdicts;
}

bool TurnsBetween(const std::vector<TurningPoint>& turns, std::size_t point) {
  return std::any_of(turns.begin(), turns.end(), [&](const TurningPoint& t) {
    return t.after_point == static_cast<int>(point);
  });
}

// The verdict at every grid point and every point of the branch path, and where it changes
// along the path (docs/methods.md §M7, "Verdict events").
void AddSecondOrder(const ShootingProblem& problem, const SweepRequest& request,
                    const ContinuationOptions& c, SweepOutcome& outcome) {
  SecondOrderOptions options;
  options.stop = c.flow.integrator.stop;
  const ContinuationResult& r = outcome.result;
  outcome.grid_second_order = Verdicts(problem, request.equation, r.grid, c.threads, options);
  // With the box the path is the grid (natural steps).
  outcome.point_second_order =
      request.box ? outcome.grid_second_order
                  : Verdicts(problem, request.equation, r.points, c.threads, options);
  const auto& verdicts = outcome.point_second_order;
  const VerdictLocator locator(problem, request.equation, c, options);
  for (std::size_t i = 1; i < verdicts.size() && i < r.points.size(); ++i) {
    if (verdicts[i].verdict == verdicts[i - 1].verdict) continue;
    VerdictEvent event;
    event.from_value = r.points[i - 1].value;
    event.to_value = r.points[i].value;
    event.before = verdicts[i - 1].verdict;
    event.after = verdicts[i].verdict;
    event.at_fold = TurnsBetween(r.folds, i - 1);
    event.at_branch_point = TurnsBetween(r.branch_points, i - 1);
    if (r.points[i - 1].extremal.converged() && r.points[i].extremal.converged()) {
      locator.Locate(event, r.points[i - 1], r.points[i]);
    } else {
      event.note = "a point around it has no converged extremal";
    }
    outcome.verdict_events.push_back(std::move(event));
  }
}

}  // namespace

SweepOutcome RunSweep(const ShootingProblem& problem, const SweepRequest& request) {
  request.continuation.Validate();
  ShootingProblem at_start = problem;
  at_start.bc.SetValue(request.equation, request.continuation.from);
  ContinuationOptions c = request.continuation;
  c.verification.require_box = request.box;
  GlobalSearchOptions search = request.search;
  search.extremal.verification = c.verification;
  search.extremal.set_stop(c.flow.integrator.stop);
  auto global = [search](const ShootingProblem& at) -> std::optional<Extremal> {
    GlobalSearchResult found = FindExtremals(at, search);
    if (found.extremals.empty()) return std::nullopt;
    return found.extremals.front();
  };
  if (c.probe_every > 0) c.probe = global;

  SweepOutcome outcome;
  if (request.start) {
    const ExtremalOptions local = PointOptions(c);
    outcome.start = request.start_structure
                        ? SolveExtremal(at_start, *request.start_structure, *request.start, local)
                        : SolveExtremal(at_start, *request.start, local);
  } else if (std::optional<Extremal> found = global(at_start)) {
    outcome.start = std::move(*found);
  }
  if (!outcome.start.converged()) {
    outcome.reason = fmt::format("no converged start extremal at {} = {:g}",
                                 problem.bc.equations()[request.equation].lhs(), c.from);
    return outcome;
  }
  outcome.started = true;
  if (request.box) {
    outcome.result = BoxSweep(problem, request, c, global).Run(outcome.start);
  } else {
    outcome.result = Continue(at_start, request.equation, outcome.start, c);
  }
  if (request.second_order) AddSecondOrder(problem, request, c, outcome);
  return outcome;
}

}  // namespace nauplius::shooting
