#include "nauplius/shooting/solver/flow_pool.h"

namespace nauplius::shooting {

FlowPool::FlowPool(const core::SwimmerModel& model, const hamiltonian::FlowOptions& options)
    : model_(model), options_(options) {
  hamiltonian::ValidateOptions(options.integrator);
}

FlowPool::Lease FlowPool::Acquire() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!idle_.empty()) {
      auto flow = std::move(idle_.back());
      idle_.pop_back();
      return Lease(*this, std::move(flow));
    }
  }
  return Lease(*this, std::make_unique<hamiltonian::NormalFlow>(model_, options_));
}

FlowPool::Lease::~Lease() {
  if (!flow_) return;
  std::lock_guard<std::mutex> lock(pool_->mutex_);
  pool_->idle_.push_back(std::move(flow_));
}

}  // namespace nauplius::shooting
