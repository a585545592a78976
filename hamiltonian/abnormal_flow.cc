#include "nauplius/hamiltonian/abnormal_flow.h"

#include <stdexcept>

#include "nauplius/hamiltonian/hamiltonian_ad.h"
#include "nauplius/hamiltonian/hamiltonian_values.h"

namespace nauplius::hamiltonian {

struct ReducedAbnormalFlow::Problem final : OdeProblem {
  explicit Problem(const ReducedAbnormalFlow& flow) : flow(flow) {}
  const ReducedAbnormalFlow& flow;
  int dim() const override { return kDim; }
  int Rhs(double, const double* z, double* f) override {
    flow.VectorField(z, f);
    return 0;
  }
};

ReducedAbnormalFlow::ReducedAbnormalFlow(const core::SwimmerModel& model,
                                         const IntegratorOptions& options)
    : model_(model), solver_(options) {
  core::ValidateModel(model);
  if (model.legs != 2) throw std::invalid_argument("the abnormal flow is defined for two legs");
  problem_ = std::make_unique<Problem>(*this);
}

ReducedAbnormalFlow::~ReducedAbnormalFlow() = default;
ReducedAbnormalFlow::ReducedAbnormalFlow(ReducedAbnormalFlow&&) noexcept = default;

double ReducedAbnormalFlow::Value(const double* z) const {
  return ReducedAbnormalHamiltonianValue(model_, z);
}

void ReducedAbnormalFlow::VectorField(const double* z, double* f) const {
  HamiltonianVectorFieldByAD<kDim>(
      [this](const auto* zd) { return ReducedAbnormalHamiltonianValue(model_, zd); }, z, f);
}

std::array<double, 5> ReducedAbnormalFlow::Momenta(const double* z) const {
  return AbnormalMomenta(model_, z);
}

IntegrationStatus ReducedAbnormalFlow::Trace(double t0, double t1, double* z,
                                             const OutputRequest* output) {
  return solver_.Integrate(*problem_, t0, t1, z, nullptr, nullptr, output);
}

}  // namespace nauplius::hamiltonian
