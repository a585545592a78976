// Starts of the box search (docs/box.md B10): leg paths strictly inside the box
// 0 ≤ θ1 ≤ π ≤ θ2 ≤ 2π that satisfy the BC's θ equations and cover the topologies a
// constrained optimum takes, in priority order:
//   tier 0: loops about the box centre, 1–3 laps in both senses, two radii;
//   tier 1: tilted ellipses and figure-eights along and across the diagonal, small loops about
//           the centroids of the triangles θ2 ≷ θ1 + π and near each corner;
//   tier 2: the unconstrained search's candidate motions clipped into the box and its lowest
//           extremals shrunk about the box centre until they fit; where φ(0) is free, the
//           centre loops again with φ(0) aimed at the target;
//   tier 3: loops along each face, and the loops of tiers 0–1 begun on the far side (the
//           stroke's phase) or aimed;
//   tier 4: seeded random loops (centre, size, tilt, aspect, 1–4 laps, phase, aim).
// Open legs get the same loops with the drift their end conditions ask for; a fixed start angle
// moves each loop to pass through it. φ(0) is the BC's value, else 0 unless aimed.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "nauplius/shooting/problem/shooting_problem.h"
#include "nauplius/shooting/search/leg_conditions.h"

namespace nauplius::shooting {

struct BoxStart {
  std::string label;
  int tier = 0;
  Eigen::MatrixXd theta;  // 2 × (intervals + 1) on an equal grid over [0, T]
  double phi0 = 0.0;      // φ(0) guess
  // Solved with the interior point's monotone barrier update (DirectOptions::monotone_barrier):
  // the starts of each tier alternate between the two updates, whose paths from one start end
  // in different local solutions about as often as not.
  bool monotone_barrier = false;
};

// What the unconstrained search found, for tier 1: leg paths on any equal grid over [0, T]
// (resampled here), lowest energy first.
struct UnconstrainedPaths {
  std::vector<std::pair<std::string, Eigen::MatrixXd>> candidates;  // direct solutions
  std::vector<std::pair<std::string, Eigen::MatrixXd>> extremals;   // verified, outside the box
  std::vector<double> extremal_phi0;                                // their φ(0)
};

// Each leg that `legs` leave free at both ends moved by whole turns so that its mean lies
// nearest the box centre (π/2, 3π/2); returns the largest distance of a leg angle from it.
double CentreOnTheBox(const LegConditions legs[2], Eigen::MatrixXd& theta);

// At most `count` starts on `intervals` intervals, the same for the same seed (tiers 0–2 do not
// depend on it).
std::vector<BoxStart> BoxStarts(const ShootingProblem& problem, int intervals,
                                const UnconstrainedPaths& unconstrained, unsigned seed, int count);

}  // namespace nauplius::shooting
