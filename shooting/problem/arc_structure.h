// The arc structure of an extremal with the leg box as a state constraint (docs/box.md): a
// sequence of interior arcs (both legs free, the normal flow of H) and boundary arcs (one leg
// resting on a face θ_i = bound, the flow of H without that leg), the junction times between
// them, and the legs whose free end value sits on a face without a boundary arc there
// ("end faces", with an endpoint multiplier instead of a transversality condition).
//
// An extremal without the box, or inside it, is one interior arc. Each arc is cut into equal
// shooting segments; node k sits at the start of segment k, node K at T.
#pragma once

#include <string>
#include <vector>

namespace nauplius::shooting {

// A face of the leg box 0 ≤ θ1 ≤ π ≤ θ2 ≤ 2π: θ_leg = bound. `upper`: the bound is an upper
// one (θ_leg ≤ bound inside), so the inward direction is −θ_leg.
struct Face {
  int leg = 0;
  bool upper = false;
  double bound() const;                                 // 0, π (leg 0); π, 2π (leg 1)
  double inward() const { return upper ? -1.0 : 1.0; }  // s: h = s·(θ_leg − bound) ≥ 0
  std::string name() const;                             // "theta1=0", "theta2=2*pi", ...
  bool operator==(const Face&) const = default;
};
// The four faces, in the order theta1=0, theta1=pi, theta2=pi, theta2=2*pi.
std::vector<Face> BoxFaces();
// Parses a name from Face::name(); throws core::InputError for anything else.
Face ParseFace(const std::string& name);

enum class ArcKind { kInterior, kBoundary };

struct Arc {
  ArcKind kind = ArcKind::kInterior;
  Face face;         // boundary arcs: the face the leg rests on
  int segments = 1;  // shooting segments on this arc (≥ 1)
  bool operator==(const Arc&) const = default;
};

// A leg whose value at one end (t = 0 or T) lies on a face while the adjacent arc is not a
// boundary arc of that face: its transversality condition becomes θ_leg(end) = bound with a
// sign condition on p_θ(end) (docs/box.md, eq. B7).
struct EndFace {
  bool at_end = false;  // false: t = 0, true: t = T
  Face face;
  bool operator==(const EndFace&) const = default;
};

struct ArcStructure {
  std::vector<Arc> arcs = {Arc{}};
  std::vector<double> junctions;  // τ_1 < … < τ_{A−1}, strictly inside (0, T)
  std::vector<EndFace> end_faces;

  // One interior arc of `segments` segments.
  static ArcStructure SingleInterior(int segments);

  int arc_count() const { return static_cast<int>(arcs.size()); }
  int total_segments() const;
  bool unconstrained() const {
    return arcs.size() == 1 && arcs[0].kind == ArcKind::kInterior && end_faces.empty();
  }
  // Start and end time of arc a (τ_0 = 0, τ_A = horizon).
  double arc_start(int a, double horizon) const;
  double arc_end(int a, double horizon) const;
  // The arc of segment k, and k's position inside it.
  int arc_of_segment(int k) const;
  int first_segment(int a) const;
  // Node times t_0 … t_K.
  std::vector<double> NodeTimes(double horizon) const;

  // A leg is pinned to a face at t = 0 or T (an end face, or a boundary arc at an end): time
  // shifts then stop being a symmetry.
  bool pins_ends() const {
    return !end_faces.empty() || arcs.front().kind == ArcKind::kBoundary ||
           arcs.back().kind == ArcKind::kBoundary;
  }

  // Bit i set when leg i takes part in arc a's Hamiltonian.
  unsigned active_legs(int a) const;

  // Throws core::InputError when arcs are empty, an arc has < 1 segment, junction times are not
  // strictly increasing inside (0, horizon), two adjacent arcs rest on the same face, or a
  // boundary arc is not on one of the four faces.
  void Validate(double horizon) const;

  // "interior | boundary theta1=pi | interior" (for messages).
  std::string Describe() const;
  // The same arcs (faces, segments) and end faces; the junction times may differ.
  bool SameArcsAs(const ArcStructure& other) const {
    return arcs == other.arcs && end_faces == other.end_faces;
  }
};

}  // namespace nauplius::shooting
