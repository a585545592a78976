#include "nauplius/hamiltonian/flow_run.h"

#include <algorithm>
#include <cmath>

#include "nauplius/core/errors.h"

namespace nauplius::hamiltonian {

namespace {

constexpr double kMaxFlowHorizon = 10000.0;
constexpr int kMaxFlowSamples = 10000000;

void CheckRequest(const Eigen::VectorXd& z0, double horizon, int samples) {
  if (z0.size() != 10) throw core::InputError("flow: (q0, p0) must have 10 values");
  if (!z0.allFinite()) throw core::InputError("flow: q0 and p0 must be finite numbers");
  if (!(horizon > 0.0) || !(horizon <= kMaxFlowHorizon)) {
    throw core::InputError("--T must be a number in (0, 10000]");
  }
  if (samples < 0 || samples > kMaxFlowSamples) {
    throw core::InputError("--samples must be between 1 and 10000000");
  }
}

}  // namespace

FlowRun RunNormalFlow(const FlowOptions& options, const Eigen::VectorXd& z0, double horizon,
                      int samples, bool sensitivities) {
  std::vector<std::vector<double>> rows;
  FlowRun run = RunNormalFlow(options, z0, horizon, samples, sensitivities, [&](const double* row) {
    rows.emplace_back(row, row + kFlowSampleColumns);
  });
  run.samples = std::move(rows);
  return run;
}

FlowRun RunNormalFlow(const FlowOptions& options, const Eigen::VectorXd& z0, double horizon,
                      int samples, bool sensitivities, const FlowSampleSink& sink) {
  CheckRequest(z0, horizon, samples);
  NormalFlow flow(core::SwimmerModel{2}, options);
  const NormalHamiltonian& h = flow.hamiltonian();
  FlowRun run;
  run.h0 = h.Value(z0.data());
  run.energy = 2.0 * run.h0 * horizon;
  run.z_end = z0;
  OutputRequest output;
  output.every_step = true;
  for (int k = 0; samples > 0 && k <= samples; ++k) output.times.push_back(horizon * k / samples);
  // The observer sees the sample times in order, interleaved with the steps: a cursor into
  // the sorted times (not a search per call, which made 10⁵ samples quadratic) tells them apart.
  std::size_t next_sample = 0;
  double last_sample = -1.0;  // sample times are ≥ 0
  output.observer = [&](double t, const double* y) {
    run.h_drift = std::max(run.h_drift, std::abs(h.Value(y) - run.h0));
    while (next_sample < output.times.size() && output.times[next_sample] < t) ++next_sample;
    const bool sample = next_sample < output.times.size() && output.times[next_sample] == t;
    // A step may land exactly on a sample time, which is then reported twice.
    if (!sample || last_sample == t) return;
    last_sample = t;
    double row[kFlowSampleColumns];
    row[0] = t;
    std::copy(y, y + 10, row + 1);
    h.Controls(y, row + 11);
    row[13] = h.Value(y);
    sink(row);
  };
  run.status = flow.Trace(0.0, horizon, run.z_end.data(), output, &run.energy_quadrature);
  if (run.status.ok() && sensitivities) {
    Eigen::VectorXd z = z0;
    run.stm_status = flow.Propagate(0.0, horizon, z, &run.stm);
  }
  return run;
}

}  // namespace nauplius::hamiltonian
