#include "nauplius/shooting/solver/flow_pool.h"

namespace nauplius::shooting {

FlowPool::FlowPool(const core::SwimmerModel& model, const hamiltonian::FlowOptions& options)
    : model_(model), options_(options) {
  hamiltonian::ValidateOptions(options.integrator);
}

FlowPool::Lease FlowPool::Acquire(unsigned active_legs) {
  const unsigned key = active_legs & ((1u << model_.legs) - 1u);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto& idle = idle_[key];
    if (!idle.empty()) {
      auto flow = std::move(idle.back());
      idle.pop_back();
      return Lease(*this, std::move(flow));
    }
  }
  hamiltonian::FlowOptions options = options_;
  options.active_legs = key;
  return Lease(*this, std::make_unique<hamiltonian::NormalFlow>(model_, options));
}

FlowPool::Lease::~Lease() {
  if (!flow_) return;
  const unsigned key = flow_->hamiltonian().active_legs();
  std::lock_guard<std::mutex> lock(pool_->mutex_);
  pool_->idle_[key].push_back(std::move(flow_));
}

}  // namespace nauplius::shooting
