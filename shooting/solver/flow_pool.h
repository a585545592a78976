// A thread-safe pool of NormalFlow integrators, so that residual blocks evaluated in parallel
// (Ceres' threads, the global search's workers) each integrate with their own CVODES memory,
// reused across calls instead of being rebuilt per evaluation.
#pragma once

#include <memory>
#include <mutex>
#include <vector>

#include "nauplius/hamiltonian/normal_flow.h"

namespace nauplius::shooting {

class FlowPool {
 public:
  FlowPool(const core::SwimmerModel& model, const hamiltonian::FlowOptions& options);

  // Exclusive use of one flow until the lease is destroyed.
  class Lease {
   public:
    Lease(FlowPool& pool, std::unique_ptr<hamiltonian::NormalFlow> flow)
        : pool_(&pool), flow_(std::move(flow)) {}
    Lease(Lease&&) noexcept = default;
    ~Lease();
    hamiltonian::NormalFlow& operator*() { return *flow_; }
    hamiltonian::NormalFlow* operator->() { return flow_.get(); }

   private:
    FlowPool* pool_;
    std::unique_ptr<hamiltonian::NormalFlow> flow_;
  };

  Lease Acquire();
  const hamiltonian::FlowOptions& options() const { return options_; }
  const core::SwimmerModel& model() const { return model_; }

 private:
  core::SwimmerModel model_;
  hamiltonian::FlowOptions options_;
  std::mutex mutex_;
  std::vector<std::unique_ptr<hamiltonian::NormalFlow>> idle_;
};

}  // namespace nauplius::shooting
