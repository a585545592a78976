#include "nauplius/shooting/search/box_starts.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <random>

#include "nauplius/shooting/search/candidates.h"
#include "nauplius/shooting/search/direct_transcription.h"
#include "nauplius/shooting/search/leg_conditions.h"

namespace nauplius::shooting {

namespace {

constexpr double kPi = std::numbers::pi;
const Eigen::Vector2d kCentre(kPi / 2, 3 * kPi / 2);
// Starts keep this far (radians) inside every face: the interior point needs a strictly
// interior start, and a loop larger than the box runs along the faces at this distance.
constexpr double kMargin = 0.03;
// Loop sizes about the centre: well inside the box and nearly filling it.
constexpr double kRadii[] = {0.4, 0.8};
constexpr double kSmallRadius = 0.35;

// An ellipse (semi-axes a, b, turned by `tilt`) or figure-eight about `centre`, `laps` turns
// (clockwise when negative) from `phase`.
struct Loop {
  Eigen::Vector2d centre = kCentre;
  double a = kSmallRadius, b = kSmallRadius, tilt = 0.0, laps = 1.0, phase = 0.0;
  bool figure_eight = false;
};

Eigen::Vector2d Offset(const Loop& l, double tau) {
  const double angle = 2 * kPi * l.laps * tau + l.phase;
  const double u = l.figure_eight ? l.a * std::sin(angle) : l.a * std::cos(angle);
  const double v = l.figure_eight ? l.b * std::sin(2 * angle) : l.b * std::sin(angle);
  return Eigen::Vector2d(std::cos(l.tilt) * u - std::sin(l.tilt) * v,
                         std::sin(l.tilt) * u + std::cos(l.tilt) * v);
}

Eigen::Vector2d Inside(Eigen::Vector2d theta) {
  theta[0] = std::clamp(theta[0], kMargin, kPi - kMargin);
  theta[1] = std::clamp(theta[1], kPi + kMargin, 2 * kPi - kMargin);
  return theta;
}

struct Setting {
  LegConditions legs[2];
  std::optional<double> phi0;             // fixed by the BC
  std::optional<Eigen::Vector2d> target;  // (x, y)(T) − (x, y)(0) when the BC fixes both
  double horizon = 2 * kPi;
  int intervals = 100;
};

Setting SettingOf(const ShootingProblem& problem, int intervals) {
  Setting s;
  for (int leg = 0; leg < 2; ++leg) s.legs[leg] = ConditionsOf(problem.bc, leg);
  for (const auto& e : problem.bc.equations()) {
    if (e.component == 2 && e.at_start != 0.0 && e.at_end == 0.0) s.phi0 = e.value / e.at_start;
  }
  s.target = TargetDisplacementOf(problem.bc);
  s.horizon = problem.horizon;
  s.intervals = intervals;
  return s;
}

// θ(τ) = start + offset(τ) − offset(0) + drift(τ), τ = t/T: through the fixed start angles,
// with the drift that reaches fixed end angles or a coupling's offset, clipped into the box.
Eigen::MatrixXd PathOf(const Setting& s, const Loop& l) {
  Eigen::Vector2d start = l.centre + Offset(l, 0.0);
  Eigen::Vector2d drift = Eigen::Vector2d::Zero();
  const Eigen::Vector2d loop_change = Offset(l, 1.0) - Offset(l, 0.0);
  for (int i = 0; i < 2; ++i) {
    if (s.legs[i].start_fixed) start[i] = s.legs[i].start;
  }
  for (int i = 0; i < 2; ++i) {
    if (s.legs[i].coupled) drift[i] = s.legs[i].offset - loop_change[i];
    if (s.legs[i].end_fixed) drift[i] = s.legs[i].end - start[i] - loop_change[i];
  }
  Eigen::MatrixXd theta(2, s.intervals + 1);
  for (int k = 0; k <= s.intervals; ++k) {
    const double tau = double(k) / s.intervals;
    theta.col(k) = Inside(start + Offset(l, tau) - Offset(l, 0.0) + tau * drift);
  }
  return theta;
}

// φ(0) of a start: the BC's value; else 0, or (the "aimed" variant) the rotation of the plane
// that points the path's displacement at the target. Where φ(0) is free both matter: the
// heading φ(0) is an unknown of the problem and the basin a start falls into depends on it.
double Phi0For(const Setting& s, const Eigen::MatrixXd& theta, bool aimed) {
  if (s.phi0) return *s.phi0;
  if (!aimed || !s.target || s.target->norm() < 1e-9) return 0.0;
  const Eigen::MatrixXd pose = IntegratePose(theta, Eigen::Vector3d::Zero(), s.horizon);
  const Eigen::Vector2d d = pose.col(pose.cols() - 1).head<2>();
  if (d.norm() < 1e-9) return 0.0;
  return std::atan2((*s.target)[1], (*s.target)[0]) - std::atan2(d[1], d[0]);
}

std::string LoopLabel(const std::string& kind, const Loop& l) {
  return fmt::format("{} {:.0f} lap{} {}, ({:.2f}, {:.2f}), {:.2g} x {:.2g}{}", kind,
                     std::abs(l.laps), std::abs(l.laps) == 1 ? "" : "s", l.laps > 0 ? "+" : "-",
                     l.centre[0], l.centre[1], l.a, l.b,
                     l.phase != 0.0 ? ", from the far side" : "");
}

// How a shape becomes a start: where on the loop it begins (the stroke's phase, which matters
// where φ(0) or the start angles are fixed) and how φ(0) is guessed.
struct Variant {
  double phase = 0.0;
  bool aimed = false;
};

class StartList {
 public:
  StartList(const Setting& setting, int count) : setting_(setting), count_(count) {}
  bool full() const { return static_cast<int>(starts_.size()) >= count_; }
  bool aims() const { return !setting_.phi0 && setting_.target && setting_.target->norm() > 1e-9; }
  void AddLoop(int tier, const std::string& kind, Loop l, Variant v = {}) {
    if (full()) return;
    l.phase = v.phase;
    AddPath(tier, LoopLabel(kind, l) + (v.aimed ? ", aimed" : ""), PathOf(setting_, l), v.aimed);
  }
  void AddPath(int tier, const std::string& label, Eigen::MatrixXd theta, bool aimed = false) {
    if (full()) return;
    const double phi0 = Phi0For(setting_, theta, aimed);
    // Alternating within the tier, the other way round in odd tiers.
    if (starts_.empty() || starts_.back().tier != tier) in_tier_ = 0;
    const bool monotone = (in_tier_++ + tier) % 2 == 1;
    starts_.push_back(
        {label + (monotone ? ", monotone barrier" : ""), tier, std::move(theta), phi0, monotone});
  }
  std::vector<BoxStart> Take() { return std::move(starts_); }

