// Test helper: two verifications of the same nodes agree to the last bit — what the
// re-integration in parallel segments (VerificationOptions::threads) must keep.
#pragma once

#include <gtest/gtest.h>

#include "nauplius/shooting/solver/verification.h"

namespace nauplius::testing {

inline void ExpectSameVerification(const shooting::Verification& a,
                                   const shooting::Verification& b) {
  EXPECT_EQ(a.integrated, b.integrated);
  EXPECT_EQ(a.converged, b.converged);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(a.residual, b.residual);
  EXPECT_EQ(a.worst_equation, b.worst_equation);
  EXPECT_EQ(a.hamiltonian_drift, b.hamiltonian_drift);
  EXPECT_EQ(a.energy_quadrature, b.energy_quadrature);
  EXPECT_EQ(a.box_violation, b.box_violation);
  EXPECT_EQ(a.unmet_messages(), b.unmet_messages());
  EXPECT_EQ(a.times, b.times);
  EXPECT_EQ(a.arcs, b.arcs);
  ASSERT_EQ(a.states.size(), b.states.size());
  for (std::size_t i = 0; i < a.states.size(); ++i) {
    ASSERT_TRUE(a.states[i] == b.states[i]) << "sample " << i;
  }
  ASSERT_EQ(a.arc_multipliers.size(), b.arc_multipliers.size());
  for (std::size_t i = 0; i < a.arc_multipliers.size(); ++i) {
    EXPECT_EQ(a.arc_multipliers[i].eta_min, b.arc_multipliers[i].eta_min);
    EXPECT_EQ(a.arc_multipliers[i].eta_max, b.arc_multipliers[i].eta_max);
  }
}

}  // namespace nauplius::testing
