// The number of shooting segments for a start of energy E (docs/methods.md §M6): more for
// faster extremals, so that the flow over one segment stays well conditioned.
#pragma once

namespace nauplius::shooting {

inline constexpr int kMaxAutoSegments = 200;
// ⌈1.2 √(E T)⌉ clamped to [minimum, max(minimum, kMaxAutoSegments)].
int SegmentsForEnergy(double energy, double horizon, int minimum);

}  // namespace nauplius::shooting
