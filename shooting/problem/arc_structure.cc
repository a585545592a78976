#include "nauplius/shooting/problem/arc_structure.h"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "nauplius/core/errors.h"

namespace nauplius::shooting {

namespace {
constexpr double kPi = std::numbers::pi;
}

double Face::bound() const { return leg == 0 ? (upper ? kPi : 0.0) : (upper ? 2 * kPi : kPi); }

std::string Face::name() const {
  static const char* kNames[2][2] = {{"theta1=0", "theta1=pi"}, {"theta2=pi", "theta2=2*pi"}};
  return kNames[leg][upper ? 1 : 0];
}

std::vector<Face> BoxFaces() {
  return {Face{0, false}, Face{0, true}, Face{1, false}, Face{1, true}};
}

Face ParseFace(const std::string& name) {
  for (const Face& face : BoxFaces()) {
    if (face.name() == name) return face;
  }
  throw core::InputError("unknown face '" + name +
                         "' (faces: theta1=0, theta1=pi, theta2=pi, theta2=2*pi)");
}

ArcStructure ArcStructure::SingleInterior(int segments) {
  ArcStructure s;
  s.arcs = {Arc{ArcKind::kInterior, Face{}, segments}};
  return s;
}

int ArcStructure::total_segments() const {
  int total = 0;
  for (const Arc& arc : arcs) total += arc.segments;
  return total;
}

double ArcStructure::arc_start(int a, double horizon) const {
  (void)horizon;
  return a == 0 ? 0.0 : junctions[a - 1];
}

double ArcStructure::arc_end(int a, double horizon) const {
  return a + 1 == arc_count() ? horizon : junctions[a];
}

int ArcStructure::arc_of_segment(int k) const {
  for (int a = 0; a < arc_count(); ++a) {
    if (k < arcs[a].segments) return a;
    k -= arcs[a].segments;
  }
  return arc_count() - 1;
}

int ArcStructure::first_segment(int a) const {
  int k = 0;
  for (int b = 0; b < a; ++b) k += arcs[b].segments;
  return k;
}

std::vector<double> ArcStructure::NodeTimes(double horizon) const {
  std::vector<double> times;
  for (int a = 0; a < arc_count(); ++a) {
    const double t0 = arc_start(a, horizon), t1 = arc_end(a, horizon);
    const int m = arcs[a].segments;
    for (int j = 0; j < m; ++j) times.push_back(t0 + (t1 - t0) * j / m);
  }
  times.push_back(horizon);
  return times;
}

unsigned ArcStructure::active_legs(int a) const {
  if (arcs[a].kind == ArcKind::kInterior) return ~0u;
  return ~(1u << arcs[a].face.leg);
}

void ArcStructure::Validate(double horizon) const {
  if (arcs.empty()) throw core::InputError("an arc structure needs at least one arc");
  if (junctions.size() + 1 != arcs.size()) {
    throw core::InputError(fmt::format("{} arcs need {} junction times, got {}", arcs.size(),
                                       arcs.size() - 1, junctions.size()));
  }
  for (std::size_t a = 0; a < arcs.size(); ++a) {
    if (arcs[a].segments < 1) throw core::InputError("every arc needs at least one segment");
    if (arcs[a].kind == ArcKind::kBoundary && (arcs[a].face.leg < 0 || arcs[a].face.leg > 1)) {
      throw core::InputError("a boundary arc must rest on a face of the two-leg box");
    }
    if (a > 0 && arcs[a].kind == arcs[a - 1].kind &&
        (arcs[a].kind == ArcKind::kInterior || arcs[a].face == arcs[a - 1].face)) {
      throw core::InputError("two adjacent arcs of the same kind and face: " + Describe());
    }
  }
  double previous = 0.0;
  for (double t : junctions) {
    if (!std::isfinite(t) || !(t > previous) || !(t < horizon)) {
      throw core::InputError(fmt::format(
          "junction times must increase strictly inside (0, {:g}): {}", horizon, Describe()));
    }
    previous = t;
  }
}

std::string ArcStructure::Describe() const {
  std::string text;
  for (std::size_t a = 0; a < arcs.size(); ++a) {
    if (a > 0) text += fmt::format(" |{:.4g}| ", junctions.size() >= a ? junctions[a - 1] : 0.0);
    text += arcs[a].kind == ArcKind::kInterior ? "interior" : "boundary " + arcs[a].face.name();
  }
  return text;
}

}  // namespace nauplius::shooting
