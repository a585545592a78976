#include "nauplius/shooting/search/candidates.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <random>

#include "nauplius/shooting/search/direct_transcription.h"
#include "nauplius/shooting/search/leg_conditions.h"

namespace nauplius::shooting {

namespace {

constexpr double kPi = std::numbers::pi;
const Eigen::Vector2d kBoxCenter(kPi / 2, 3 * kPi / 2);
// Centres of tier 0 spread over ψ = θ1 − θ2 (opposite sides, crossing, together, crossing).
constexpr double kPsiCentres[4] = {-kPi, -kPi / 2, 0.0, kPi / 2};
constexpr double kPsiBetween[4] = {-3 * kPi / 4, -kPi / 4, kPi / 4, 3 * kPi / 4};
constexpr double kGoldenAngle = 2.399963229728653;

// What shapes the candidate set: periodic legs (strokes) or open ones, whether the absolute
// position of a loop matters (no body-label symmetry), the box.
struct Setting {
  LegConditions legs[2];
  bool periodic = true;
  bool position_matters = false;
  bool box = false;
  double phi0 = 0.0;
  bool phi0_fixed = false;
  int intervals = 40;
};

Setting SettingOf(const ShootingProblem& problem, bool box, int intervals) {
  Setting s;
  s.legs[0] = ConditionsOf(problem.bc, 0);
  s.legs[1] = ConditionsOf(problem.bc, 1);
  s.periodic = LegsPeriodic(s.legs);
  // Without a θ-shifting symmetry (the body-label shift) the angles themselves matter.
  s.position_matters = !problem.bc.phi_shift_invariant() || !problem.bc.theta_shift_invariant();
  s.box = box;
  for (const auto& e : problem.bc.equations()) {
    if (e.component == 2 && e.at_start != 0.0 && e.at_end == 0.0) {
      s.phi0 = e.value / e.at_start;
      s.phi0_fixed = true;
    }
  }
  s.intervals = intervals;
  return s;
}

// A leg motion: θ(τ) = start + τ·Δ + loop(τ) − loop(0), τ = t/T ∈ [0, 1], where the loop is an
// ellipse (semi-axes a, b, rotated by `orientation`, `laps` turns in sense ±1, from `phase`) or
// a figure-eight, and Δ the net motion of open legs (coupled legs: their offset).
struct Motion {
  Eigen::Vector2d centre = kBoxCenter;  // loop centre (periodic) or start (open legs)
  Eigen::Vector2d displacement = Eigen::Vector2d::Zero();
  double a = 0.0, b = 0.0, orientation = kPi / 4, laps = 0.0, sense = 1.0, phase = 0.0;
  bool figure_eight = false;
  int tier = 0;
  std::string label;
};

Eigen::Vector2d LoopOffset(const Motion& m, double tau) {
  const double angle = 2 * kPi * m.laps * tau;
  double u, v;
  if (m.figure_eight) {
    u = m.a * std::sin(angle + m.phase);
    v = m.sense * m.b * std::sin(2 * (angle + m.phase));
  } else {
    u = m.a * std::cos(angle + m.phase);
    v = m.sense * m.b * std::sin(angle + m.phase);
  }
  const double c = std::cos(m.orientation), d = std::sin(m.orientation);
  return Eigen::Vector2d(c * u - d * v, d * u + c * v);
}

// The grid path of a motion, with the BC's θ equations imposed exactly.
LegMotion BuildPath(const Setting& setting, const Motion& m) {
  Eigen::Vector2d start =
      setting.periodic ? Eigen::Vector2d(m.centre + LoopOffset(m, 0.0)) : m.centre;
  Eigen::Vector2d delta = m.displacement;
  for (int i = 0; i < 2; ++i) {
    const LegConditions& leg = setting.legs[i];
    if (leg.start_fixed) start[i] = leg.start;
  }
  for (int i = 0; i < 2; ++i) {
    const LegConditions& leg = setting.legs[i];
    if (leg.coupled) delta[i] = leg.offset;
    if (leg.end_fixed) delta[i] = leg.end - start[i];
  }
  const Eigen::Vector2d loop0 = LoopOffset(m, 0.0);
  LegMotion motion;
  motion.label = m.label;
  motion.tier = m.tier;
  motion.phi0 = setting.phi0;
  motion.theta.resize(2, setting.intervals + 1);
  for (int k = 0; k <= setting.intervals; ++k) {
    const double tau = double(k) / setting.intervals;
    motion.theta.col(k) = start + tau * delta + LoopOffset(m, tau) - loop0;
  }
  return motion;
}

// The target displacement (x, y)(T) − (x, y)(0) when the BC fixes both ends of x and y.
std::optional<Eigen::Vector2d> TargetDisplacement(const BoundaryConditions& bc) {
  Eigen::Vector2d start = Eigen::Vector2d::Zero(), end = Eigen::Vector2d::Zero();
  bool fixed[2][2] = {{false, false}, {false, false}};
  for (const auto& e : bc.equations()) {
    if (e.component > 1) continue;
    if (e.at_start != 0.0 && e.at_end == 0.0) {
      start[e.component] = e.value / e.at_start;
      fixed[e.component][0] = true;
    } else if (e.at_end != 0.0 && e.at_start == 0.0) {
      end[e.component] = e.value / e.at_end;
      fixed[e.component][1] = true;
    }
  }
  if (!(fixed[0][0] && fixed[0][1] && fixed[1][0] && fixed[1][1])) return std::nullopt;
  return Eigen::Vector2d(end - start);
}

// A loop scaled so that its net displacement has the target's size (it grows like the
// square of the size for small loops), and turned to point at the target: by the choice of
// φ(0) (a rotation of the plane) when it is free, else by a common shift of the leg angles. The
// direct method then starts near its constraints instead of spending most of its iterations growing
// the loop (measured: median iterations 22 → see benchmarks/README.md).
LegMotion Build(const Setting& setting, const ShootingProblem& problem, Motion m) {
  LegMotion motion = BuildPath(setting, m);
  const std::optional<Eigen::Vector2d> target = TargetDisplacement(problem.bc);
  if (!setting.periodic || !target || m.a <= 0.0 || target->norm() < 1e-9) return motion;
  const double largest = setting.box ? 1.3 : 3.0, smallest = 0.15;
  auto displacement = [&](const LegMotion& lm) {
    const Eigen::MatrixXd pose =
        IntegratePose(lm.theta, Eigen::Vector3d(0, 0, lm.phi0), problem.horizon);
    return Eigen::Vector2d(pose.col(pose.cols() - 1).head<2>());
  };
  // Secant-like updates on the size; the displacement of a large loop stops growing (and
  // turns), so the size whose displacement came closest to the target's is kept.
  double best_gap = std::abs(displacement(motion).norm() - target->norm());
  Motion best = m;
  for (int iteration = 0; iteration < 4; ++iteration) {
    const double achieved = displacement(motion).norm();
    if (!(achieved > 1e-12)) break;
    const double factor = std::clamp(std::sqrt(target->norm() / achieved), 0.5, 2.0);
    const double a = std::clamp(m.a * factor, smallest, largest);
    if (std::abs(a - m.a) < 1e-3 * m.a) break;
    m.b *= a / m.a;
    m.a = a;
    motion = BuildPath(setting, m);
    const double gap = std::abs(displacement(motion).norm() - target->norm());
    if (gap < best_gap) {
      best_gap = gap;
      best = m;
    }
  }
  motion = BuildPath(setting, best);
  const Eigen::Vector2d d = displacement(motion);
  const double turn = std::atan2((*target)[1], (*target)[0]) - std::atan2(d[1], d[0]);
  if (!setting.phi0_fixed) {
    motion.phi0 += turn;  // a rotation of the plane
  } else if (!setting.legs[0].start_fixed && !setting.legs[1].start_fixed) {
    // With φ(0) fixed, shifting both leg angles by s turns every α_i = θ_i + φ by s, hence the
    // path in the plane by s, while φ (whose rate depends on ψ only) is unchanged.
    motion.theta.array() += turn;
  }
  return motion;
}

// A centre whose ψ is `psi`; its θ1 moves around the circle with `slot` when the absolute
// position matters.
Eigen::Vector2d CentreWithPsi(const Setting& s, double psi, int slot) {
  const double theta1 = s.position_matters ? kPi / 2 + (slot % 4) * kPi / 2 : kPi / 2;
  return Eigen::Vector2d(theta1, theta1 - psi);
}

std::string LoopLabel(const Motion& m, double psi) {
  return fmt::format(
      "{}{:.0f}-lap {} {}, psi {:.0f} deg, a {:.2g}", m.figure_eight ? "figure-eight " : "", m.laps,
      m.b == m.a ? "circle" : "ellipse", m.sense > 0 ? "+" : "-", psi * 180 / kPi, m.a);
}

// Tier 0 and 1 for periodic legs without the box.
std::vector<Motion> StrokeTiers(const Setting& s) {
  std::vector<Motion> motions;
  int slot = 0;
  auto add = [&](int tier, double psi, double a, double b, double orientation, double laps,
                 double sense, bool figure_eight) {
    Motion m;
    m.tier = tier;
    m.centre = CentreWithPsi(s, psi, slot);
    m.a = a;
    m.b = b;
    m.orientation = orientation;
    m.laps = laps;
    m.sense = sense;
    m.figure_eight = figure_eight;
    m.phase = slot * kGoldenAngle;
    m.label = LoopLabel(m, psi);
    motions.push_back(m);
    ++slot;
  };
  // Tier 0: circles around each ψ centre, 1 and 2 laps, ± sense (their size is matched to
  // the target, see Build); one large lap (the legs sweep most of a turn), and large loops
  // along the diagonal — measured optima for far targets (|Δ(x, y)| ≳ 0.6) are of these kinds.
  for (double psi : kPsiCentres) {
    for (double laps : {1.0, 2.0}) {
      for (double sense : {1.0, -1.0}) add(0, psi, 0.9, 0.9, kPi / 4, laps, sense, false);
    }
  }
  for (double psi : kPsiCentres) {
    for (double sense : {1.0, -1.0}) add(0, psi, 2.2, 2.2, kPi / 4, 1.0, sense, false);
  }
  for (double psi : {-kPi, 0.0}) {
    for (double sense : {1.0, -1.0}) add(0, psi, 2.4, 0.8, kPi / 4, 1.0, sense, false);
  }
  // Tier 1: ellipses along and across the diagonal at the intermediate centres (1 and 3
  // laps), figure-eights and small two-lap circles at the main ones, large loops across.
  for (double psi : kPsiBetween) {
    for (double orientation : {kPi / 4, 3 * kPi / 4}) {
      for (double laps : {1.0, 3.0}) {
        for (double sense : {1.0, -1.0}) add(1, psi, 1.0, 0.4, orientation, laps, sense, false);
      }
    }
  }
  for (double psi : kPsiCentres) {
    for (double sense : {1.0, -1.0}) {
      add(1, psi, 1.2, 0.6, kPi / 4, 1.0, sense, true);
      add(1, psi, 0.4, 0.4, kPi / 4, 2.0, sense, false);
      add(1, psi, 2.4, 0.8, 3 * kPi / 4, 1.0, sense, false);
    }
  }
  return motions;
}

// Tier 0 and 1 for periodic legs inside the box: loops about its centre, sized to fit.
std::vector<Motion> BoxStrokeTiers(const Setting& s) {
  (void)s;
  std::vector<Motion> motions;
  int slot = 0;
  for (int tier = 0; tier < 2; ++tier) {
    for (double laps :
         tier == 0 ? std::vector<double>{2.0, 1.0} : std::vector<double>{3.0, 1.0, 2.0}) {
      for (double orientation : {kPi / 4, 3 * kPi / 4}) {
        for (double sense : {1.0, -1.0}) {
          for (double size : tier == 0 ? std::vector<double>{0.9} : std::vector<double>{0.5}) {
            Motion m;
            m.tier = tier;
            m.centre = kBoxCenter + 0.2 * Eigen::Vector2d(std::cos(slot * kGoldenAngle),
                                                          std::sin(slot * kGoldenAngle));
            m.a = size;
            m.b = tier == 0 ? 0.6 * size : size;
            m.orientation = orientation;
            m.laps = laps;
            m.sense = sense;
            m.phase = slot * kGoldenAngle;
            m.label = LoopLabel(m, -kPi);
            motions.push_back(m);
            ++slot;
          }
        }
      }
    }
  }
  return motions;
}

// In the box, open legs that must produce much rotation or displacement do it by laps (a
// straight sweep soon hits a face): loops of 1–3 laps in both senses about the box centre and
// about the centroids of its two triangles θ2 ≷ θ1 + π, started anywhere on the loop.
void AddBoxLaps(std::vector<Motion>& motions) {
  const Eigen::Vector2d centres[3] = {kBoxCenter, Eigen::Vector2d(kPi / 3, 5 * kPi / 3),
                                      Eigen::Vector2d(2 * kPi / 3, 4 * kPi / 3)};
  int slot = 0;
  for (double laps : {1.0, 2.0, 3.0}) {
    for (int c = 0; c < 3; ++c) {
      for (double sense : {1.0, -1.0}) {
        Motion m;
        m.tier = 0;
        m.a = m.b = c == 0 ? 1.2 : 0.6;
        m.laps = laps;
        m.sense = sense;
        m.phase = slot++ * kGoldenAngle;
        m.centre = centres[c] + LoopOffset(m, 0.0);  // the start, on the loop
        m.label = fmt::format("{:.0f}-lap loop {}, about ({:.2f}, {:.2f}), r {:.2g}", laps,
                              sense > 0 ? "+" : "-", centres[c][0], centres[c][1], m.a);
        motions.push_back(m);
      }
    }
  }
}

// Tier 0 and 1 for open legs: straight motions in eight directions from centres with ψ = −π
// and 0 (in the box: from its centre, shorter); then ψ = ±π/2, other lengths and lines with
// a loop.
std::vector<Motion> OpenTiers(const Setting& s) {
  std::vector<Motion> motions;
  int slot = 0;
  auto add = [&](int tier, double psi, double angle, double length, double loop_sense) {
    Motion m;
    m.tier = tier;
    if (s.box) length = std::min(length, 1.2);
    const Eigen::Vector2d heading(std::cos(angle), std::sin(angle));
    const Eigen::Vector2d middle = s.box ? kBoxCenter : CentreWithPsi(s, psi, slot);
    m.centre = middle - 0.5 * length * heading;
    m.displacement = length * heading;
    if (loop_sense != 0.0) {
      m.laps = 1.0;
      m.a = m.b = s.box ? 0.4 : 0.8;
      m.sense = loop_sense;
    }
    m.label = fmt::format("line {:.0f} deg, length {:.2g}{}, psi {:.0f} deg", angle * 180 / kPi,
                          length, loop_sense != 0.0 ? " with a loop" : "", psi * 180 / kPi);
    motions.push_back(m);
    ++slot;
  };
  for (double psi : {-kPi, 0.0}) {
    for (int direction = 0; direction < 8; ++direction) add(0, psi, direction * kPi / 4, 1.5, 0.0);
    if (s.box) break;
  }
  if (s.box) AddBoxLaps(motions);
  for (double psi : {-kPi / 2, kPi / 2}) {
    for (int direction = 0; direction < 8; ++direction) add(1, psi, direction * kPi / 4, 1.5, 0.0);
    if (s.box) break;
  }
  for (double psi : {-kPi, 0.0}) {
    for (int direction = 0; direction < 8; ++direction) {
      const double angle = direction * kPi / 4 + kPi / 8;
      add(1, psi, angle, direction % 2 == 0 ? 3.0 : 0.7,
          direction % 4 == 1 ? 1.0 : (direction % 4 == 3 ? -1.0 : 0.0));
    }
    if (s.box) break;
  }
  return motions;
}

std::vector<Motion> StructuredMotions(const Setting& s) {
  if (!s.periodic) return OpenTiers(s);
  return s.box ? BoxStrokeTiers(s) : StrokeTiers(s);
}

// A seeded random motion (tier 2).
Motion RandomMotion(const Setting& s, std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  Motion m;
  m.tier = 2;
  const double psi = s.box ? uniform(-kPi - 0.5, -kPi + 0.5) : uniform(-kPi, kPi);
  // The draws are sequenced: two in one argument list are evaluated in an unspecified order
  // (gcc right to left, clang left to right), which gave the two compilers different
  // candidates. The order kept is gcc's (the second coordinate first).
  if (s.box) {
    const double dy = uniform(-0.4, 0.4);
    const double dx = uniform(-0.4, 0.4);
    m.centre = kBoxCenter + Eigen::Vector2d(dx, dy);
  } else {
    m.centre = Eigen::Vector2d(uniform(0.0, 2 * kPi), 0.0);
  }
  if (!s.box) m.centre[1] = m.centre[0] - psi;
  m.orientation = uniform(0.0, kPi);
  m.sense = unit(rng) < 0.5 ? 1.0 : -1.0;
  m.phase = uniform(0.0, 2 * kPi);
  if (s.periodic) {
    m.laps = 1 + std::floor(uniform(0.0, s.box ? 3.0 : 4.0));
    m.a = s.box ? uniform(0.3, 1.2) : uniform(0.4, 2.5);
    m.b = uniform(0.3, 1.0) * m.a;
  } else {
    const double angle = uniform(0.0, 2 * kPi),
                 length = s.box ? uniform(0.3, 1.2) : uniform(0.3, 3.0);
    m.displacement = length * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    m.centre -= 0.5 * m.displacement;
    if (unit(rng) < 0.5) {
      m.laps = 1.0;
      m.a = uniform(0.2, s.box ? 0.5 : 1.2);
      m.b = uniform(0.3, 1.0) * m.a;
    }
  }
  m.label = s.periodic ? "random " + LoopLabel(m, psi) : "random line";
  return m;
}

}  // namespace

int CandidateTierSize(const ShootingProblem& problem, int tier, bool box) {
  const Setting s = SettingOf(problem, box, 2);
  int count = 0;
  for (const Motion& m : StructuredMotions(s)) count += m.tier == tier;
  return count;
}

std::vector<LegMotion> CandidateLegMotions(const ShootingProblem& problem, int count, unsigned seed,
                                           int intervals, bool box, const core::StopToken& stop) {
  const Setting setting = SettingOf(problem, box, intervals);
  std::vector<LegMotion> motions;
  for (const Motion& m : StructuredMotions(setting)) {
    if (static_cast<int>(motions.size()) >= count || stop.stop_requested()) break;
    motions.push_back(Build(setting, problem, m));
  }
  std::mt19937 rng(seed);
  while (static_cast<int>(motions.size()) < count && !stop.stop_requested()) {
    motions.push_back(Build(setting, problem, RandomMotion(setting, rng)));
  }
  return motions;
}

Eigen::MatrixXd ResampleLegPath(const Eigen::MatrixXd& theta, int n) {
  const int coarse = static_cast<int>(theta.cols()) - 1;
  Eigen::MatrixXd fine(2, n + 1);
  for (int k = 0; k <= n; ++k) {
    const double s = double(k) * coarse / n;
    const int i = std::min(static_cast<int>(s), coarse - 1);
    const double w = s - i;
    fine.col(k) = (1 - w) * theta.col(i) + w * theta.col(i + 1);
  }
  return fine;
}

}  // namespace nauplius::shooting
