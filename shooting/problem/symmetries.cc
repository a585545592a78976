#include "nauplius/shooting/problem/symmetries.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "nauplius/core/leg_box.h"
#include "nauplius/core/swimmer_model.h"

namespace nauplius::shooting {

std::vector<Symmetry> ContinuousSymmetries(const BoundaryConditions& bc, bool theta_pinned) {
  // Constraints on (c, τ): rows of a 3×2 system; the symmetries are its null space.
  std::vector<Eigen::Vector2d> rows;
  if (!bc.phi_shift_invariant()) rows.emplace_back(1.0, 1.0);
  if (!bc.theta_shift_invariant() || theta_pinned) rows.emplace_back(1.0, 0.0);
  if (!bc.plane_rotation_invariant()) rows.emplace_back(0.0, 1.0);
  std::vector<Symmetry> basis;
  if (rows.empty()) {
    basis.push_back({1.0, 0.0});
    basis.push_back({0.0, 1.0});
    return basis;
  }
  Eigen::MatrixXd m(rows.size(), 2);
  for (std::size_t i = 0; i < rows.size(); ++i) m.row(Eigen::Index(i)) = rows[i].transpose();
  Eigen::FullPivLU<Eigen::MatrixXd> lu(m);
  const Eigen::MatrixXd kernel = lu.kernel();
  if (lu.rank() == 1) {
    Eigen::Vector2d v = kernel.col(0);
    v /= v.cwiseAbs().maxCoeff();
    basis.push_back({v[0], v[1]});
  }
  return basis;
}

void ApplySymmetry(const Symmetry& s, double amount, Nodes& nodes) {
  const double c = s.body_label * amount, tau = s.rotation * amount;
  const Eigen::Matrix2d r = Eigen::Rotation2Dd(tau).toRotationMatrix();
  for (Eigen::Index k = 0; k < nodes.cols(); ++k) {
    nodes(core::kPhi, k) += c + tau;
    nodes(core::ThetaIndex(0), k) -= c;
    nodes(core::ThetaIndex(1), k) -= c;
    if (tau != 0.0) {
      nodes.block<2, 1>(0, k) = r * nodes.block<2, 1>(0, k).eval();
      nodes.block<2, 1>(5, k) = r * nodes.block<2, 1>(5, k).eval();
    }
  }
}

Gauges ChooseGauges(const BoundaryConditions& bc, bool theta_pinned, bool time_shift_broken) {
  Gauges gauges;
  // Values fixed by the BC are held (their equations then hold exactly).
  std::vector<bool> held(10, false);
  for (int c = 0; c < kComponents; ++c) {
    if (bc.fixed_at_start(c)) {
      gauges.held.push_back(c);
      gauges.why.push_back(std::string(ComponentName(c)) + "(0) fixed by the boundary conditions");
      held[c] = true;
    }
  }
  // Each symmetry moves (φ, θ1, θ2)(0) by (c + τ, −c, −c); hold components until the held
  // ones see every symmetry direction (a nonsingular minor of the generators).
  const std::vector<Symmetry> symmetries = ContinuousSymmetries(bc, theta_pinned);
  Eigen::MatrixXd generators(3, symmetries.size());
  for (std::size_t j = 0; j < symmetries.size(); ++j) {
    const Symmetry& s = symmetries[j];
    generators.col(Eigen::Index(j)) << s.body_label + s.rotation, -s.body_label, -s.body_label;
  }
  std::vector<int> chosen;
  for (int index = 0; index < 3 && chosen.size() < symmetries.size(); ++index) {
    if (held[2 + index]) continue;
    std::vector<int> trial = chosen;
    trial.push_back(index);
    Eigen::MatrixXd minor(trial.size(), symmetries.size());
    for (std::size_t r = 0; r < trial.size(); ++r)
      minor.row(Eigen::Index(r)) = generators.row(trial[r]);
    if (Eigen::FullPivLU<Eigen::MatrixXd>(minor).rank() == static_cast<int>(trial.size())) {
      chosen.push_back(index);
    }
  }
  for (int index : chosen) {
    gauges.held.push_back(2 + index);
    gauges.symmetry_held.push_back(2 + index);
    gauges.why.push_back(std::string(ComponentName(2 + index)) +
                         "(0) held: gauge of a continuous symmetry (body-label shift / rotation)");
  }
  gauges.time_shift_phase = bc.has_time_shift_symmetry() && !time_shift_broken;
  return gauges;
}

void ApplyFixedStartValues(const BoundaryConditions& bc, Nodes& nodes) {
  for (const auto& e : bc.equations()) {
    if (e.at_start != 0.0 && e.at_end == 0.0) nodes(e.component, 0) = e.value / e.at_start;
  }
}

BoxShift FitToBox(const BoundaryConditions& bc, const std::vector<Eigen::Vector2d>& theta_samples) {
  BoxShift best;
  if (theta_samples.empty()) return best;
  // A symmetry that shifts θ: prefer pure body-label (no rotation of the plane).
  Symmetry shift_theta;
  bool can_shift = false;
  for (const Symmetry& s : ContinuousSymmetries(bc)) {
    if (s.body_label != 0.0 &&
        (!can_shift || std::abs(s.rotation) < std::abs(shift_theta.rotation))) {
      shift_theta = {1.0, s.rotation / s.body_label};
      can_shift = true;
    }
  }
  double m[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  double M[2] = {-m[0], -m[1]};
  for (const auto& t : theta_samples) {
    for (int i = 0; i < 2; ++i) {
      m[i] = std::min(m[i], t[i]);
      M[i] = std::max(M[i], t[i]);
    }
  }
  const bool turnable[2] = {!bc.fixed_at_start(3) && !bc.fixed_at_end(3),
                            !bc.fixed_at_start(4) && !bc.fixed_at_end(4)};
  constexpr double kPi = std::numbers::pi;
  // Leg i must lie in [lo_i, hi_i] = [0, π] or [π, 2π] after θ_i ↦ θ_i + 2πk_i − c.
  const double lo[2] = {0.0, kPi}, hi[2] = {kPi, 2 * kPi};
  double best_score = std::numeric_limits<double>::infinity();
  for (int k1 = -4; k1 <= 4; ++k1) {
    if (k1 != 0 && !turnable[0]) continue;
    for (int k2 = -4; k2 <= 4; ++k2) {
      if (k2 != 0 && !turnable[1]) continue;
      const int k[2] = {k1, k2};
      // Admissible c: c ≥ M_i + 2πk_i − hi_i and c ≤ m_i + 2πk_i − lo_i for both legs.
      double c_low = -std::numeric_limits<double>::infinity();
      double c_high = std::numeric_limits<double>::infinity();
      for (int i = 0; i < 2; ++i) {
        c_low = std::max(c_low, M[i] + 2 * kPi * k[i] - hi[i]);
        c_high = std::min(c_high, m[i] + 2 * kPi * k[i] - lo[i]);
      }
      // The middle of the admissible (or least-violating) interval; without a θ-shifting
      // symmetry c = 0 must do.
      const double c = can_shift ? 0.5 * (c_low + c_high) : 0.0;
      const double gap = can_shift ? c_low - c_high : std::max(c_low, -c_high);
      const double score = gap + 1e-9 * (std::abs(k1) + std::abs(k2));
      if (score < best_score) {
        best_score = score;
        best.symmetry = {can_shift ? c : 0.0, can_shift ? c * shift_theta.rotation : 0.0};
        best.turns[0] = k1;
        best.turns[1] = k2;
      }
    }
  }
  return best;
}

double BoxDistanceAfter(const BoxShift& shift, const std::vector<Eigen::Vector2d>& theta_samples) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double worst = 0.0;
  for (const auto& t : theta_samples) {
    const Eigen::Vector2d moved(t[0] - shift.symmetry.body_label + kTwoPi * shift.turns[0],
                                t[1] - shift.symmetry.body_label + kTwoPi * shift.turns[1]);
    worst = std::max(worst, core::LegBoxDistance(moved));
  }
  return worst;
}

void ApplyBoxShift(const BoxShift& shift, Nodes& nodes) {
  ApplySymmetry(shift.symmetry, 1.0, nodes);
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  for (Eigen::Index k = 0; k < nodes.cols(); ++k) {
    nodes(core::ThetaIndex(0), k) += kTwoPi * shift.turns[0];
    nodes(core::ThetaIndex(1), k) += kTwoPi * shift.turns[1];
  }
}

}  // namespace nauplius::shooting
