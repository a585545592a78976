#include "nauplius/shooting/solver/verification.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "nauplius/core/errors.h"
#include "nauplius/core/leg_box.h"
#include "nauplius/core/thread_pool.h"
#include "nauplius/hamiltonian/normal_flow.h"
#include "nauplius/shooting/solver/multiple_shooting.h"
#include "nauplius/shooting/solver/shooting_system.h"

namespace nauplius::shooting {

namespace {

using Vector10 = Eigen::Matrix<double, 10, 1>;

hamiltonian::OutputRequest Samples(double t0, double t1, int count) {
  hamiltonian::OutputRequest output;
  for (int j = 0; j <= count; ++j)
    output.times.push_back(j == count ? t1 : t0 + (t1 - t0) * j / count);
  return output;
}

// On a boundary arc the integrated p_θ of the resting leg is a slave variable (docs/box.md
// eq. B5); its true value makes P_i = 0.
Vector10 WithTrueCostate(const Vector10& z, const Arc& arc) {
  if (arc.kind != ArcKind::kBoundary) return z;
  Vector10 corrected = z;
  corrected[5 + 3 + arc.face.leg] -= LegMomentum(z, arc.face.leg);
  return corrected;
}

// η = s·⟨∇P_i, f_b⟩ at a state with P_i = 0 (eq. B3).
double BoundaryMultiplier(const hamiltonian::NormalHamiltonian& boundary_h, const Vector10& z,
                          const Face& face) {
  double gradient[10];
  LegMomentum(z, face.leg, gradient);
  Vector10 f;
  boundary_h.VectorField(z.data(), f.data());
  return face.inward() * Eigen::Map<const Vector10>(gradient).dot(f);
}

// Everything the dense re-integration of the segments measures.
struct TraceTotals {
  std::vector<Vector10> ends;
  double h0 = 0.0;
};

// One segment's dense re-integration: its samples and measures, up to a failure.
struct SegmentTrace {
  hamiltonian::IntegrationStatus status;
  std::vector<double> times;
  std::vector<Vector10> states;
  double hamiltonian_drift = 0.0, box_violation = 0.0, energy = 0.0;
  double eta_min = std::numeric_limits<double>::infinity();
  double eta_max = -std::numeric_limits<double>::infinity();
  Vector10 end;
};

// Segment k from its node over [node_times[k], node_times[k+1]].
SegmentTrace TraceSegment(const ArcStructure& structure, const std::vector<double>& node_times,
                          const Nodes& nodes, const VerificationOptions& options, double h0,
                          int k) {
  hamiltonian::FlowOptions flow_options;
  flow_options.integrator.rtol = options.rtol;
  flow_options.integrator.atol = options.atol;
  flow_options.integrator.stop = options.stop;
  const hamiltonian::NormalHamiltonian full(core::SwimmerModel{2});
  const double h_scale = std::max(std::abs(h0), 1e-12);
  const Arc& arc = structure.arcs[structure.arc_of_segment(k)];
  flow_options.active_legs = structure.active_legs(structure.arc_of_segment(k));
  hamiltonian::NormalFlow flow(core::SwimmerModel{2}, flow_options);
  SegmentTrace trace;
  trace.end = nodes.col(k);
  hamiltonian::OutputRequest output =
      Samples(node_times[k], node_times[k + 1], options.samples_per_segment);
  output.every_step = true;
  output.observer = [&](double t, const double* y) {
    const Vector10 state = WithTrueCostate(Eigen::Map<const Vector10>(y), arc);
    trace.hamiltonian_drift =
        std::max(trace.hamiltonian_drift, std::abs(full.Value(state.data()) - h0) / h_scale);
    trace.box_violation =
        std::max(trace.box_violation, core::LegBoxDistance(Eigen::Vector2d(state[3], state[4])));
    if (arc.kind == ArcKind::kBoundary) {
      const double value = BoundaryMultiplier(flow.hamiltonian(), state, arc.face);
      trace.eta_min = std::min(trace.eta_min, value);
      trace.eta_max = std::max(trace.eta_max, value);
    }
    trace.times.push_back(t);
    trace.states.push_back(state);
  };
  trace.status =
      flow.Trace(node_times[k], node_times[k + 1], trace.end.data(), output, &trace.energy);
  return trace;
}

// The segments are independent (each from its own node): traced in parallel, merged in segment
// order — the same numbers as one after the other (maxima and minima are exact, the energy is
// summed in order), and on a failure the samples up to it, as before.
bool TraceSegments(const ShootingProblem& problem, const ArcStructure& structure,
                   const Nodes& nodes, const VerificationOptions& options, Verification& v,
                   TraceTotals& totals) {
  const hamiltonian::NormalHamiltonian full(core::SwimmerModel{2});
  totals.h0 = full.Value(WithTrueCostate(nodes.col(0), structure.arcs[0]).data());
  const int segments = structure.total_segments();
  const std::vector<double> node_times = structure.NodeTimes(problem.horizon);
  std::vector<SegmentTrace> traces(segments);
  core::ParallelFor(segments, std::clamp(options.threads, 1, core::kMaxThreads), [&](int k) {
    traces[k] = TraceSegment(structure, node_times, nodes, options, totals.h0, k);
  });
  for (int k = 0; k < segments; ++k) {
    const int a = structure.arc_of_segment(k);
    const Arc& arc = structure.arcs[a];
    SegmentTrace& trace = traces[k];
    if (arc.kind == ArcKind::kBoundary) {
      if (v.arc_multipliers.empty() || v.arc_multipliers.back().arc != a) {
        v.arc_multipliers.push_back({a, arc.face, structure.arc_start(a, problem.horizon),
                                     structure.arc_end(a, problem.horizon),
                                     std::numeric_limits<double>::infinity(),
                                     -std::numeric_limits<double>::infinity()});
      }
      ArcMultiplier& eta = v.arc_multipliers.back();
      eta.eta_min = std::min(eta.eta_min, trace.eta_min);
      eta.eta_max = std::max(eta.eta_max, trace.eta_max);
    }
    v.hamiltonian_drift = std::max(v.hamiltonian_drift, trace.hamiltonian_drift);
    v.box_violation = std::max(v.box_violation, trace.box_violation);
    v.times.insert(v.times.end(), trace.times.begin(), trace.times.end());
    v.states.insert(v.states.end(), trace.states.begin(), trace.states.end());
    v.arcs.insert(v.arcs.end(), trace.times.size(), a);
    if (!trace.status.ok()) {
      v.message = fmt::format("segment {} failed at t = {:.6g}: {}", k, trace.status.t_reached,
                              trace.status.message);
      return false;
    }
    v.energy_quadrature += trace.energy;
    totals.ends.push_back(trace.end);
  }
  return true;
}

// Every row of the shooting system from the tighter integrations.
void CheckEquations(const ShootingProblem& problem, const ArcStructure& structure,
                    const Nodes& nodes, const TraceTotals& totals, Verification& v) {
  const ShootingSystem equations(problem, structure, nodes, hamiltonian::FlowOptions{}, 1);
  const SystemEvaluation rows = equations.ResidualsFromEnds(nodes, totals.ends);
  for (int row = 0; row < equations.rows(); ++row) {
    const double value = std::abs(rows.residual[row]);
    switch (equations.row_kind(row)) {
      case ShootingSystem::RowKind::kContinuity:
        v.continuity_residual = std::max(v.continuity_residual, value);
        break;
      case ShootingSystem::RowKind::kTransversality:
        v.transversality_residual = std::max(v.transversality_residual, value);
        break;
      default:
        v.boundary_residual = std::max(v.boundary_residual, value);
    }
    if (value >= v.residual) {
      v.residual = value;
      v.worst_equation = equations.RowLabel(row);
    }
  }
}

// The endpoint multipliers of eq. B7 for a leg pinned at one end (boundary arc there or end
// face), signed so that ≥ 0 is right; none where the BC fixes the value (an equality).
void EndpointMultipliers(const ShootingProblem& problem, const ArcStructure& structure,
                         const Nodes& nodes, Verification& v) {
  const BoundarySystem bc = problem.bc.System();
  std::vector<EndFace> pinned = structure.end_faces;
  if (structure.arcs.front().kind == ArcKind::kBoundary) {
    pinned.push_back({false, structure.arcs.front().face});
  }
  if (structure.arcs.back().kind == ArcKind::kBoundary) {
    pinned.push_back({true, structure.arcs.back().face});
  }
  bool coupled_done[2] = {false, false};
  for (const EndFace& e : pinned) {
    const int c = 3 + e.face.leg, pc = 5 + c;
    bool free_here = false, coupled = false;
    for (int r = 0; r < 10; ++r) {
      if (!bc.transversality[r]) continue;
      const bool at_start = bc.start(r, pc) != 0.0, at_end = bc.end(r, pc) != 0.0;
      coupled |= at_start && at_end;
      free_here |= (e.at_end ? at_end : at_start) && !(at_start && at_end);
    }
    const double s = e.face.inward();
    const double p0 = nodes(pc, 0), pT = nodes(pc, nodes.cols() - 1);
    if (coupled && !coupled_done[e.face.leg]) {
      coupled_done[e.face.leg] = true;
      v.endpoint_multipliers.push_back({e.at_end, e.face, s * (pT - p0)});
    } else if (free_here) {
      v.endpoint_multipliers.push_back({e.at_end, e.face, e.at_end ? s * pT : -s * p0});
    }
  }
}

void CollectUnmet(const ShootingProblem& problem, const VerificationOptions& options,
                  const Nodes& nodes, Verification& v) {
  auto unmet = [&](UnmetKind kind, std::string message) {
    v.unmet.push_back({kind, std::move(message)});
  };
  if (!v.integrated) unmet(UnmetKind::kIntegration, "re-integration failed: " + v.message);
  if (!(v.residual <= kVerifiedResidual)) {
    unmet(UnmetKind::kResidual, fmt::format("residual {:.2e} > {:.0e} ({})", v.residual,
                                            kVerifiedResidual, v.worst_equation));
  }
  if (!(v.hamiltonian_drift <= kVerifiedHamiltonianDrift)) {
    unmet(UnmetKind::kHamiltonianDrift,
          fmt::format("H drift {:.2e} > {:.0e}", v.hamiltonian_drift, kVerifiedHamiltonianDrift));
  }
  const double energy_gap =
      std::abs(v.energy_quadrature - v.energy) / std::max(std::abs(v.energy), 1e-12);
  if (!(energy_gap <= kVerifiedEnergyAgreement)) {
    unmet(UnmetKind::kEnergy,
          fmt::format("energy by quadrature differs from 2HT by {:.2e}", energy_gap));
  }
  if (options.require_box && !(v.box_violation <= kBoxTolerance)) {
    unmet(UnmetKind::kBox, fmt::format("leaves the leg box by {:.3g}", v.box_violation));
  }
  const double p_scale = std::max(1.0, nodes.bottomRows(5).cwiseAbs().maxCoeff());
  for (const ArcMultiplier& m : v.arc_multipliers) {
    if (!(m.eta_min >= -kMultiplierSignTolerance * p_scale * p_scale)) {
      unmet(UnmetKind::kMultiplierSign,
            fmt::format("multiplier of the boundary arc on {} (t in [{:.4g}, {:.4g}]) is negative "
                        "({:.3g})",
                        m.face.name(), m.t0, m.t1, m.eta_min));
    }
  }
  for (const EndpointMultiplier& m : v.endpoint_multipliers) {
    if (!(m.value >= -kMultiplierSignTolerance * p_scale)) {
      unmet(UnmetKind::kMultiplierSign,
            fmt::format("endpoint multiplier of {} at t = {} has the wrong sign ({:.3g})",
                        m.face.name(), m.at_end ? "T" : "0", m.value));
    }
  }
  (void)problem;
}

}  // namespace

VerificationOptions VerificationOptions::TighterThan(double rtol, double atol, bool require_box) {
  VerificationOptions options;
  options.rtol = std::max(rtol / 100.0, 1e-15);
  options.atol = std::max(atol / 100.0, 1e-300);
  options.require_box = require_box;
  return options;
}

void Verification::DropTrajectory() {
  std::vector<double>().swap(times);
  std::vector<Eigen::Matrix<double, 10, 1>>().swap(states);
  std::vector<int>().swap(arcs);
}

std::vector<std::string> Verification::unmet_messages() const {
  std::vector<std::string> messages;
  for (const Unmet& u : unmet) messages.push_back(u.message);
  return messages;
}

std::optional<std::vector<Eigen::Vector2d>> SampleLegAngles(const ShootingProblem& problem,
                                                            const Nodes& nodes,
                                                            const core::StopToken& stop,
                                                            int samples_per_segment, int threads) {
  hamiltonian::FlowOptions flow_options;
  flow_options.integrator.rtol = kShootingRtol;
  flow_options.integrator.atol = kShootingAtol;
  flow_options.integrator.stop = stop;
  // Contiguous chunks of segments, one flow each, concatenated in order.
  const int segments = problem.segments;
  const int chunks = core::ChunkCount(segments, threads);
  std::vector<std::vector<Eigen::Vector2d>> parts(chunks);
  std::vector<char> failed(chunks, 0);
  core::ParallelForChunks(segments, threads, [&](int c, int begin, int end) {
    hamiltonian::NormalFlow flow(core::SwimmerModel{2}, flow_options);
    for (int k = begin; k < end && !failed[c]; ++k) {
      Vector10 z = nodes.col(k);
      hamiltonian::OutputRequest output =
          Samples(problem.node_time(k), problem.node_time(k + 1), samples_per_segment);
      output.every_step = true;
      output.observer = [&](double, const double* y) { parts[c].emplace_back(y[3], y[4]); };
      failed[c] =
          !flow.Trace(problem.node_time(k), problem.node_time(k + 1), z.data(), output).ok();
    }
  });
  if (std::any_of(failed.begin(), failed.end(), [](char f) { return f != 0; })) return std::nullopt;
  std::vector<Eigen::Vector2d> samples;
  for (const auto& part : parts) samples.insert(samples.end(), part.begin(), part.end());
  return samples;
}

Verification VerifyExtremal(const ShootingProblem& problem, const Nodes& nodes,
                            const VerificationOptions& options) {
  problem.Validate();
  return VerifyExtremal(problem, ArcStructure::SingleInterior(problem.segments), nodes, options);
}

Verification VerifyExtremal(const ShootingProblem& problem, const ArcStructure& structure,
                            const Nodes& nodes, const VerificationOptions& options) {
  problem.Validate();
  Verification v;
  v.rtol = options.rtol;
  v.atol = options.atol;
  try {
    structure.Validate(problem.horizon);
  } catch (const core::InputError& e) {
    v.message = e.what();
    v.residual = std::numeric_limits<double>::infinity();
    v.unmet.push_back({UnmetKind::kArcOrder, v.message});
    return v;
  }
  NAUPLIUS_DEMAND(nodes.cols() == structure.total_segments() + 1,
                  "verified nodes match the structure");
  TraceTotals totals;
  v.integrated = TraceSegments(problem, structure, nodes, options, v, totals);
  v.hamiltonian = totals.h0;
  v.energy = 2.0 * v.hamiltonian * problem.horizon;
  if (v.integrated) {
    CheckEquations(problem, structure, nodes, totals, v);
    EndpointMultipliers(problem, structure, nodes, v);
  } else {
    v.residual = std::numeric_limits<double>::infinity();
  }
  CollectUnmet(problem, options, nodes, v);
  v.converged = v.unmet.empty();
  return v;
}

}  // namespace nauplius::shooting
