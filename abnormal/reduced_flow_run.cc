#include "nauplius/abnormal/reduced_flow_run.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "nauplius/core/lie_brackets.h"

namespace nauplius::abnormal {

ReducedFlowRun TraceReducedFlow(hamiltonian::ReducedAbnormalFlow& flow, double t1, double* z) {
  ReducedFlowRun run;
  const auto start = flow.Momenta(z);
  run.initial_constraints = {start[0], start[1], start[2]};
  run.hamiltonian = flow.Value(z);
  run.control_min = std::numeric_limits<double>::infinity();
  hamiltonian::OutputRequest output;
  output.every_step = true;
  output.observer = [&](double, const double* y) {
    const auto m = flow.Momenta(y);
    run.constraint_drift =
        std::max({run.constraint_drift, std::abs(m[0]), std::abs(m[1]), std::abs(m[2])});
    run.hamiltonian_drift =
        std::max(run.hamiltonian_drift, std::abs(flow.Value(y) - run.hamiltonian));
    const double u = std::hypot(m[4], m[3]);
    run.control_min = std::min(run.control_min, u);
    run.control_max = std::max(run.control_max, u);
    run.u1_max = std::max(run.u1_max, std::abs(m[4]));
    run.u2_max = std::max(run.u2_max, std::abs(m[3]));
  };
  run.status = flow.Trace(0.0, t1, z, &output);
  return run;
}

Eigen::Matrix<double, 3, 5> AbnormalConstraintRows(const Eigen::Matrix<double, 5, 1>& q) {
  const auto fields = core::PaperFields(core::SwimmerModel{2}, Eigen::VectorXd(q));
  Eigen::Matrix<double, 3, 5> rows;
  rows << fields.col(0).transpose(), fields.col(1).transpose(), fields.col(2).transpose();
  return rows;
}

}  // namespace nauplius::abnormal
