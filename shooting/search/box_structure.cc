#include "nauplius/shooting/search/box_structure.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "nauplius/core/errors.h"

namespace nauplius::shooting {

namespace {

// A run of direct intervals on which one leg rests on one face (or none: an interior run).
struct Run {
  std::optional<Face> face;
  int first = 0, last = 0;  // intervals first..last−1
};

std::optional<Face> FaceAtNode(const DirectSolution& direct, int leg, int k) {
  if (!direct.on_face(leg, k)) return std::nullopt;
  const Face lower{leg, false}, upper{leg, true};
  const double theta = direct.q(3 + leg, k);
  return std::abs(theta - lower.bound()) < std::abs(theta - upper.bound()) ? lower : upper;
}

// The face leg `leg` rests on over interval k (both its nodes on it), if any; when both legs
// would rest (no normal extremal stops both), the one with the larger bound multipliers.
std::optional<Face> RestingFace(const DirectSolution& direct, int k) {
  std::optional<Face> resting;
  double strongest = -1.0;
  for (int leg = 0; leg < 2; ++leg) {
    const auto a = FaceAtNode(direct, leg, k), b = FaceAtNode(direct, leg, k + 1);
    if (!a || !b || !(*a == *b)) continue;
    const double strength =
        std::abs(direct.bound_multipliers(leg, k)) + std::abs(direct.bound_multipliers(leg, k + 1));
    if (strength > strongest) {
      strongest = strength;
      resting = a;
    }
  }
  return resting;
}

std::vector<Run> RunsOf(const DirectSolution& direct) {
  const int n = static_cast<int>(direct.u.cols());
  std::vector<Run> runs;
  for (int k = 0; k < n; ++k) {
    const std::optional<Face> face = RestingFace(direct, k);
    if (!runs.empty() && runs.back().face == face) {
      runs.back().last = k + 1;
    } else {
      runs.push_back({face, k, k + 1});
    }
  }
  return runs;
}

// Legs on a face at an end node that no boundary arc holds there.
void AddEndFaces(const DirectSolution& direct, ArcStructure& structure) {
  const int n = static_cast<int>(direct.u.cols());
  for (int end = 0; end < 2; ++end) {
    const Arc& arc = end ? structure.arcs.back() : structure.arcs.front();
    for (int leg = 0; leg < 2; ++leg) {
      const std::optional<Face> face = FaceAtNode(direct, leg, end ? n : 0);
      if (!face || (arc.kind == ArcKind::kBoundary && arc.face.leg == leg)) continue;
      structure.end_faces.push_back({end == 1, *face});
    }
  }
}

// About `segments` segments over the arcs by length, at least one each.
void DistributeSegments(double horizon, int segments, ArcStructure& structure) {
  for (int a = 0; a < structure.arc_count(); ++a) {
    const double length = structure.arc_end(a, horizon) - structure.arc_start(a, horizon);
    structure.arcs[a].segments =
        std::max(1, static_cast<int>(std::lround(segments * length / horizon)));
  }
}

// The structure without arc a: its neighbours meet (two interior neighbours become one).
ArcStructure WithoutArc(const ArcStructure& structure, int a, double horizon, int segments) {
  ArcStructure out = structure;
  if (structure.arc_count() == 1) return out;
  out.arcs.erase(out.arcs.begin() + a);
  if (a == 0) {
    out.junctions.erase(out.junctions.begin());
  } else if (a + 1 == structure.arc_count()) {
    out.junctions.pop_back();
  } else {
    const double middle = 0.5 * (structure.junctions[a - 1] + structure.junctions[a]);
    out.junctions.erase(out.junctions.begin() + a - 1, out.junctions.begin() + a + 1);
    out.junctions.insert(out.junctions.begin() + a - 1, middle);
    // Neighbours that now meet as one arc (both interior, or resting on the same face) merge.
    const Arc &before = out.arcs[a - 1], &after = out.arcs[a];
    if (before.kind == after.kind &&
        (before.kind == ArcKind::kInterior || before.face == after.face)) {
      out.arcs.erase(out.arcs.begin() + a);
      out.junctions.erase(out.junctions.begin() + a - 1);
    }
  }
  DistributeSegments(horizon, segments, out);
  return out;
}

// A repair of a failed attempt (docs/box.md, eq. B9), or nothing left to try: boundary arcs the
// solve shrank to zero are removed; else end faces and boundary arcs whose multiplier came out
// with the wrong sign are released; else the shortest boundary arc is dropped.
// The boundary arcs the failed solve shrank to zero or below (its last iterate's junction
// times out of order), removed all at once, highest index first.
std::optional<ArcStructure> WithoutCollapsedArcs(const ArcStructure& structure,
                                                 const Extremal& failed, double horizon,
                                                 int segments, std::string& what) {
  const ArcStructure& iterate = failed.structure;
  if (iterate.arc_count() != structure.arc_count()) return std::nullopt;
  std::vector<int> collapsed;
  for (int a = 0; a < iterate.arc_count(); ++a) {
    const double length = iterate.arc_end(a, horizon) - iterate.arc_start(a, horizon);
    if (structure.arcs[a].kind == ArcKind::kBoundary && !(length > 0.0)) collapsed.push_back(a);
  }
  if (collapsed.empty()) return std::nullopt;
  ArcStructure out = structure;
  for (auto a = collapsed.rbegin(); a != collapsed.rend(); ++a)
    out = WithoutArc(out, *a, horizon, segments);
  what = fmt::format("removed {} boundary arc(s) that shrank to zero", collapsed.size());
  return out;
}

std::optional<ArcStructure> Repaired(const ArcStructure& structure, const Extremal& failed,
                                     double horizon, int segments, std::string& what) {
  if (auto out = WithoutCollapsedArcs(structure, failed, horizon, segments, what)) return out;
  for (const EndpointMultiplier& m : failed.verification.endpoint_multipliers) {
    if (m.value >= 0.0) continue;
    ArcStructure out = structure;
    std::erase_if(out.end_faces,
                  [&](const EndFace& e) { return e.at_end == m.at_end && e.face == m.face; });
    if (out.end_faces.size() == structure.end_faces.size()) continue;
    what = fmt::format("released {} at t = {}", m.face.name(), m.at_end ? "T" : "0");
    return out;
  }
  int shortest = -1;
  double length = horizon;
  for (int a = 0; a < structure.arc_count(); ++a) {
    if (structure.arcs[a].kind != ArcKind::kBoundary) continue;
    double eta_min = 0.0;
    for (const ArcMultiplier& m : failed.verification.arc_multipliers) {
      if (m.arc == a) eta_min = m.eta_min;
    }
    const double l = structure.arc_end(a, horizon) - structure.arc_start(a, horizon);
    // A wrong-signed multiplier counts as shortest: that arc is the first to go.
    const double key = eta_min < 0.0 ? -1.0 : l;
    if (key < length) {
      length = key;
      shortest = a;
    }
  }
  if (shortest < 0) return std::nullopt;
  what =
      fmt::format("dropped boundary arc {} ({})", shortest, structure.arcs[shortest].face.name());
  return WithoutArc(structure, shortest, horizon, segments);
}

// Solved to its target, or stalled close to it, and failing only tolerances that shorter
// segments fix (with a stall, also a box violation of the stall's size).
bool WorthRefining(const Extremal& e) {
  if (e.converged() || e.verification.unmet.empty()) return false;
  const bool stalled_close = !e.solve.solved() && e.solve.final_residual <= 1e-5;
  if (!e.solve.solved() && !stalled_close) return false;
  return std::all_of(e.verification.unmet.begin(), e.verification.unmet.end(), [&](const Unmet& u) {
    return u.kind == UnmetKind::kResidual || u.kind == UnmetKind::kHamiltonianDrift ||
           u.kind == UnmetKind::kEnergy ||
           (stalled_close && u.kind == UnmetKind::kBox && e.verification.box_violation <= 1e-5);
  });
}

}  // namespace

ArcStructure ArcStructureFromDirect(const ShootingProblem& problem, const DirectSolution& direct,
                                    int segments) {
  const int n = static_cast<int>(direct.u.cols());
  if (n < 1 || direct.on_face.cols() != n + 1) {
    throw core::InputError("a direct solution with the box's face flags is needed");
  }
  const double h = problem.horizon / n;
  ArcStructure structure;
  structure.arcs.clear();
  for (const Run& run : RunsOf(direct)) {
    if (!structure.arcs.empty()) structure.junctions.push_back(run.first * h);
    Arc arc;
    if (run.face) {
      arc.kind = ArcKind::kBoundary;
      arc.face = *run.face;
    }
    structure.arcs.push_back(arc);
  }
  DistributeSegments(problem.horizon, segments, structure);
  AddEndFaces(direct, structure);
  structure.Validate(problem.horizon);
  return structure;
}

BoxExtremal SolveBoxExtremal(const ShootingProblem& problem, const DirectSolution& direct,
                             int segments, const ExtremalOptions& options, int max_repairs) {
  BoxExtremal out;
  ArcStructure structure = ArcStructureFromDirect(problem, direct, segments);
  int repairs = 0;
  for (int attempt = 0; attempt <= 2 * kMaxBoxRepairs; ++attempt) {
    double fit = 0.0;
    const Nodes guess = EstimateShootingNodes(problem, structure, direct, &fit);
    const std::string description = structure.Describe();
    if (!guess.allFinite()) {
      out.attempts.push_back({description, "costate fit not finite"});
    } else {
      out.extremal = SolveExtremal(problem, structure, guess, options);
      const auto unmet = out.extremal.verification.unmet_messages();
      out.attempts.push_back({description, out.extremal.converged() ? "converged"
                                           : unmet.empty()
                                               ? out.extremal.solve.message
                                               : fmt::format("{}", fmt::join(unmet, " / "))});
      if (out.extremal.converged()) return out;
    }
    if (options.shooting.flow.integrator.stop.stop_requested()) return out;
    std::string what;
    std::optional<ArcStructure> next;
    if (WorthRefining(out.extremal) && 2 * segments <= options.max_segments) {
      // The solve met its target but the tighter verification did not (the segments are too
      // long for the flow's amplification): the same structure with twice the segments, as
      // SolveExtremal does for one arc (docs/methods.md §M5).
      segments *= 2;
      next = structure;
      DistributeSegments(problem.horizon, segments, *next);
      what = fmt::format("refined to {} segments", next->total_segments());
    } else if (repairs++ < std::min(max_repairs, kMaxBoxRepairs)) {
      next = Repaired(structure, out.extremal, problem.horizon, segments, what);
    }
    if (!next) return out;
    out.attempts.back().outcome += "; " + what;
    structure = *next;
  }
  return out;
}

}  // namespace nauplius::shooting
