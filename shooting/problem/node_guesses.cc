#include "nauplius/shooting/problem/node_guesses.h"

#include <fmt/format.h>

#include <cmath>

#include "nauplius/core/errors.h"
#include "nauplius/core/swimmer_model.h"
#include "nauplius/hamiltonian/normal_flow.h"

namespace nauplius::shooting {

namespace {
// Steps allowed per node when a guess is flowed to the node times.
constexpr long kGuessFlowMaxSteps = 20000;

hamiltonian::NormalFlow GuessFlow(const core::StopToken& stop) {
  hamiltonian::FlowOptions options;
  options.integrator.rtol = 1e-10;
  // A usable guess flows to each node in a few thousand steps; a costate of absurd size (a
  // typo, 1e74) would otherwise spend the default budget at every node before failing.
  options.integrator.max_steps = kGuessFlowMaxSteps;
  options.integrator.stop = stop;
  return hamiltonian::NormalFlow(core::SwimmerModel{2}, options);
}
}  // namespace

Nodes NodesFromInitialState(const ShootingProblem& problem, const Eigen::Matrix<double, 10, 1>& z0,
                            const core::StopToken& stop) {
  return NodesFromTrajectory(problem, {0.0}, {z0}, true, stop);
}

namespace {

void ValidateSamples(const std::vector<double>& times,
                     const std::vector<Eigen::Matrix<double, 10, 1>>& states) {
  if (times.empty() || times.size() != states.size()) {
    throw core::InputError("guess trajectory needs matching times and states");
  }
  if (std::abs(times.front()) > 1e-12) {
    throw core::InputError(
        fmt::format("guess trajectory must start at t = 0, starts at {:g}", times.front()));
  }
  for (std::size_t i = 1; i < times.size(); ++i) {
    if (!(times[i] > times[i - 1])) {
      throw core::InputError(fmt::format("guess trajectory times must increase (row {})", i + 1));
    }
  }
  for (const auto& s : states) {
    if (!s.allFinite()) throw core::InputError("guess trajectory has a non-finite value");
  }
}

}  // namespace

Nodes NodesFromTrajectory(const ShootingProblem& problem, const std::vector<double>& times,
                          const std::vector<Eigen::Matrix<double, 10, 1>>& states, bool propagate,
                          const core::StopToken& stop) {
  problem.Validate();
  std::vector<double> node_times(problem.segments + 1);
  for (int k = 0; k <= problem.segments; ++k) node_times[k] = problem.node_time(k);
  return NodesAtTimes(node_times, times, states, propagate, stop);
}

Nodes NodesAtTimes(const std::vector<double>& node_times, const std::vector<double>& times,
                   const std::vector<Eigen::Matrix<double, 10, 1>>& states, bool propagate,
                   const core::StopToken& stop) {
  ValidateSamples(times, states);
  const double horizon = node_times.back();
  if (!propagate && times.back() < horizon * (1 - 1e-12)) {
    throw core::InputError(
        fmt::format("guess trajectory ends at t = {:g}, before T = {:g}", times.back(), horizon));
  }
  hamiltonian::NormalFlow flow = GuessFlow(stop);
  Nodes nodes(10, static_cast<Eigen::Index>(node_times.size()));
  std::size_t i = 0;  // node times increase, so the sample index only moves forward
  for (std::size_t k = 0; k < node_times.size(); ++k) {
    const double t = node_times[k];
    while (i + 1 < times.size() && times[i + 1] <= t) ++i;
    const Eigen::Index column = static_cast<Eigen::Index>(k);
    if (propagate) {
      // From the nearest sample (forward or backward): the flow error grows with the distance.
      const std::size_t from = i + 1 < times.size() && times[i + 1] - t < t - times[i] ? i + 1 : i;
      Eigen::VectorXd z = states[from];
      // A sample at the node time (to rounding) is the node; CVODES refuses such a step.
      const bool at_sample = std::abs(t - times[from]) <= 1e-12 * std::max(1.0, std::abs(t));
      const hamiltonian::IntegrationStatus status =
          at_sample ? hamiltonian::IntegrationStatus{} : flow.Propagate(times[from], t, z);
      if (!status.ok()) {
        throw core::NumericalError(
            fmt::format("integrating the guess from t = {:g} to node t = {:g} failed: {}",
                        times[from], t, status.message));
      }
      nodes.col(column) = z;
    } else if (i + 1 < times.size()) {
      const double w = (t - times[i]) / (times[i + 1] - times[i]);
      nodes.col(column) = (1 - w) * states[i] + w * states[i + 1];
    } else {
      nodes.col(column) = states[i];
    }
  }
  return nodes;
}

}  // namespace nauplius::shooting
