#include "nauplius/shooting/search/sweep.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <functional>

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

// The constrained sweep (docs/box.md, "Sweeps with the box"): natural steps over the grid, each
// point solved from the previous one with its arc structure, the global search (with its box
// stage) at every probe_every-th value and wherever the warm start fails; the lower converged
// extremal is kept, and a change of structure between grid points is an event.
class BoxSweep {
 public:
  BoxSweep(const ShootingProblem& problem, const SweepRequest& request,
           const ContinuationOptions& c,
           std::function<std::optional<Extremal>(const ShootingProblem&)> global)
      : problem_(problem), request_(request), c_(c), global_(std::move(global)) {
    local_.shooting.flow = c.flow;
    local_.shooting.threads = c.threads;
    local_.verification = c.verification;
  }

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
      if (point.extremal.converged()) {
        if (previous && previous->converged()) NoteEvent(result, value, *previous, point.extremal);
        previous = point.extremal;
        previous_value_ = value;
      }
      result.points.push_back(point);
      result.grid.push_back(std::move(point));
    }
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

  void NoteEvent(ContinuationResult& result, double value, const Extremal& before,
                 const Extremal& after) {
    const std::string a = StructureSignature(before.structure),
                      b = StructureSignature(after.structure);
    if (a == b) return;
    const int pa = PinnedCount(before.structure), pb = PinnedCount(after.structure);
    const StructureEventKind kind = pb > pa   ? StructureEventKind::kArcAppears
                                    : pb < pa ? StructureEventKind::kArcVanishes
                                              : StructureEventKind::kArcsChange;
    result.structure_events.push_back({previous_value_, value, kind, a, b});
  }

  static void Finish(ContinuationResult& result) {
    if (result.status == ContinuationStatus::kStopped) return;
    const bool all = std::all_of(result.grid.begin(), result.grid.end(),
                                 [](const ContinuationPoint& p) { return p.extremal.converged(); });
    result.status = all ? ContinuationStatus::kCompleted : ContinuationStatus::kGridIncomplete;
    result.message = all ? "completed (constrained sweep)"
                         : "grid incomplete: some values have no converged extremal inside the box";
  }

  const ShootingProblem& problem_;
  const SweepRequest& request_;
  const ContinuationOptions& c_;
  std::function<std::optional<Extremal>(const ShootingProblem&)> global_;
  ExtremalOptions local_;
  double previous_value_ = 0.0;
};

}  // namespace

namespace {

// The verdict at every grid point, on the problem at that point's value, and where it changes.
void AddSecondOrder(const ShootingProblem& problem, const SweepRequest& request,
                    SweepOutcome& outcome) {
  SecondOrderOptions options;
  options.stop = request.continuation.flow.integrator.stop;
  // Independent per point: on the sweep's threads (validated with the continuation options,
  // also when no search runs), each verdict in its own slot (measured: a 100-point sweep's
  // verdicts 2.5 s on one thread).
  const std::vector<ContinuationPoint>& grid = outcome.result.grid;
  outcome.grid_second_order.assign(grid.size(), SecondOrder{});
  core::ParallelFor(static_cast<int>(grid.size()), request.continuation.threads, [&](int i) {
    ShootingProblem at = problem;
    at.bc.SetValue(request.equation, grid[i].value);
    outcome.grid_second_order[i] = AnalyzeSecondOrder(at, grid[i].extremal, options);
  });
  const auto& verdicts = outcome.grid_second_order;
  for (std::size_t i = 1; i < verdicts.size(); ++i) {
    if (verdicts[i].verdict == verdicts[i - 1].verdict) continue;
    outcome.verdict_events.push_back({outcome.result.grid[i - 1].value,
                                      outcome.result.grid[i].value, verdicts[i - 1].verdict,
                                      verdicts[i].verdict});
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
    ExtremalOptions local;
    local.shooting.flow = c.flow;
    local.shooting.threads = c.threads;
    local.verification = c.verification;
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
  if (request.second_order) AddSecondOrder(problem, request, outcome);
  return outcome;
}

}  // namespace nauplius::shooting
