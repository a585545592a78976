#include "nauplius/hamiltonian/abnormal_flow.h"

#include <stdexcept>

#include "nauplius/core/errors.h"
#include "nauplius/hamiltonian/hamiltonian_ad.h"
#include "nauplius/hamiltonian/hamiltonian_values.h"

namespace nauplius::hamiltonian {

namespace {

void ReducedAbnormalVectorField(const core::SwimmerModel& model, const double* z, double* f) {
  HamiltonianVectorFieldByAD<ReducedAbnormalFlow::kDim>(
      [&model](const auto* zd) { return ReducedAbnormalHamiltonianValue(model, zd); }, z, f);
}

}  // namespace

// Holds its own copy of the model (not a reference to the flow object), so moving the flow
// cannot leave the integrator's problem pointing at a moved-from object.
struct ReducedAbnormalFlow::Problem final : OdeProblem {
  explicit Problem(const core::SwimmerModel& model) : model(model) {}
  core::SwimmerModel model;
  int dim() const override { return kDim; }
  int Rhs(double, const double* z, double* f) override {
    ReducedAbnormalVectorField(model, z, f);
    return 0;
  }
};

ReducedAbnormalFlow::ReducedAbnormalFlow(const core::SwimmerModel& model,
                                         const IntegratorOptions& options)
    : model_(model), solver_(options) {
  core::ValidateModel(model);
  if (model.legs != 2) throw core::InputError("the abnormal flow is defined for two legs");
  problem_ = std::make_unique<Problem>(model);
}

ReducedAbnormalFlow::~ReducedAbnormalFlow() = default;
ReducedAbnormalFlow::ReducedAbnormalFlow(ReducedAbnormalFlow&&) noexcept = default;

double ReducedAbnormalFlow::Value(const double* z) const {
  return ReducedAbnormalHamiltonianValue(model_, z);
}

void ReducedAbnormalFlow::VectorField(const double* z, double* f) const {
  ReducedAbnormalVectorField(model_, z, f);
}

std::array<double, 5> ReducedAbnormalFlow::Momenta(const double* z) const {
  return AbnormalMomenta(model_, z);
}

IntegrationStatus ReducedAbnormalFlow::Trace(double t0, double t1, double* z,
                                             const OutputRequest* output) {
  return solver_.Integrate(*problem_, t0, t1, z, nullptr, nullptr, output);
}

}  // namespace nauplius::hamiltonian
