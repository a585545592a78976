// Seeded candidate leg motions for the global search (the cold start of MODEL.md §8
// problems): closed loops in the θ-plane (ellipses of various sizes, orientations, phases,
// one to three laps, both directions) for periodic legs, and straight or looping motions
// between start and end angles — including diagonal sweeps θ2 = θ1 + π with both legs
// together, the rotation motion of §7 — otherwise. Every candidate satisfies the BC's
// equations on θ exactly; the direct method then handles the rest.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "nauplius/shooting/problem/shooting_problem.h"

namespace nauplius::shooting {

struct LegMotion {
  std::string label;      // readable description ("2-lap loop, +, 45°")
  Eigen::MatrixXd theta;  // 2 × (intervals + 1) on an equal grid over [0, T]
  double phi0 = 0.0;      // φ(0) guess
};

// `count` candidates for `problem`, the same for the same seed. The first few cycle through
// the structured types (so small counts still cover them); the rest are random draws.
std::vector<LegMotion> CandidateLegMotions(const ShootingProblem& problem, int count, unsigned seed,
                                           int intervals);

}  // namespace nauplius::shooting
