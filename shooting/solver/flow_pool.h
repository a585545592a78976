// A thread-safe pool of NormalFlow integrators, so that segments integrated in parallel each
// use their own CVODES memory, reused across calls instead of being rebuilt per evaluation.
// Flows are kept per leg set: interior arcs use H with every leg, boundary arcs H without the
// resting leg (docs/box.md, eq. B2).
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <vector>

#include "nauplius/hamiltonian/normal_flow.h"

namespace nauplius::shooting {

class FlowPool {
 public:
  // Throws core::InputError for invalid options.
  FlowPool(const core::SwimmerModel& model, const hamiltonian::FlowOptions& options);
  FlowPool(const FlowPool&) = delete;
  FlowPool& operator=(const FlowPool&) = delete;

  // Exclusive use of one flow until the lease is destroyed.
  class Lease {
   public:
    Lease(FlowPool& pool, std::unique_ptr<hamiltonian::NormalFlow> flow)
        : pool_(&pool), flow_(std::move(flow)) {}
    Lease(Lease&&) noexcept = default;
    Lease& operator=(Lease&&) = delete;
    ~Lease();
    hamiltonian::NormalFlow& operator*() { return *flow_; }
    hamiltonian::NormalFlow* operator->() { return flow_.get(); }

   private:
    FlowPool* pool_;
    std::unique_ptr<hamiltonian::NormalFlow> flow_;
  };

  // A flow of H restricted to `active_legs` (hamiltonian::kAllLegs: the normal flow).
  Lease Acquire(unsigned active_legs = hamiltonian::kAllLegs);
  const hamiltonian::FlowOptions& options() const { return options_; }
  const core::SwimmerModel& model() const { return model_; }

 private:
  core::SwimmerModel model_;
  hamiltonian::FlowOptions options_;
  std::mutex mutex_;
  std::map<unsigned, std::vector<std::unique_ptr<hamiltonian::NormalFlow>>> idle_;
};

}  // namespace nauplius::shooting
