// Node guesses for multiple shooting (docs/methods.md, "Guesses"): from an initial point by
// integrating the normal flow, or from a sampled trajectory, each node propagated by the flow
// from the nearest sample at or before it (or interpolated linearly, for samples that are
// already dense).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "nauplius/core/stop_token.h"
#include "nauplius/shooting/problem/shooting_problem.h"

namespace nauplius::shooting {

// Guesses. From z(0) by integrating the flow to every node time (single-shooting guess), or
// from a sampled trajectory (times increasing from 0, states as columns): each node is
// propagated from the nearest sample when `propagate`, else interpolated
// linearly. Throw core::InputError when the samples are malformed or do not cover [0, T], and
// core::NumericalError when an integration fails or `stop` (the run's deadline) fires.
Nodes NodesFromInitialState(const ShootingProblem& problem, const Eigen::Matrix<double, 10, 1>& z0,
                            const core::StopToken& stop = {});
Nodes NodesFromTrajectory(const ShootingProblem& problem, const std::vector<double>& times,
                          const std::vector<Eigen::Matrix<double, 10, 1>>& states, bool propagate,
                          const core::StopToken& stop = {});

// The same at explicit node times (a multi-arc structure's, arc_structure.h).
Nodes NodesAtTimes(const std::vector<double>& node_times, const std::vector<double>& times,
                   const std::vector<Eigen::Matrix<double, 10, 1>>& states, bool propagate,
                   const core::StopToken& stop = {});

}  // namespace nauplius::shooting
