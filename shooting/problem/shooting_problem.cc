#include "nauplius/shooting/problem/shooting_problem.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "nauplius/core/swimmer_model.h"
#include "nauplius/hamiltonian/normal_flow.h"

namespace nauplius::shooting {

void ShootingProblem::Validate() const {
  if (!(horizon > 0.0) || !std::isfinite(horizon)) {
    throw std::invalid_argument("the horizon T must be a positive number");
  }
  if (segments < 1) throw std::invalid_argument("--nodes (segments) must be at least 1");
}

Eigen::Matrix<double, 10, 1> ResidualScales(const Nodes& nodes) {
  Eigen::Matrix<double, 10, 1> scales;
  for (int i = 0; i < 10; ++i) scales[i] = std::max(1.0, nodes.row(i).cwiseAbs().maxCoeff());
  return scales;
}

Eigen::Matrix<double, 10, 1> BoundaryRowScales(const BoundarySystem& system,
                                               const Eigen::Matrix<double, 10, 1>& scales) {
  Eigen::Matrix<double, 10, 1> rows;
  for (int r = 0; r < 10; ++r) {
    rows[r] = 1.0;
    for (int j = 0; j < 10; ++j) {
      if (system.start(r, j) != 0.0 || system.end(r, j) != 0.0)
        rows[r] = std::max(rows[r], scales[j]);
    }
  }
  return rows;
}

namespace {
hamiltonian::NormalFlow GuessFlow() {
  hamiltonian::FlowOptions options;
  options.integrator.rtol = 1e-10;
  return hamiltonian::NormalFlow(core::SwimmerModel{2}, options);
}
}  // namespace

Nodes NodesFromInitialState(const ShootingProblem& problem,
                            const Eigen::Matrix<double, 10, 1>& z0) {
  return NodesFromTrajectory(problem, {0.0}, {z0}, true);
}

Nodes NodesFromTrajectory(const ShootingProblem& problem, const std::vector<double>& times,
                          const std::vector<Eigen::Matrix<double, 10, 1>>& states, bool propagate) {
  problem.Validate();
  if (times.empty() || times.size() != states.size()) {
    throw std::invalid_argument("guess trajectory needs matching times and states");
  }
  if (std::abs(times.front()) > 1e-12) {
    throw std::invalid_argument(
        fmt::format("guess trajectory must start at t = 0, starts at {:g}", times.front()));
  }
  for (std::size_t i = 1; i < times.size(); ++i) {
    if (!(times[i] > times[i - 1])) {
      throw std::invalid_argument(
          fmt::format("guess trajectory times must increase (row {})", i + 1));
    }
  }
  if (!propagate && times.back() < problem.horizon * (1 - 1e-12)) {
    throw std::invalid_argument(fmt::format("guess trajectory ends at t = {:g}, before T = {:g}",
                                            times.back(), problem.horizon));
  }
  for (const auto& s : states) {
    if (!s.allFinite()) throw std::invalid_argument("guess trajectory has a non-finite value");
  }
  hamiltonian::NormalFlow flow = GuessFlow();
  Nodes nodes(10, problem.segments + 1);
  for (int k = 0; k <= problem.segments; ++k) {
    const double t = problem.node_time(k);
    std::size_t i = 0;
    while (i + 1 < times.size() && times[i + 1] <= t) ++i;
    if (propagate) {
      Eigen::VectorXd z = states[i];
      const hamiltonian::IntegrationStatus status = flow.Propagate(times[i], t, z);
      if (!status.ok()) {
        throw std::invalid_argument(
            fmt::format("integrating the guess from t = {:g} to node t = {:g} failed: {}", times[i],
                        t, status.message));
      }
      nodes.col(k) = z;
    } else if (i + 1 < times.size()) {
      const double w = (t - times[i]) / (times[i + 1] - times[i]);
      nodes.col(k) = (1 - w) * states[i] + w * states[i + 1];
    } else {
      nodes.col(k) = states[i];
    }
  }
  return nodes;
}

std::vector<Symmetry> ContinuousSymmetries(const BoundaryConditions& bc) {
  // Constraints on (c, τ): rows of a 3×2 system; the symmetries are its null space.
  std::vector<Eigen::Vector2d> rows;
  if (!bc.phi_shift_invariant()) rows.emplace_back(1.0, 1.0);
  if (!bc.theta_shift_invariant()) rows.emplace_back(1.0, 0.0);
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

Gauges ChooseGauges(const BoundaryConditions& bc) {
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
  const std::vector<Symmetry> symmetries = ContinuousSymmetries(bc);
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
  gauges.time_shift_phase = bc.has_time_shift_symmetry();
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

void ApplyBoxShift(const BoxShift& shift, Nodes& nodes) {
  ApplySymmetry(shift.symmetry, 1.0, nodes);
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  for (Eigen::Index k = 0; k < nodes.cols(); ++k) {
    nodes(core::ThetaIndex(0), k) += kTwoPi * shift.turns[0];
    nodes(core::ThetaIndex(1), k) += kTwoPi * shift.turns[1];
  }
}

}  // namespace nauplius::shooting
