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

bool LeavesTheBox(const Extremal& e) {
  return std::any_of(e.verification.unmet.begin(), e.verification.unmet.end(),
                     [](const Unmet& u) { return u.kind == UnmetKind::kBox; });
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

// Interior arc a split by a boundary arc on `face` over [from, to] (inside the arc).
ArcStructure WithBoundaryArc(const ArcStructure& structure, int a, Face face, double from,
                             double to, double horizon, int segments) {
  ArcStructure out = structure;
  const double start = structure.arc_start(a, horizon), end = structure.arc_end(a, horizon);
  Arc boundary;
  boundary.kind = ArcKind::kBoundary;
  boundary.face = face;
  std::vector<Arc> arcs;
  std::vector<double> junctions;
  if (from > start) {
    arcs.push_back(Arc{});
    junctions.push_back(from);
  }
  arcs.push_back(boundary);
  if (to < end) {
    junctions.push_back(to);
    arcs.push_back(Arc{});
  }
  out.arcs.erase(out.arcs.begin() + a);
  out.arcs.insert(out.arcs.begin() + a, arcs.begin(), arcs.end());
  out.junctions.insert(out.junctions.begin() + a, junctions.begin(), junctions.end());
  DistributeSegments(horizon, segments, out);
  return out;
}

// The arc a sample time lies on.
int ArcAt(const ArcStructure& structure, double t, double horizon) {
  for (int a = 0; a < structure.arc_count(); ++a) {
    if (t <= structure.arc_end(a, horizon)) return a;
  }
  return structure.arc_count() - 1;
}

// Boundary arcs where a leg on an interior arc comes within kNearFace of a face (a local
// minimum of its distance h = s(θ − b) there), over ±2 % of T about the closest approach.
void AddNearTouches(const ShootingProblem& problem, const Extremal& e, int segments,
                    std::vector<NeighbourStructure>& out) {
  const std::vector<double>& t = e.verification.times;
  const auto& z = e.verification.states;
  const double horizon = problem.horizon, half_width = 0.02 * horizon;
  for (const Face& face : BoxFaces()) {
    for (std::size_t i = 1; i + 1 < t.size(); ++i) {
      auto h = [&](std::size_t j) { return face.inward() * (z[j][3 + face.leg] - face.bound()); };
      if (!(h(i) < kNearFace && h(i) > 1e-6 && h(i) <= h(i - 1) && h(i) < h(i + 1))) continue;
      const int a = ArcAt(e.structure, t[i], horizon);
      if (e.structure.arcs[a].kind != ArcKind::kInterior) continue;
      const double start = e.structure.arc_start(a, horizon), end = e.structure.arc_end(a, horizon);
      const double from = std::max(start, t[i] - half_width), to = std::min(end, t[i] + half_width);
      if (!(to - from > 1e-3 * horizon)) continue;
      out.push_back({fmt::format("boundary arc on {} added at t = {:.4g} (h = {:.2g})", face.name(),
                                 t[i], h(i)),
                     WithBoundaryArc(e.structure, a, face, from, to, horizon, segments)});
    }
  }
}

// Boundary arcs a − 1 and a + 1 on one face around an interior arc a shorter than 5 % of T.
void AddJoins(const ShootingProblem& problem, const Extremal& e, int segments,
              std::vector<NeighbourStructure>& out) {
  const ArcStructure& s = e.structure;
  for (int a = 1; a + 1 < s.arc_count(); ++a) {
    const Arc &before = s.arcs[a - 1], &after = s.arcs[a + 1];
    if (s.arcs[a].kind != ArcKind::kInterior || before.kind != ArcKind::kBoundary ||
        after.kind != ArcKind::kBoundary || !(before.face == after.face)) {
      continue;
    }
    if (s.arc_end(a, problem.horizon) - s.arc_start(a, problem.horizon) > 0.05 * problem.horizon) {
      continue;
    }
    ArcStructure joined = s;
    joined.arcs.erase(joined.arcs.begin() + a, joined.arcs.begin() + a + 2);
    joined.junctions.erase(joined.junctions.begin() + a - 1, joined.junctions.begin() + a + 1);
    DistributeSegments(problem.horizon, segments, joined);
    out.push_back(
        {fmt::format("boundary arcs {} and {} on {} joined", a - 1, a + 1, before.face.name()),
         joined});
  }
}

// End faces: each released; added for a leg whose end value the BC leaves free and that ends
// within kNearFace of a face without resting on it.
void AddEndFaceChanges(const ShootingProblem& problem, const Extremal& e, int segments,
                       std::vector<NeighbourStructure>& out) {
  const ArcStructure& s = e.structure;
  for (std::size_t i = 0; i < s.end_faces.size(); ++i) {
    ArcStructure released = s;
    released.end_faces.erase(released.end_faces.begin() + static_cast<std::ptrdiff_t>(i));
    out.push_back({fmt::format("released {} at t = {}", s.end_faces[i].face.name(),
                               s.end_faces[i].at_end ? "T" : "0"),
                   released});
  }
  const auto& z = e.verification.states;
  for (bool at_end : {false, true}) {
    const Eigen::Matrix<double, 10, 1>& end = at_end ? z.back() : z.front();
    const Arc& arc = at_end ? s.arcs.back() : s.arcs.front();
    for (const Face& face : BoxFaces()) {
      const int c = 3 + face.leg;
      const bool fixed = at_end ? problem.bc.fixed_at_end(c) : problem.bc.fixed_at_start(c);
      const double h = face.inward() * (end[c] - face.bound());
      const bool held = std::any_of(s.end_faces.begin(), s.end_faces.end(), [&](const EndFace& f) {
        return f.at_end == at_end && f.face.leg == face.leg;
      });
      if (fixed || held || (arc.kind == ArcKind::kBoundary && arc.face.leg == face.leg) ||
          !(h > 1e-6 && h < kNearFace)) {
        continue;
      }
      ArcStructure added = s;
      added.end_faces.push_back({at_end, face});
      out.push_back({fmt::format("{} added at t = {}", face.name(), at_end ? "T" : "0"), added});
    }
  }
  (void)segments;
}

// The direct path's closest approach to a face among its nodes not resting on one (within
// kNearFace), on an interior arc of `structure`: a boundary arc over ±1 % of T there, or an
// end face at t = 0 or T. A constrained optimum that touches a face between the direct nodes,
// or ends just short of the face flag's tolerance, reads as one interior arc whose extremal
// then leaves the box. nullopt when no node comes that close.
std::optional<ArcStructure> WithArcAtClosestApproach(const ShootingProblem& problem,
                                                     const DirectSolution& direct,
                                                     const ArcStructure& structure, int segments,
                                                     std::string& what) {
  const double horizon = problem.horizon, half_width = 0.01 * horizon;
  double closest = kNearFace;
  std::optional<ArcStructure> out;
  for (const Face& face : BoxFaces()) {
    for (Eigen::Index k = 0; k < direct.q.cols(); ++k) {
      if (direct.on_face(face.leg, k) != 0) continue;
      const double h = face.inward() * (direct.q(3 + face.leg, k) - face.bound());
      if (!(h < closest)) continue;
      const double t = direct.times[k];
      const int a = ArcAt(structure, t, horizon);
      if (structure.arcs[a].kind != ArcKind::kInterior) continue;
      ArcStructure added = structure;
      const bool end_node = k == 0 || k + 1 == direct.q.cols();
      if (end_node) {
        // At an end the leg rests on the face at that instant only: an end face, when the
        // BC leaves that end value free.
        const bool at_end = k != 0;
        const int c = 3 + face.leg;
        if (at_end ? problem.bc.fixed_at_end(c) : problem.bc.fixed_at_start(c)) continue;
        added.end_faces.push_back({at_end, face});
      } else {
        const double from = std::max(structure.arc_start(a, horizon), t - half_width);
        const double to = std::min(structure.arc_end(a, horizon), t + half_width);
        if (!(to - from > 1e-3 * horizon)) continue;
        added = WithBoundaryArc(structure, a, face, from, to, horizon, segments);
      }
      try {
        added.Validate(horizon);
      } catch (const core::InputError&) {
        continue;
      }
      closest = h;
      out = std::move(added);
      what = fmt::format("{} added at t = {:.4g} (direct path within {:.2g})",
                         end_node ? face.name() + " at the end" : "boundary arc on " + face.name(),
                         t, h);
    }
  }
  return out;
}

}  // namespace

