#include "nauplius/shooting/search/canonical_frame.h"

#include <cmath>

#include "nauplius/shooting/problem/symmetries.h"

namespace nauplius::shooting {

std::optional<CanonicalFrame> CanonicalFrameOf(const ShootingProblem& problem) {
  int end_x = -1, end_y = -1;
  double x = 0.0, y = 0.0;
  for (std::size_t j = 0; j < problem.bc.equations().size(); ++j) {
    const BoundaryEquation& e = problem.bc.equations()[j];
    const bool start_only = e.at_start != 0.0 && e.at_end == 0.0;
    const bool end_only = e.at_end != 0.0 && e.at_start == 0.0;
    if (e.component == 2 && !(e.at_start == -e.at_end)) return std::nullopt;  // φ fixed
    if (e.component > 1) continue;
    if (start_only && e.value == 0.0) continue;  // x(0) = 0, y(0) = 0
    if (!end_only) return std::nullopt;
    (e.component == 0 ? end_x : end_y) = static_cast<int>(j);
    (e.component == 0 ? x : y) = e.value / e.at_end;
  }
  if (end_x < 0 || end_y < 0 || (x == 0.0 && y == 0.0)) return std::nullopt;
  CanonicalFrame frame{std::atan2(y, x), problem};
  const BoundaryEquation& ex = problem.bc.equations()[std::size_t(end_x)];
  const BoundaryEquation& ey = problem.bc.equations()[std::size_t(end_y)];
  frame.problem.bc.SetValue(end_x, std::hypot(x, y) * ex.at_end);
  frame.problem.bc.SetValue(end_y, 0.0 * ey.at_end);
  return frame;
}

Extremal RotatedExtremal(const Extremal& e, double angle, const ShootingProblem& problem,
                         const VerificationOptions& verification, bool cut_short) {
  if (e.nodes.cols() == 0) return e;
  Extremal out = e;
  const Symmetry rotation{0.0, 1.0};
  ApplySymmetry(rotation, angle, out.nodes);
  for (auto& state : out.verification.states) {
    Nodes one = state;
    ApplySymmetry(rotation, angle, one);
    state = one.col(0);
  }
  if (cut_short) return out;
  ShootingProblem sized = problem;
  sized.segments = e.structure.total_segments();
  out.verification = VerifyExtremal(sized, e.structure, out.nodes, verification);
  return out;
}

}  // namespace nauplius::shooting
