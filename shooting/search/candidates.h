// Candidate leg motions for the global search (docs/methods.md §M6, "Candidates"): paths in
// the θ-plane that satisfy the BC's θ equations exactly and cover the topologies an optimal
// stroke can have, in priority order:
//   tier 0: a seed-independent cover — loops around centres spread over ψ = θ1 − θ2 (legs on
//           opposite sides, crossing, together), one and two laps, both senses, two sizes, for
//           periodic legs; diagonal sweeps and straight motions in several directions from
//           centres spread over ψ for open legs;
//   tier 1: seed-independent variations — ellipses along and across the diagonal, three laps,
//           figure-eights, intermediate centres, larger sizes; lines with loops;
//   tier 2: seeded random draws (centre anywhere on the torus, 1–4 laps, any size, phase).
// With the leg box imposed, every candidate starts inside the box and loops are sized to it.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "nauplius/core/stop_token.h"
#include "nauplius/shooting/problem/shooting_problem.h"

namespace nauplius::shooting {

struct LegMotion {
  std::string label;  // readable description ("2-lap loop +, psi -180 deg, r 1.2")
  int tier = 0;
  Eigen::MatrixXd theta;  // 2 × (intervals + 1) on an equal grid over [0, T]
  double phi0 = 0.0;      // φ(0) guess
};

// Sizes of the tiers (the first `count` motions are taken from tier 0, 1, 2 in order).
int CandidateTierSize(const ShootingProblem& problem, int tier, bool box);

// A leg path (2 × (m+1) angles on an equal grid over [0, T]) linearly interpolated onto
// `intervals` + 1 equal times: to solve a coarse direct path again on a finer grid.
Eigen::MatrixXd ResampleLegPath(const Eigen::MatrixXd& theta, int intervals);

// `count` candidates for `problem`, the same for the same seed (tiers 0 and 1 do not depend
// on it). intervals: grid of the direct stage.
// Generation stops early (fewer motions) once `stop` is requested: building 10⁵ candidates
// takes seconds, and a deadline covers the whole run.
std::vector<LegMotion> CandidateLegMotions(const ShootingProblem& problem, int count, unsigned seed,
                                           int intervals, bool box = false,
                                           const core::StopToken& stop = {});

}  // namespace nauplius::shooting
