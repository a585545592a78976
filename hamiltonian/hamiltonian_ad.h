// Hamiltonian vector fields f = (∂H/∂p, −∂H/∂q) and their Jacobians by forward-mode AD of a
// scalar H(z), z = (q, p) ∈ R^Dim. Generic and exact; the normal flow uses a faster
// structured kernel (normal_hamiltonian.h) that the tests check against these.
#pragma once

#include <array>

#include "nauplius/core/dual.h"

namespace nauplius::hamiltonian {

// value(const S* z) -> S for any scalar S. f: Dim values.
template <int Dim, typename ValueFunction>
void HamiltonianVectorFieldByAD(const ValueFunction& value, const double* z, double* f) {
  using D = core::Dual<double, Dim>;
  constexpr int half = Dim / 2;
  std::array<D, Dim> zd;
  for (int k = 0; k < Dim; ++k) zd[k] = D::Variable(z[k], k);
  const D h = value(zd.data());
  for (int k = 0; k < half; ++k) {
    f[k] = h.d[half + k];
    f[half + k] = -h.d[k];
  }
}

// The Jacobian of that vector field, J = [[H_pq, H_pp], [−H_qq, −H_qp]], from the nested-dual
// Hessian of H. jacobian: Dim×Dim, column-major.
template <int Dim, typename ValueFunction>
void HamiltonianJacobianByAD(const ValueFunction& value, const double* z, double* jacobian) {
  using D1 = core::Dual<double, Dim>;
  using D2 = core::Dual<D1, Dim>;
  constexpr int half = Dim / 2;
  std::array<D2, Dim> zd;
  for (int k = 0; k < Dim; ++k) {
    zd[k] = D2(D1::Variable(z[k], k));
    zd[k].d[k] = D1(1.0);
  }
  const D2 h = value(zd.data());
  // f_k = ∂H/∂p_k and f_{half+k} = −∂H/∂q_k, differentiated once more in z_j.
  for (int k = 0; k < half; ++k) {
    for (int j = 0; j < Dim; ++j) {
      jacobian[k + Dim * j] = h.d[half + k].d[j];
      jacobian[half + k + Dim * j] = -h.d[k].d[j];
    }
  }
}

}  // namespace nauplius::hamiltonian
