#include "nauplius/hamiltonian/prescribed_stroke.h"

#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "nauplius/core/errors.h"

namespace nauplius::hamiltonian {

void ValidateLegPath(const LegPath& path) {
  if (path.times.size() < 2) throw core::InputError("leg path needs at least 2 rows");
  if (path.angles.rows() != path.times.size()) {
    throw core::InputError("leg path has " + std::to_string(path.times.size()) + " times but " +
                           std::to_string(path.angles.rows()) + " rows of angles");
  }
  for (Eigen::Index k = 0; k < path.times.size(); ++k) {
    if (!std::isfinite(path.times[k]) || !path.angles.row(k).allFinite()) {
      throw core::InputError("leg path row " + std::to_string(k + 1) +
                             " has a value that is not a finite number");
    }
    if (k > 0 && !(path.times[k] > path.times[k - 1])) {
      throw core::InputError("leg path times must increase strictly (row " + std::to_string(k + 1) +
                             ")");
    }
  }
}

LegPath TriangleStroke() {
  constexpr double kPi = std::numbers::pi;
  LegPath path;
  path.times.resize(4);
  path.times << 0.0, kPi, 1.5 * kPi, 2.0 * kPi;
  path.angles.resize(4, 2);
  path.angles << 0.0, kPi, kPi, 2 * kPi, 0.0, 2 * kPi, 0.0, kPi;
  return path;
}

namespace {

class StrokeProblem final : public OdeProblem {
 public:
  explicit StrokeProblem(const core::SwimmerModel& model) : model_(model) {}
  std::array<double, core::kMaxLegs> u{};
  int dim() const override { return model_.state_dim(); }
  int Rhs(double, const double* q, double* qdot) override {
    std::array<double, core::kMaxStateDim> field;
    for (int k = 0; k < dim(); ++k) qdot[k] = 0.0;
    for (int leg = 0; leg < model_.legs; ++leg) {
      core::ControlField(model_, leg, q, field.data());
      for (int k = 0; k < dim(); ++k) qdot[k] += u[leg] * field[k];
    }
    return 0;
  }

 private:
  const core::SwimmerModel& model_;
};

}  // namespace

StrokeResult SimulateStroke(
    const core::SwimmerModel& model, const LegPath& path, const Eigen::Vector3d& pose0,
    const IntegratorOptions& options, int samples_per_piece,
    const std::function<void(double t, const double* q, const double* u)>& observer) {
  core::ValidateModel(model);
  ValidateLegPath(path);
  if (path.angles.cols() != model.legs) {
    throw core::InputError("leg path has " + std::to_string(path.angles.cols()) +
                           " angle columns for a " + std::to_string(model.legs) + "-leg model");
  }
  if (!pose0.allFinite()) throw core::InputError("initial pose is not finite");
  StrokeProblem problem(model);
  OdeSolver solver(options);
  StrokeResult result;
  Eigen::VectorXd q(model.state_dim());
  q.head<3>() = pose0;
  q.tail(model.legs) = path.angles.row(0).transpose();
  for (Eigen::Index piece = 0; piece + 1 < path.times.size(); ++piece) {
    const double t0 = path.times[piece], t1 = path.times[piece + 1];
    for (int leg = 0; leg < model.legs; ++leg) {
      problem.u[leg] = (path.angles(piece + 1, leg) - path.angles(piece, leg)) / (t1 - t0);
      result.energy += problem.u[leg] * problem.u[leg] * (t1 - t0);
    }
    OutputRequest output;
    if (observer && samples_per_piece > 0) {
      // A breakpoint is reported once: as the end of one piece, not again as the next start.
      for (int k = piece == 0 ? 0 : 1; k <= samples_per_piece; ++k) {
        output.times.push_back(k == samples_per_piece ? t1
                                                      : t0 + (t1 - t0) * k / samples_per_piece);
      }
      output.observer = [&](double t, const double* y) { observer(t, y, problem.u.data()); };
    }
    const IntegrationStatus status =
        solver.Integrate(problem, t0, t1, q.data(), nullptr, nullptr, observer ? &output : nullptr);
    result.status.steps += status.steps;
    result.status.rhs_evaluations += status.rhs_evaluations;
    if (!status.ok()) {
      const long steps = result.status.steps, evaluations = result.status.rhs_evaluations;
      result.status = status;
      result.status.steps = steps;
      result.status.rhs_evaluations = evaluations;
      break;
    }
    // θ is linear on the piece: take the breakpoint values exactly.
    q.tail(model.legs) = path.angles.row(piece + 1).transpose();
  }
  result.q_final = q;
  result.net_rotation = q[core::kPhi] - pose0[2];
  result.net_displacement = q.head<2>() - pose0.head<2>();
  return result;
}

}  // namespace nauplius::hamiltonian
