#include "nauplius/shooting/solver/verification.h"

#include <fmt/format.h>

#include <cmath>

#include "nauplius/core/leg_box.h"
#include "nauplius/hamiltonian/normal_flow.h"
#include "nauplius/shooting/solver/multiple_shooting.h"

namespace nauplius::shooting {

namespace {

using Vector10 = Eigen::Matrix<double, 10, 1>;

hamiltonian::OutputRequest Samples(const ShootingProblem& problem, int k, int count) {
  hamiltonian::OutputRequest output;
  const double t0 = problem.node_time(k), t1 = problem.node_time(k + 1);
  for (int j = 0; j <= count; ++j)
    output.times.push_back(j == count ? t1 : t0 + (t1 - t0) * j / count);
  return output;
}

}  // namespace

std::vector<Eigen::Vector2d> SampleLegAngles(const ShootingProblem& problem, const Nodes& nodes,
                                             int samples_per_segment) {
  hamiltonian::FlowOptions flow_options;
  flow_options.integrator.rtol = kShootingRtol;
  flow_options.integrator.atol = kShootingAtol;
  hamiltonian::NormalFlow flow(core::SwimmerModel{2}, flow_options);
  std::vector<Eigen::Vector2d> samples;
  for (int k = 0; k < problem.segments; ++k) {
    Vector10 z = nodes.col(k);
    hamiltonian::OutputRequest output = Samples(problem, k, samples_per_segment);
    output.every_step = true;
    output.observer = [&](double, const double* y) { samples.emplace_back(y[3], y[4]); };
    flow.Trace(problem.node_time(k), problem.node_time(k + 1), z.data(), output);
  }
  return samples;
}

Verification VerifyExtremal(const ShootingProblem& problem, const Nodes& nodes,
                            const VerificationOptions& options) {
  problem.Validate();
  Verification v;
  const int segments = problem.segments;
  hamiltonian::FlowOptions flow_options;
  flow_options.integrator.rtol = options.rtol;
  flow_options.integrator.atol = options.atol;
  hamiltonian::NormalFlow flow(core::SwimmerModel{2}, flow_options);
  const auto& h = flow.hamiltonian();
  const Vector10 scales = ResidualScales(nodes);
  v.hamiltonian = h.Value(nodes.col(0).data());
  const double h_scale = std::max(std::abs(v.hamiltonian), 1e-12);

  auto note = [&](double value, double& slot, const std::string& label) {
    slot = std::max(slot, value);
    if (value >= v.residual) {
      v.residual = value;
      v.worst_equation = label;
    }
  };

  v.integrated = true;
  Vector10 end = nodes.col(segments);
  for (int k = 0; k < segments; ++k) {
    Vector10 z = nodes.col(k);
    double energy = 0.0;
    hamiltonian::OutputRequest output = Samples(problem, k, options.samples_per_segment);
    output.every_step = true;
    output.observer = [&](double t, const double* y) {
      v.hamiltonian_drift =
          std::max(v.hamiltonian_drift, std::abs(h.Value(y) - v.hamiltonian) / h_scale);
      v.box_violation =
          std::max(v.box_violation, core::LegBoxDistance(Eigen::Vector2d(y[3], y[4])));
      v.times.push_back(t);
      v.states.emplace_back(Eigen::Map<const Vector10>(y));
    };
    const hamiltonian::IntegrationStatus status =
        flow.Trace(problem.node_time(k), problem.node_time(k + 1), z.data(), output, &energy);
    if (!status.ok()) {
      v.integrated = false;
      v.message =
          fmt::format("segment {} failed at t = {:.6g}: {}", k, status.t_reached, status.message);
      break;
    }
    v.energy_quadrature += energy;
    // Continuity (the last segment's end is the solution's z(T)).
    for (int i = 0; i < 10; ++i) {
      note(std::abs(nodes(i, k + 1) - z[i]) / scales[i], v.continuity_residual,
           fmt::format("continuity of z{} at t{}", i + 1, k + 1));
    }
  }
  if (v.integrated) {
    const BoundarySystem system = problem.bc.System();
    const Vector10 r = system.start * Vector10(nodes.col(0)) + system.end * end - system.rhs;
    const Vector10 row_scales = BoundaryRowScales(system, scales);
    for (int row = 0; row < 10; ++row) {
      note(std::abs(r[row]) / row_scales[row],
           system.transversality[row] ? v.transversality_residual : v.boundary_residual,
           system.labels[row]);
    }
  } else {
    v.residual = std::numeric_limits<double>::infinity();
  }
  v.energy = 2.0 * v.hamiltonian * problem.horizon;
  const double energy_gap =
      std::abs(v.energy_quadrature - v.energy) / std::max(std::abs(v.energy), 1e-12);

  if (!v.integrated) v.unmet.push_back("re-integration failed: " + v.message);
  if (!(v.residual <= kVerifiedResidual)) {
    v.unmet.push_back(fmt::format("residual {:.2e} > {:.0e} ({})", v.residual, kVerifiedResidual,
                                  v.worst_equation));
  }
  if (!(v.hamiltonian_drift <= kVerifiedHamiltonianDrift)) {
    v.unmet.push_back(
        fmt::format("H drift {:.2e} > {:.0e}", v.hamiltonian_drift, kVerifiedHamiltonianDrift));
  }
  if (!(energy_gap <= kVerifiedEnergyAgreement)) {
    v.unmet.push_back(fmt::format("energy by quadrature differs from 2HT by {:.2e}", energy_gap));
  }
  if (options.require_box && !(v.box_violation <= kBoxTolerance)) {
    v.unmet.push_back(fmt::format("leaves the leg box by {:.3g}", v.box_violation));
  }
  v.converged = v.unmet.empty();
  return v;
}

}  // namespace nauplius::shooting