 private:
  const Setting& setting_;
  int count_;
  int in_tier_ = 0;
  std::vector<BoxStart> starts_;
};

// The shapes, in the order their variants are tried.
struct Shape {
  std::string kind;
  Loop loop;
};

std::vector<Shape> CentreLoops() {
  std::vector<Shape> shapes;
  for (double n : {1.0, 2.0, 3.0}) {
    for (double sense : {1.0, -1.0}) {
      for (double radius : kRadii) {
        Loop l;
        l.a = l.b = radius;
        l.laps = sense * n;
        shapes.push_back({"centre loop", l});
      }
    }
  }
  return shapes;
}

// Tilted ellipses along and across the diagonal; figure-eights whose lobes lie along and
// across it (measured: the lowest stroke of a φ(0)-fixed target runs a lobe in each half of the
// box); small loops about the centroids of the two triangles θ2 ≷ θ1 + π (ψ = θ1 − θ2 shifted
// by ∓π/3 from the centre's) and about points near the four corners.
std::vector<Shape> OffCentreLoops() {
  std::vector<Shape> shapes;
  for (double tilt : {kPi / 4, 3 * kPi / 4}) {
    for (double laps : {1.0, 2.0}) {
      for (double sense : {1.0, -1.0}) {
        Loop l;
        l.a = 1.2, l.b = 0.45, l.tilt = tilt, l.laps = sense * laps;
        shapes.push_back({"tilted ellipse", l});
      }
    }
  }
  for (double tilt : {kPi / 4, 3 * kPi / 4}) {
    for (double size : {1.0, 1.35}) {
      for (double sense : {1.0, -1.0}) {
        Loop l;
        l.a = size, l.b = 0.45 * size, l.tilt = tilt, l.laps = sense, l.figure_eight = true;
        shapes.push_back({"figure-eight", l});
      }
    }
  }
  for (const Eigen::Vector2d& c :
       {Eigen::Vector2d(kPi / 3, 5 * kPi / 3), Eigen::Vector2d(2 * kPi / 3, 4 * kPi / 3)}) {
    for (double laps : {1.0, 2.0}) {
      for (double sense : {1.0, -1.0}) {
        Loop l;
        l.centre = c, l.a = l.b = kSmallRadius, l.laps = sense * laps;
        shapes.push_back({"centroid loop", l});
      }
    }
  }
  for (double dx : {-1.0, 1.0}) {
    for (double dy : {-1.0, 1.0}) {
      for (double sense : {1.0, -1.0}) {
        Loop l;
        l.centre = Eigen::Vector2d(dx < 0 ? 0.5 : kPi - 0.5, dy < 0 ? kPi + 0.5 : 2 * kPi - 0.5);
        l.a = l.b = kSmallRadius, l.laps = sense;
        shapes.push_back({"corner loop", l});
      }
    }
  }
  return shapes;
}

// Loops along each face.
std::vector<Shape> FaceLoops() {
  std::vector<Shape> shapes;
  for (int face = 0; face < 4; ++face) {
    for (double sense : {1.0, -1.0}) {
      Loop l;
      const bool across_theta1 = face < 2;  // faces θ1 = 0, π: the loop runs along θ2
      const double side = face % 2 == 0 ? -1.0 : 1.0;
      l.centre =
          kCentre + 0.9 * side * (across_theta1 ? Eigen::Vector2d(1, 0) : Eigen::Vector2d(0, 1));
      l.a = 1.0, l.b = 0.35, l.tilt = across_theta1 ? kPi / 2 : 0.0, l.laps = sense;
      shapes.push_back({"face loop", l});
    }
  }
  return shapes;
}

void AddUnconstrained(StartList& list, const Setting& s, const UnconstrainedPaths& from) {
  constexpr int kCandidates = 4, kExtremals = 2;
  for (int i = 0; i < std::min<int>(kCandidates, int(from.candidates.size())); ++i) {
    Eigen::MatrixXd theta = ResampleLegPath(from.candidates[i].second, s.intervals);
    for (Eigen::Index k = 0; k < theta.cols(); ++k) theta.col(k) = Inside(theta.col(k));
    list.AddPath(2, "unconstrained candidate clipped: " + from.candidates[i].first, theta);
  }
  for (int i = 0; i < std::min<int>(kExtremals, int(from.extremals.size())); ++i) {
    Eigen::MatrixXd theta = ResampleLegPath(from.extremals[i].second, s.intervals);
    const double reach = CentreOnTheBox(s.legs, theta);
    const double scale = reach > 0.0 ? std::min(1.0, (kPi / 2 - 2 * kMargin) / reach) : 1.0;
    for (Eigen::Index k = 0; k < theta.cols(); ++k) {
      theta.col(k) = Inside(kCentre + scale * (theta.col(k) - kCentre));
    }
    list.AddPath(2, fmt::format("unconstrained extremal {} shrunk by {:.2f}", i, scale), theta);
  }
}

void AddShapes(StartList& list, int tier, const std::vector<Shape>& shapes, Variant v) {
  for (const Shape& shape : shapes) list.AddLoop(tier, shape.kind, shape.loop, v);
}

void AddRandom(StartList& list, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // Draws sequenced one per statement: the order of evaluation inside one expression differs
  // between compilers.
  while (!list.full()) {
    Loop l;
    const double dx = 1.2 * unit(rng) - 0.6;
    const double dy = 1.2 * unit(rng) - 0.6;
    l.centre = kCentre + Eigen::Vector2d(dx, dy);
    l.a = 0.25 + 0.95 * unit(rng);
    l.b = l.a * (0.3 + 0.7 * unit(rng));
    l.tilt = kPi * unit(rng);
    const double laps = 1 + std::floor(4 * unit(rng));
    l.laps = unit(rng) < 0.5 ? laps : -laps;
    Variant v;
    v.phase = 2 * kPi * unit(rng);
    v.aimed = list.aims() && unit(rng) < 0.5;
    list.AddLoop(4, "random loop", l, v);
  }
}

}  // namespace

double CentreOnTheBox(const LegConditions legs[2], Eigen::MatrixXd& theta) {
  double reach = 0.0;
  for (int leg = 0; leg < 2; ++leg) {
    if (!legs[leg].start_fixed && !legs[leg].end_fixed) {
      const double turns = std::round((theta.row(leg).mean() - kCentre[leg]) / (2 * kPi));
      theta.row(leg).array() -= 2 * kPi * turns;
    }
    reach = std::max(reach, (theta.row(leg).array() - kCentre[leg]).abs().maxCoeff());
  }
  return reach;
}

std::vector<BoxStart> BoxStarts(const ShootingProblem& problem, int intervals,
                                const UnconstrainedPaths& unconstrained, unsigned seed, int count) {
  const Setting setting = SettingOf(problem, intervals);
  StartList list(setting, count);
  const Variant plain, aimed{0.0, true}, far_side{kPi, false};
  AddShapes(list, 0, CentreLoops(), plain);
  AddShapes(list, 1, OffCentreLoops(), plain);
  AddUnconstrained(list, setting, unconstrained);
  if (list.aims()) AddShapes(list, 2, CentreLoops(), aimed);
  AddShapes(list, 3, FaceLoops(), plain);
  AddShapes(list, 3, CentreLoops(), far_side);
  AddShapes(list, 3, OffCentreLoops(), far_side);
  if (list.aims()) AddShapes(list, 3, OffCentreLoops(), aimed);
  AddRandom(list, seed);
  return list.Take();
}

}  // namespace nauplius::shooting