std::vector<NeighbourStructure> NeighbouringStructures(const ShootingProblem& problem,
                                                       const Extremal& extremal, int segments) {
  std::vector<NeighbourStructure> out;
  const ArcStructure& s = extremal.structure;
  for (int a = 0; a < s.arc_count(); ++a) {
    if (s.arcs[a].kind != ArcKind::kBoundary) continue;
    out.push_back({fmt::format("dropped boundary arc {} ({})", a, s.arcs[a].face.name()),
                   WithoutArc(s, a, problem.horizon, segments)});
  }
  AddJoins(problem, extremal, segments, out);
  AddNearTouches(problem, extremal, segments, out);
  AddEndFaceChanges(problem, extremal, segments, out);
  std::erase_if(out, [&](const NeighbourStructure& n) {
    try {
      n.structure.Validate(problem.horizon);
    } catch (const core::InputError&) {
      return true;
    }
    return n.structure.SameArcsAs(s) && n.structure.junctions == s.junctions;
  });
  return out;
}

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
  bool touch_tried = false;  // WithArcAtClosestApproach, once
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
      if (!next && !touch_tried && LeavesTheBox(out.extremal)) {
        touch_tried = true;
        next = WithArcAtClosestApproach(problem, direct, structure, segments, what);
      }
    }
    if (!next) return out;
    out.attempts.back().outcome += "; " + what;
    structure = *next;
  }
  return out;
}

}  // namespace nauplius::shooting
