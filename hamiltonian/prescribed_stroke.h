// Swimming with prescribed leg motions (docs/model.md §2, §7): dq/dt = Σ u_i F_i(q) for a
// piecewise-linear leg path θ(t), so u is constant on each piece. Each piece is integrated
// separately (breakpoints honoured exactly); the energy ∫|u|² is exact for such paths.
#pragma once

#include <Eigen/Core>
#include <functional>

#include "nauplius/core/swimmer_model.h"
#include "nauplius/hamiltonian/ode_solver.h"

namespace nauplius::hamiltonian {

// Breakpoints t_0 < t_1 < … and leg angles there (rows = breakpoints, columns = legs).
struct LegPath {
  Eigen::VectorXd times;
  Eigen::MatrixXd angles;
};

// Throws std::invalid_argument (naming the row) unless there are ≥ 2 breakpoints, times are
// strictly increasing and every value is finite.
void ValidateLegPath(const LegPath& path);

// The paper's triangle stroke (docs/model.md §7): (θ1, θ2) = (0, π) → (π, 2π) → (0, 2π) → (0, π)
// at t = 0, π, 3π/2, 2π.
LegPath TriangleStroke();

struct StrokeResult {
  IntegrationStatus status;
  Eigen::VectorXd q_final;           // (x, y, φ, θ) at the last breakpoint
  double energy = 0.0;               // Σ |u_k|² Δt_k
  double net_rotation = 0.0;         // φ(T) − φ(0)
  Eigen::Vector2d net_displacement;  // (x, y)(T) − (x, y)(0)
};

// Integrates from body pose (x, y, φ) = pose0 along `path`. `observer`, if set, receives
// (t, q, u) at `samples_per_piece` + 1 equally spaced times on every piece (including both
// ends). Throws std::invalid_argument for an invalid path or model/path leg-count mismatch.
StrokeResult SimulateStroke(
    const core::SwimmerModel& model, const LegPath& path, const Eigen::Vector3d& pose0,
    const IntegratorOptions& options = {}, int samples_per_piece = 0,
    const std::function<void(double t, const double* q, const double* u)>& observer = {});

}  // namespace nauplius::hamiltonian
