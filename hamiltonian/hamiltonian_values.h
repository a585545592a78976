// The two Hamiltonians of docs/model.md §3 and §5 as functions of z = (q, p), templated on the
// scalar so that dual numbers differentiate them (hamiltonian_ad.h). Written once: the fast
// kernels, the abnormal flow and the tests all evaluate these.
#pragma once

#include <array>

#include "nauplius/core/lie_brackets.h"
#include "nauplius/core/swimmer_model.h"

namespace nauplius::hamiltonian {

// ⟨p, V⟩ for a state-dimensional p and V.
template <typename S, typename P>
S Pairing(int dim, const P* p, const S* v) {
  S sum(0.0);
  for (int k = 0; k < dim; ++k) sum += p[k] * v[k];
  return sum;
}

// H_n = ½ Σ_i ⟨p, F_i(q)⟩² (docs/model.md §3). z: 2(3+n) values.
template <typename S>
S NormalHamiltonianValue(const core::SwimmerModel& model, const S* z) {
  const int d = model.state_dim();
  std::array<S, core::kMaxStateDim> field;
  S h(0.0);
  for (int leg = 0; leg < model.legs; ++leg) {
    core::ControlField(model, leg, z, field.data());
    const S P = Pairing(d, z + d, field.data());
    h += 0.5 * (P * P);
  }
  return h;
}

// The momenta ⟨p, F_k(q)⟩ for F1, F2, F3 = [F1,F2], F4 = [F1,F3], F5 = [F2,F3] (two legs).
template <typename S>
std::array<S, 5> AbnormalMomenta(const core::SwimmerModel& model, const S* z) {
  constexpr int d = 5;
  std::array<S, d> f1, f2, f3, f4, f5;
  core::ControlField(model, 0, z, f1.data());
  core::ControlField(model, 1, z, f2.data());
  core::RightNormedBracket<2>{&model, {0, 1}}(z, f3.data());
  core::RightNormedBracket<3>{&model, {0, 0, 1}}(z, f4.data());
  core::RightNormedBracket<3>{&model, {1, 0, 1}}(z, f5.data());
  const S* p = z + d;
  return {Pairing(d, p, f1.data()), Pairing(d, p, f2.data()), Pairing(d, p, f3.data()),
          Pairing(d, p, f4.data()), Pairing(d, p, f5.data())};
}

// H̃_a = ⟨p,F1⟩⟨p,F5⟩ − ⟨p,F2⟩⟨p,F4⟩ (docs/model.md §5), two legs. z: 10 values.
template <typename S>
S ReducedAbnormalHamiltonianValue(const core::SwimmerModel& model, const S* z) {
  const std::array<S, 5> P = AbnormalMomenta(model, z);
  return P[0] * P[4] - P[1] * P[3];
}

}  // namespace nauplius::hamiltonian
