#include "nauplius/shooting/search/candidates.h"

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <random>

namespace nauplius::shooting {

namespace {

constexpr double kPi = std::numbers::pi;
const Eigen::Vector2d kBoxCenter(kPi / 2, 3 * kPi / 2);

// What the BC says about leg i: fixed start/end values and a coupling offset.
struct LegConditions {
  bool start_fixed = false, end_fixed = false, coupled = false;
  double start = 0.0, end = 0.0, offset = 0.0;
};

LegConditions ConditionsOf(const BoundaryConditions& bc, int leg) {
  LegConditions c;
  for (const auto& e : bc.equations()) {
    if (e.component != 3 + leg) continue;
    if (e.at_start != 0.0 && e.at_end == 0.0) {
      c.start_fixed = true;
      c.start = e.value / e.at_start;
    } else if (e.at_end != 0.0 && e.at_start == 0.0) {
      c.end_fixed = true;
      c.end = e.value / e.at_end;
    } else {
      c.coupled = true;
      c.offset = e.value;  // θ(T) − θ(0)
    }
  }
  return c;
}

struct Shape {
  double laps = 0.0;         // 0: no loop
  double orientation = 0.0;  // of the ellipse's first axis
  double direction = 1.0;    // ±1: sense of traversal
  double a = 0.0, b = 0.0;   // semi-axes
  double phase = 0.0;
  bool diagonal_sweep = false;  // base motion along θ2 = θ1 + π
  double sweep = 0.0;           // its length (signed)
  std::string label;
};

// A loop ℓ(t) with ℓ(0) = ℓ(T) = 0 (integer laps) added to a linear base motion.
Eigen::MatrixXd BuildPath(const Shape& s, const Eigen::Vector2d& start, const Eigen::Vector2d& end,
                          int intervals) {
  Eigen::MatrixXd theta(2, intervals + 1);
  const double c = std::cos(s.orientation), d = std::sin(s.orientation);
  for (int k = 0; k <= intervals; ++k) {
    const double tau = double(k) / intervals;
    const double angle = 2 * kPi * s.laps * tau + s.phase;
    const double u = s.a * (std::cos(angle) - std::cos(s.phase));
    const double v = s.direction * s.b * (std::sin(angle) - std::sin(s.phase));
    theta.col(k) = start + tau * (end - start) + Eigen::Vector2d(c * u - d * v, d * u + c * v);
  }
  return theta;
}

}  // namespace

std::vector<LegMotion> CandidateLegMotions(const ShootingProblem& problem, int count, unsigned seed,
                                           int intervals) {
  const LegConditions legs[2] = {ConditionsOf(problem.bc, 0), ConditionsOf(problem.bc, 1)};
  // Periodic legs (strokes): both legs coupled with an offset of whole turns.
  bool periodic = true;
  for (const auto& leg : legs) {
    const double turns = leg.offset / (2 * kPi);
    periodic &= leg.coupled && std::abs(turns - std::round(turns)) < 1e-12;
  }
  double phi0 = 0.0;
  for (const auto& e : problem.bc.equations()) {
    if (e.component == 2 && e.at_start != 0.0 && e.at_end == 0.0) phi0 = e.value / e.at_start;
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };

  std::vector<LegMotion> motions;
  for (int index = 0; index < count; ++index) {
    Shape s;
    s.phase = uniform(0.0, 2 * kPi);
    if (periodic) {
      // Structured first: 2 and 1 laps, both senses, along the diagonal and across it.
      constexpr int kTypes = 8;
      const int type = index % kTypes;
      if (index < kTypes) {
        s.laps = type < 2 || type >= 6 ? 2 : 1;
        s.orientation = type < 4 || type >= 8 ? kPi / 4 : 3 * kPi / 4;
        s.direction = type % 2 == 0 ? 1.0 : -1.0;
      } else {
        s.laps = 1 + std::floor(uniform(0.0, 3.0));
        s.orientation = uniform(0.0, kPi);
        s.direction = unit(rng) < 0.5 ? 1.0 : -1.0;
      }
      s.a = uniform(0.5, 1.5);
      s.b = uniform(0.25, 0.8) * s.a;
      s.label = fmt::format("{:.0f}-lap loop, {}, {:.0f} deg", s.laps, s.direction > 0 ? "+" : "-",
                            s.orientation * 180 / kPi);
    } else {
      // Open motions: diagonal sweeps (both legs together) forward and back, straight lines,
      // and lines with one loop in either sense.
      constexpr int kTypes = 6;
      const int type = index % kTypes;
      if (type <= 1) {
        s.diagonal_sweep = true;
        s.sweep = (type == 0 ? 1.0 : -1.0) * uniform(0.5, 2.5);
        s.label = fmt::format("diagonal sweep {:+.2f}", s.sweep);
      } else if (type == 2) {
        s.label = "straight line";
      } else {
        s.laps = type == 5 ? 2 : 1;
        s.direction = type == 3 ? 1.0 : -1.0;
        s.orientation = uniform(0.0, kPi);
        s.a = uniform(0.3, 1.2);
        s.b = uniform(0.2, 0.8) * s.a;
        s.label = fmt::format("line with {:.0f} loop(s), {}", s.laps, s.direction > 0 ? "+" : "-");
      }
    }
    // Start and end angles consistent with the BC; free ones random in the box.
    Eigen::Vector2d start, end;
    const double spread = periodic ? 0.3 : 1.0;
    const Eigen::Vector2d centre =
        kBoxCenter + Eigen::Vector2d(uniform(-0.3, 0.3), uniform(-0.3, 0.3));
    for (int i = 0; i < 2; ++i) {
      start[i] = legs[i].start_fixed ? legs[i].start : centre[i] + uniform(-spread, spread);
    }
    if (s.diagonal_sweep && !legs[0].start_fixed && !legs[1].start_fixed) {
      start[1] = start[0] + kPi;  // on the diagonal θ2 = θ1 + π
    }
    if (periodic) {
      // The loop passes through the start angle; centre it in the box instead.
      const double c = std::cos(s.orientation), d = std::sin(s.orientation);
      const double u = s.a * std::cos(s.phase), v = s.direction * s.b * std::sin(s.phase);
      const Eigen::Vector2d through = centre + Eigen::Vector2d(c * u - d * v, d * u + c * v);
      for (int i = 0; i < 2; ++i) {
        if (!legs[i].start_fixed) start[i] = through[i];
      }
    }
    for (int i = 0; i < 2; ++i) {
      if (legs[i].end_fixed) {
        end[i] = legs[i].end;
      } else if (legs[i].coupled) {
        end[i] = start[i] + legs[i].offset;
      } else if (s.diagonal_sweep) {
        end[i] = start[i] + s.sweep;
      } else {
        end[i] = centre[i] + uniform(-1.0, 1.0);
      }
    }
    LegMotion motion;
    motion.label = s.label;
    motion.theta = BuildPath(s, start, end, intervals);
    motion.phi0 = phi0;
    motions.push_back(std::move(motion));
  }
  return motions;
}

}  // namespace nauplius::shooting
