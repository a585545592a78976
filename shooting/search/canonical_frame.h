// The canonical frame of a problem that rotations of the plane map onto itself but for its
// target (docs/methods.md §M6, "Equivalent problems"): x(0) = y(0) = 0, x(T) and y(T) fixed,
// φ only coupled (φ(T) = φ(0) + c) or free. Then R^α (φ += α, (x, y) and (p_x, p_y) rotated by
// α; docs/model.md (2.6)) maps the extremals of the target rotated onto the positive x axis to
// those of the problem, so equivalent problems are solved once: by the global search and by
// the atlas (atlas.h), which solves each distance once.
#pragma once

#include <optional>

#include "nauplius/shooting/solver/extremal.h"

namespace nauplius::shooting {

struct CanonicalFrame {
  double angle = 0.0;       // α = atan2(y(T), x(T))
  ShootingProblem problem;  // the target moved to (|(x(T), y(T))|, 0)
};

// The frame, or nullopt when the BCs do not have this form or the target is the origin. Images
// that are exact in floating point (mirror images, sign changes, swapped components) get the
// same canonical problem bit for bit.
std::optional<CanonicalFrame> CanonicalFrameOf(const ShootingProblem& problem);

// An extremal of the canonical problem moved by R^angle (an exact symmetry: nodes and the
// verification's trajectory alike), then verified again on `problem` itself — unless
// `cut_short` (a deadline passed), when the moved verification stands.
Extremal RotatedExtremal(const Extremal& e, double angle, const ShootingProblem& problem,
                         const VerificationOptions& verification, bool cut_short);

}  // namespace nauplius::shooting
