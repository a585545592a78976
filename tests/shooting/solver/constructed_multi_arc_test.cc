// Multi-arc extremals built by hand (docs/box.md B2–B7), not found by any search:
// (1) an interior arc that meets the face θ1 = 0 tangentially (θ1 = 0 and P_1 = 0 at the
// entry, eq. B4), then a boundary arc on it to T. The construction starts at the entry point
// and integrates the full flow backwards and the leg-set flow (B2) forwards; its fixed-end
// problem has this extremal as an exact solution (junction time, costate and energy 2H·T known
// from the construction), which the multi-arc shooting must recover from a perturbed guess.
// (2) a boundary arc over [0, T] whose multiplier η (B3) is negative — it solves every
// equation of the shooting system, so only the sign check can reject it; η's sign is measured
// independently by finite differences of P_1 along the leg-set flow.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <random>
#include <string>

#include "nauplius/core/swimmer_model.h"
#include "nauplius/hamiltonian/normal_flow.h"
#include "nauplius/shooting/analysis/second_order.h"
#include "nauplius/shooting/solver/extremal.h"
#include "tests/shooting/solver/same_verification.h"

namespace nauplius::shooting {
namespace {

constexpr double kPi = std::numbers::pi;
using Vector10 = Eigen::Matrix<double, 10, 1>;

const Face kFace{0, false};              // θ1 = 0, inward +θ1
constexpr unsigned kFreeLeg2 = 1u << 1;  // the boundary arc's leg set: only leg 2 moves

hamiltonian::NormalFlow Flow(unsigned legs) {
  hamiltonian::FlowOptions options;
  options.integrator.rtol = 1e-13;
  options.integrator.atol = 1e-15;
  options.active_legs = legs;
  return hamiltonian::NormalFlow(core::SwimmerModel{2}, options);
}

// p_θ1 moved so that P_1 = ⟨p, F_1⟩ = 0 (P_1 is p_θ1 plus terms without it).
Vector10 WithLegMomentumZero(Vector10 z) {
  const hamiltonian::NormalHamiltonian h(core::SwimmerModel{2});
  z[8] -= h.Momentum(z.data(), 0);
  return z;
}

// z at t along the construction: the arc flows from the entry state z_entry at t = entry
// (backwards for t < entry with all legs, forwards after it on the face).
Vector10 StateAt(const Vector10& z_entry, double entry, double t) {
  Eigen::VectorXd z = z_entry;
  const bool on_face = t >= entry;
  hamiltonian::NormalFlow flow = Flow(on_face ? kFreeLeg2 : hamiltonian::kAllLegs);
  if (t != entry) {
    EXPECT_TRUE(flow.Propagate(entry, t, z).ok());
  }
  return on_face ? WithLegMomentumZero(z) : Vector10(z);
}

// s·dP_1/dt along the leg-set flow from a state with P_1 = 0 (the integrated p_θ1 is not
// corrected): the multiplier η of eq. B3, by a central difference.
double EtaByFiniteDifference(const Vector10& z_on_face) {
  const hamiltonian::NormalHamiltonian h(core::SwimmerModel{2});
  const double dt = 1e-5;
  auto momentum_after = [&](double step) {
    Eigen::VectorXd z = z_on_face;
    hamiltonian::NormalFlow flow = Flow(kFreeLeg2);
    EXPECT_TRUE(flow.Propagate(0.0, step, z).ok());
    return h.Momentum(z.data(), 0);
  };
  return kFace.inward() * (momentum_after(dt) - momentum_after(-dt)) / (2 * dt);
}

// Fixed-end BC text for the state at 0 and T (θ1 free at T when `leg1_free_at_end`, and at 0
// when `leg1_free_at_start`).
std::string FixedEnds(const Vector10& start, const Vector10& end, bool leg1_free_at_start,
                      bool leg1_free_at_end) {
  const char* names[5] = {"x", "y", "phi", "theta1", "theta2"};
  std::string text;
  for (int c = 0; c < 5; ++c) {
    const bool free_start = c == 3 && leg1_free_at_start, free_end = c == 3 && leg1_free_at_end;
    if (!free_start) text += fmt::format("{}(0)={:.17g}, ", names[c], start[c]);
    if (!free_end) text += fmt::format("{}(T)={:.17g}, ", names[c], end[c]);
  }
  return text.substr(0, text.size() - 2);
}

bool InsideBox(const Vector10& z, double margin) {
  return z[3] >= -1e-12 && z[3] <= kPi - margin && z[4] >= kPi + margin && z[4] <= 2 * kPi - margin;
}

struct Construction {
  Vector10 entry_state;
  double entry = 0.0, horizon = 0.0;
};

// The first seeded draw whose backward interior arc stays inside the box (θ1 > 0 before the
// entry) and whose boundary arc keeps leg 2 well inside it, with η > 0 at both ends of the arc
// and the right sign for the free end on the face.
std::optional<Construction> DrawInteriorThenBoundary() {
  std::mt19937 random(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int draw = 0; draw < 400; ++draw) {
    Construction c{Vector10::Zero(), 1.0, 1.8};
    c.entry_state << 0.0, 0.0, 0.3, 0.0, 3 * kPi / 2 + 0.4 * normal(random), 0.0, 0.0, 0.0, 0.0,
        0.0;
    for (int i = 5; i < 10; ++i) c.entry_state[i] = normal(random);
    c.entry_state = WithLegMomentumZero(c.entry_state);
    if (EtaByFiniteDifference(c.entry_state) < 0.2) continue;
    bool ok = true;
    for (int s = 0; s <= 36 && ok; ++s) {
      const double t = c.horizon * s / 36;
      const Vector10 z = StateAt(c.entry_state, c.entry, t);
      ok = InsideBox(z, 0.2) && (t >= c.entry - 1e-9 || z[3] > 0.0);
    }
    if (!ok) continue;
    // θ1(T) is free with θ1(T) ≥ 0: raising it must not lower the cost, ν = s·p_θ1(T) ≥ 0 for
    // the true costate (p(T) is the gradient of the value of ½E, docs/methods.md §M8).
    const Vector10 end = StateAt(c.entry_state, c.entry, c.horizon);
    if (EtaByFiniteDifference(end) > 0.2 && kFace.inward() * end[8] > 0.2) return c;
  }
  return std::nullopt;
}

Nodes NodesOf(const Construction& c, const ArcStructure& structure) {
  const std::vector<double> times = structure.NodeTimes(c.horizon);
  Nodes nodes(10, Eigen::Index(times.size()));
  for (std::size_t k = 0; k < times.size(); ++k) {
    // The entry node belongs to the boundary arc (its p_θ1 is the true costate, P_1 = 0).
    nodes.col(Eigen::Index(k)) = StateAt(c.entry_state, c.entry, times[k]);
  }
  return nodes;
}

ExtremalOptions BoxOptions() {
  ExtremalOptions options;
  options.verification.require_box = true;
  return options;
}

TEST(ConstructedMultiArcTest, InteriorArcIntoAFaceThenABoundaryArcIsRecovered) {
  const std::optional<Construction> found = DrawInteriorThenBoundary();
  ASSERT_TRUE(found.has_value());
  const Construction& c = *found;
  const Vector10 start = StateAt(c.entry_state, c.entry, 0.0);
  const Vector10 end = StateAt(c.entry_state, c.entry, c.horizon);
  ShootingProblem problem{BoundaryConditions::Parse(FixedEnds(start, end, false, true))};
  problem.horizon = c.horizon;
  ArcStructure exact;
  exact.arcs = {Arc{ArcKind::kInterior, Face{}, 6}, Arc{ArcKind::kBoundary, kFace, 5}};
  exact.junctions = {c.entry};
  const Nodes nodes = NodesOf(c, exact);
  const hamiltonian::NormalHamiltonian h(core::SwimmerModel{2});
  const double energy = 2 * h.Value(c.entry_state.data()) * c.horizon;

  // The construction itself verifies (it is an extremal of this structure).
  const Extremal as_built = VerifyNodes(problem, exact, nodes, BoxOptions());
  ASSERT_TRUE(as_built.converged())
      << fmt::format("{}", fmt::join(as_built.verification.unmet_messages(), "; "));

  // Perturbed guess: every node component by up to 2e-2 (seeded), the junction by +0.05.
  std::mt19937 random(5);
  std::uniform_real_distribution<double> noise(-2e-2, 2e-2);
  Nodes guess = nodes;
  for (Eigen::Index k = 0; k < guess.cols(); ++k) {
    for (int i = 0; i < 10; ++i) guess(i, k) += noise(random);
  }
  ArcStructure perturbed = exact;
  perturbed.junctions[0] += 0.05;
  const Extremal e = SolveExtremal(problem, perturbed, guess, BoxOptions());
  ASSERT_TRUE(e.converged()) << fmt::format("{}", fmt::join(e.verification.unmet_messages(), "; "));
  ASSERT_EQ(e.structure.junctions.size(), 1u);
  EXPECT_NEAR(e.structure.junctions[0], c.entry, 1e-7);
  EXPECT_NEAR(e.energy(), energy, 1e-9 * energy);
  // The path to 1e-7 at every node; the costate only to 1e-4: at a residual of 3e-13 it was
  // 5e-6 off (the shooting Jacobian is ill-conditioned in one costate direction here, while
  // the state, the junction and the energy are not).
  EXPECT_LE((e.nodes.topRows(5) - nodes.topRows(5)).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_LE((e.nodes.bottomRows(5) - nodes.bottomRows(5)).cwiseAbs().maxCoeff(), 1e-4);
  ASSERT_EQ(e.verification.arc_multipliers.size(), 1u);
  EXPECT_GT(e.verification.arc_multipliers[0].eta_min, 0.0);
}

TEST(ConstructedMultiArcTest, VerificationDoesNotDependOnTheThreadCount) {
  // A boundary arc's multiplier η is bounded over its samples: merged from parallel segments
  // in order, the same as on one thread.
  const std::optional<Construction> found = DrawInteriorThenBoundary();
  ASSERT_TRUE(found.has_value());
  const Construction& c = *found;
  ShootingProblem problem{BoundaryConditions::Parse(
      FixedEnds(StateAt(c.entry_state, c.entry, 0.0), StateAt(c.entry_state, c.entry, c.horizon),
                false, true))};
  problem.horizon = c.horizon;
  ArcStructure exact;
  exact.arcs = {Arc{ArcKind::kInterior, Face{}, 6}, Arc{ArcKind::kBoundary, kFace, 5}};
  exact.junctions = {c.entry};
  ExtremalOptions one = BoxOptions(), four = BoxOptions();
  one.verification.threads = 1;
  four.verification.threads = 4;
  const Extremal a = VerifyNodes(problem, exact, NodesOf(c, exact), one);
  const Extremal b = VerifyNodes(problem, exact, NodesOf(c, exact), four);
  ASSERT_TRUE(a.converged());
  ASSERT_EQ(a.verification.arc_multipliers.size(), 1u);
  testing::ExpectSameVerification(a.verification, b.verification);
}

TEST(ConstructedMultiArcTest, ShortExtremalIntoAFaceIsALocalMinimumOnTheCriticalCone) {
  // The constructed extremal (an entry into θ1 = 0, then the boundary arc to T, θ1(T) free on
  // the face) through the second-order test of docs/methods.md (M8.7): the scan's reduction at
  // the entry, the arc's trivial field, the gauge of the arc at T. Short extremals minimize
  // (T = 1.8: σ_min of ∂q(T)/∂p(0) is 1.5e-7, far from a conjugate time), so the verdict must
  // be local_min with no conjugate time. (Second differences of re-solved energies, as for the
  // rotation in BoxSecondOrderTest, fail here for the same reason: the fixed-end shooting
  // Jacobian has condition 3e8 — exact to 1.5e-9 against finite differences — and a 1e-3
  // change of the ends stalls it at 2e-8.)
  const std::optional<Construction> found = DrawInteriorThenBoundary();
  ASSERT_TRUE(found.has_value());
  const Construction& c = *found;
  ArcStructure exact;
  exact.arcs = {Arc{ArcKind::kInterior, Face{}, 6}, Arc{ArcKind::kBoundary, kFace, 5}};
  exact.junctions = {c.entry};
  ShootingProblem problem{BoundaryConditions::Parse(
      FixedEnds(StateAt(c.entry_state, c.entry, 0.0), StateAt(c.entry_state, c.entry, c.horizon),
                false, true))};
  problem.horizon = c.horizon;
  const Extremal e = VerifyNodes(problem, exact, NodesOf(c, exact), BoxOptions());
  ASSERT_TRUE(e.converged());
  const SecondOrder so = AnalyzeSecondOrder(problem, e);
  ASSERT_TRUE(so.scan.integrated) << so.reason;
  EXPECT_EQ(so.held_arcs, 1);
  EXPECT_EQ(so.held_ends, 1);  // θ1(T) on the arc at T
  EXPECT_TRUE(so.scan.times.empty());
  EXPECT_TRUE(so.form_computed);
  EXPECT_EQ(so.verdict, SecondOrderVerdict::kLocalMin) << so.reason;

  // Its time reversal (docs/model.md (2.6): q̃(t) = q(T − t), p̃(t) = −p(T − t)) starts on the
  // boundary arc, with θ1(0) free on the face: an extremal of the reversed problem with the
  // same second variation (Q̃(a, b) = Q(b, a)), so the same verdict — through the scan's start
  // on a boundary arc (four trivial fields there: the annihilator of the moving leg's field)
  // instead of its entry.
  ArcStructure reversed;
  reversed.arcs = {exact.arcs[1], exact.arcs[0]};
  reversed.junctions = {c.horizon - c.entry};
  const std::vector<double> times = reversed.NodeTimes(c.horizon);
  Nodes back(10, Eigen::Index(times.size()));
  for (std::size_t k = 0; k < times.size(); ++k) {
    Vector10 z = StateAt(c.entry_state, c.entry, c.horizon - times[k]);
    z.tail<5>() = -z.tail<5>();
    back.col(Eigen::Index(k)) = z;
  }
  ShootingProblem backwards{
      BoundaryConditions::Parse(FixedEnds(StateAt(c.entry_state, c.entry, c.horizon),
                                          StateAt(c.entry_state, c.entry, 0.0), true, false))};
  backwards.horizon = c.horizon;
  const Extremal r = VerifyNodes(backwards, reversed, back, BoxOptions());
  ASSERT_TRUE(r.converged()) << fmt::format("{}", fmt::join(r.verification.unmet_messages(), "; "));
  const SecondOrder so_back = AnalyzeSecondOrder(backwards, r);
  EXPECT_EQ(so_back.held_arcs, 1);
  EXPECT_EQ(so_back.held_ends, 1);
  EXPECT_EQ(so_back.verdict, so.verdict) << so_back.reason;
  EXPECT_TRUE(so_back.scan.times.empty());
  EXPECT_TRUE(so_back.scan.double_suspects.empty());
  // Every end is fixed or held (V = {0}): the scan alone decides, in both directions.
  EXPECT_EQ(so.variations, 0);
  EXPECT_EQ(so_back.variations, 0);
}

TEST(ConstructedMultiArcTest, BoundaryArcWithNegativeMultiplierIsRejected) {
  // Leg 1 on θ1 = 0 over [0, T] with P_1 = 0 (θ1 free at both ends, so B7 drops its
  // transversality): the first seeded draw with η < 0 along the whole arc (finite differences)
  // and leg 2 inside the box. Its equations hold — the solve from a perturbed guess returns to
  // it — but the verification must refuse it for the sign alone.
  std::mt19937 random(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double horizon = 1.2;
  std::optional<Vector10> chosen;
  for (int draw = 0; draw < 400 && !chosen; ++draw) {
    Vector10 z0;
    z0 << 0.0, 0.0, 0.3, 0.0, 3 * kPi / 2 + 0.4 * normal(random), 0.0, 0.0, 0.0, 0.0, 0.0;
    for (int i = 5; i < 10; ++i) z0[i] = normal(random);
    z0 = WithLegMomentumZero(z0);
    bool ok = true;
    for (int s = 0; s <= 24 && ok; ++s) {
      const Vector10 z = StateAt(z0, 0.0, horizon * s / 24);
      ok = InsideBox(z, 0.2) && EtaByFiniteDifference(z) < -0.2;
    }
    if (ok) chosen = z0;
  }
  ASSERT_TRUE(chosen.has_value());
  const Vector10 end = StateAt(*chosen, 0.0, horizon);
  ShootingProblem problem{BoundaryConditions::Parse(FixedEnds(*chosen, end, true, true))};
  problem.horizon = horizon;
  ArcStructure structure;
  structure.arcs = {Arc{ArcKind::kBoundary, kFace, 6}};
  const Construction c{*chosen, 0.0, horizon};
  const Nodes nodes = NodesOf(c, structure);

  Nodes guess = nodes;
  std::uniform_real_distribution<double> noise(-1e-2, 1e-2);
  for (Eigen::Index k = 0; k < guess.cols(); ++k) {
    for (int i = 0; i < 10; ++i) guess(i, k) += noise(random);
  }
  const Extremal e = SolveExtremal(problem, structure, guess, BoxOptions());
  EXPECT_FALSE(e.converged());
  ASSERT_TRUE(e.verification.integrated);
  EXPECT_LE(e.verification.residual, 1e-9);  // the equations hold
  EXPECT_LE(e.verification.box_violation, kBoxTolerance);
  bool sign_unmet = false;
  for (const Unmet& u : e.verification.unmet) {
    EXPECT_EQ(u.kind, UnmetKind::kMultiplierSign) << u.message;
    sign_unmet |= u.kind == UnmetKind::kMultiplierSign;
  }
  EXPECT_TRUE(sign_unmet);
  ASSERT_EQ(e.verification.arc_multipliers.size(), 1u);
  EXPECT_LT(e.verification.arc_multipliers[0].eta_max, 0.0);
}

}  // namespace
}  // namespace nauplius::shooting
