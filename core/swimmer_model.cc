#include "nauplius/core/swimmer_model.h"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "nauplius/core/errors.h"

namespace nauplius::core {

void ValidateModel(const SwimmerModel& model) {
  if (model.legs < 1 || model.legs > kMaxLegs) {
    throw core::InputError("number of legs must be in 1.." + std::to_string(kMaxLegs) + ", got " +
                           std::to_string(model.legs));
  }
  if (!(model.rotational_resistance > 0.5 * model.legs) ||
      !std::isfinite(model.rotational_resistance)) {
    throw core::InputError(fmt::format(
        "rotational resistance M33 = {:g} makes M(alpha) singular for {} legs (aligned legs need "
        "M33 > n/2 = {:g}; derived: 2n/3 = {:g})",
        model.rotational_resistance, model.legs, 0.5 * model.legs,
        DerivedRotationalResistance(model.legs)));
  }
}

SwimmerModel DefaultModel(int legs) {
  SwimmerModel model;
  model.legs = legs;
  model.rotational_resistance =
      legs <= 3 ? kRotationalResistance : DerivedRotationalResistance(legs);
  return model;
}

namespace {
void CheckStateSize(const SwimmerModel& model, Eigen::Index size) {
  ValidateModel(model);
  if (size != model.state_dim()) {
    throw core::InputError("state must have " + std::to_string(model.state_dim()) +
                           " components for " + std::to_string(model.legs) + " legs, got " +
                           std::to_string(size));
  }
}
}  // namespace

Eigen::MatrixXd ControlFields(const SwimmerModel& model,
                              const Eigen::Ref<const Eigen::VectorXd>& q) {
  CheckStateSize(model, q.size());
  const int dim = model.state_dim();
  Eigen::MatrixXd fields(dim, model.legs);
  Eigen::VectorXd column(dim);
  for (int leg = 0; leg < model.legs; ++leg) {
    ControlField(model, leg, q.data(), column.data());
    fields.col(leg) = column;
  }
  return fields;
}

Eigen::Matrix3d ResistanceMatrix(const SwimmerModel& model,
                                 const Eigen::Ref<const Eigen::VectorXd>& q) {
  CheckStateSize(model, q.size());
  const ResistanceSystem<double> m = AssembleResistanceSystem(model, q[kPhi], q.data() + 3);
  Eigen::Matrix3d matrix;
  matrix << m.m11, m.m12, m.m13, m.m12, m.m22, m.m23, m.m13, m.m23, m.m33;
  return matrix;
}

Eigen::MatrixXd ForcingVectors(const SwimmerModel& model,
                               const Eigen::Ref<const Eigen::VectorXd>& q) {
  CheckStateSize(model, q.size());
  const ResistanceSystem<double> m = AssembleResistanceSystem(model, q[kPhi], q.data() + 3);
  Eigen::MatrixXd k(3, model.legs);
  for (int i = 0; i < model.legs; ++i) k.col(i) << m.k1[i], m.k2[i], kLegTorque;
  return k;
}

}  // namespace nauplius::core
