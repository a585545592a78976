// The right-hand sides used thousands of times per shooting solve must not allocate.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "nauplius/hamiltonian/normal_flow.h"
#include "nauplius/hamiltonian/normal_hamiltonian.h"

namespace {
std::atomic<long> allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  ++allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace nauplius::hamiltonian {
namespace {

TEST(AllocationTest, HamiltonianKernelsDoNotAllocate) {
  const NormalHamiltonian h(core::SwimmerModel{2});
  double z[10] = {0.1, 0.2, 0.3, 0.4, 3.5, 0.6, -0.7, 0.8, 0.9, -1.0}, f[10], jacobian[100], u[2];
  const long before = allocations.load();
  for (int k = 0; k < 100; ++k) {
    h.VectorField(z, f);
    h.VectorFieldAndJacobian(z, f, jacobian);
    h.Controls(z, u);
    (void)h.Value(z);
  }
  EXPECT_EQ(allocations.load() - before, 0);
}

TEST(AllocationTest, RepeatedPropagationReusesSolverMemory) {
  // After the first call has built the CVODES memory, further calls of the same shape only
  // re-initialize it. This counts C++ allocations (ours); CVODES' own are C mallocs made when
  // the memory is built, which the reuse avoids by construction.
  NormalFlow flow(core::SwimmerModel{2});
  double z[10], stm[100];
  const double z0[10] = {0, 0, 0.3, 0.4, 3.5, 0.6, -0.7, 0.8, 0.9, -1.0};
  std::copy(z0, z0 + 10, z);
  ASSERT_TRUE(flow.Propagate(0.0, 1.0, z, stm).ok());
  const long before = allocations.load();
  for (int k = 0; k < 5; ++k) {
    std::copy(z0, z0 + 10, z);
    ASSERT_TRUE(flow.Propagate(0.0, 1.0, z, stm).ok());
  }
  EXPECT_EQ(allocations.load() - before, 0);
}

}  // namespace
}  // namespace nauplius::hamiltonian
