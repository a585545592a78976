#include "nauplius/shooting/search/segments_for_energy.h"

#include <algorithm>
#include <cmath>

namespace nauplius::shooting {

int SegmentsForEnergy(double energy, double horizon, int minimum) {
  // The path length in (θ, u) grows like √(E·T); 1.2 segments per unit kept the elastica
  // (E ≈ 45, 20 segments) and far strokes (E ≈ 145: 36; E ≈ 300: 52) well conditioned.
  const int wanted = static_cast<int>(std::ceil(1.2 * std::sqrt(std::max(energy, 0.0) * horizon)));
  return std::clamp(wanted, minimum, std::max(minimum, kMaxAutoSegments));
}

}  // namespace nauplius::shooting
