#include "nauplius/shooting/search/leg_conditions.h"

#include <cmath>
#include <numbers>

namespace nauplius::shooting {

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

bool LegsPeriodic(const LegConditions legs[2]) {
  for (int i = 0; i < 2; ++i) {
    const double turns = legs[i].offset / (2 * std::numbers::pi);
    if (!legs[i].coupled || std::abs(turns - std::round(turns)) >= 1e-12) return false;
  }
  return true;
}

std::optional<Eigen::Vector2d> TargetDisplacementOf(const BoundaryConditions& bc) {
  Eigen::Vector2d start = Eigen::Vector2d::Zero(), end = Eigen::Vector2d::Zero();
  int fixed = 0;
  for (const auto& e : bc.equations()) {
    if (e.component > 1) continue;
    if (e.at_start != 0.0 && e.at_end == 0.0) {
      start[e.component] = e.value / e.at_start;
      ++fixed;
    } else if (e.at_end != 0.0 && e.at_start == 0.0) {
      end[e.component] = e.value / e.at_end;
      ++fixed;
    }
  }
  if (fixed != 4) return std::nullopt;
  return Eigen::Vector2d(end - start);
}

}  // namespace nauplius::shooting
