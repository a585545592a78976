#include "nauplius/hamiltonian/normal_hamiltonian.h"

#include <array>
#include <stdexcept>
#include <string>

#include "nauplius/core/dual.h"
#include "nauplius/core/errors.h"
#include "nauplius/hamiltonian/hamiltonian_values.h"

namespace nauplius::hamiltonian {

namespace {

using core::Dual;

// The body velocities w_{ri}(s) (r = x, y, φ; leg i) and their derivatives in the shape
// variables s = (φ, θ1..θn), a = 0..n. Fixed sizes per leg count keep the kernels
// allocation-free and let the compiler unroll them.
template <int Legs>
struct ModelJet {
  static constexpr int kVars = Legs + 1;
  double w[3][Legs];
  double dw[3][Legs][kVars];
  double d2w[3][Legs][kVars][kVars];
};

template <int Legs, int Order>
void EvaluateModelJet(const core::SwimmerModel& model, const double* q, ModelJet<Legs>& jet) {
  constexpr int kVars = Legs + 1;
  if constexpr (Order == 1) {
    using D = Dual<double, kVars>;
    std::array<D, Legs> theta;
    const D phi = D::Variable(q[core::kPhi], 0);
    for (int i = 0; i < Legs; ++i) theta[i] = D::Variable(q[core::ThetaIndex(i)], i + 1);
    std::array<D, 3 * Legs> w;
    core::BodyVelocities(model, phi, theta.data(), w.data());
    for (int i = 0; i < Legs; ++i) {
      for (int r = 0; r < 3; ++r) {
        jet.w[r][i] = w[3 * i + r].v;
        for (int a = 0; a < kVars; ++a) jet.dw[r][i][a] = w[3 * i + r].d[a];
      }
    }
  } else {
    using D1 = Dual<double, kVars>;
    using D2 = Dual<D1, kVars>;
    auto variable = [](double value, int k) {
      D2 x(D1::Variable(value, k));
      x.d[k] = D1(1.0);
      return x;
    };
    std::array<D2, Legs> theta;
    const D2 phi = variable(q[core::kPhi], 0);
    for (int i = 0; i < Legs; ++i) theta[i] = variable(q[core::ThetaIndex(i)], i + 1);
    std::array<D2, 3 * Legs> w;
    core::BodyVelocities(model, phi, theta.data(), w.data());
    for (int i = 0; i < Legs; ++i) {
      for (int r = 0; r < 3; ++r) {
        const D2& x = w[3 * i + r];
        jet.w[r][i] = x.v.v;
        for (int a = 0; a < kVars; ++a) {
          jet.dw[r][i][a] = x.v.d[a];
          for (int b = 0; b < kVars; ++b) jet.d2w[r][i][a][b] = x.d[a].d[b];
        }
      }
    }
  }
}

// P_i and G_{ia} = ∂P_i/∂s_a from the jet; p is the costate (3 + Legs values).
template <int Legs>
void Momenta(const ModelJet<Legs>& jet, const double* p, double* P, double (*G)[Legs + 1]) {
  for (int i = 0; i < Legs; ++i) {
    P[i] = p[3 + i];
    for (int r = 0; r < 3; ++r) P[i] += p[r] * jet.w[r][i];
    if (G == nullptr) continue;
    for (int a = 0; a <= Legs; ++a) {
      G[i][a] = 0.0;
      for (int r = 0; r < 3; ++r) G[i][a] += p[r] * jet.dw[r][i][a];
    }
  }
}

// F_i[k] for k in 0..2+Legs.
template <int Legs>
double FieldComponent(const ModelJet<Legs>& jet, int i, int k) {
  return k < 3 ? jet.w[k][i] : (k - 3 == i ? 1.0 : 0.0);
}

// Leg i takes part in the Hamiltonian when bit i of `active` is set (docs/box.md: on a
// boundary arc the frozen leg's momentum drops out of H).
inline double ActiveFactor(unsigned active, int leg) { return (active >> leg) & 1u ? 1.0 : 0.0; }

template <int Legs>
void VectorFieldKernel(const core::SwimmerModel& model, unsigned active, const double* z, double* f,
                       double* jacobian) {
  constexpr int kState = 3 + Legs, kDim = 2 * kState, kVars = Legs + 1;
  ModelJet<Legs> jet;
  if (jacobian) {
    EvaluateModelJet<Legs, 2>(model, z, jet);
  } else {
    EvaluateModelJet<Legs, 1>(model, z, jet);
  }
  const double* p = z + kState;
  double P[Legs], G[Legs][kVars], A[Legs];
  Momenta<Legs>(jet, p, P, G);
  // An inactive leg contributes nothing: its P_i and ∂P_i/∂s vanish from every term below.
  for (int i = 0; i < Legs; ++i) {
    A[i] = ActiveFactor(active, i);
    P[i] *= A[i];
    for (int a = 0; a < kVars; ++a) G[i][a] *= A[i];
  }
  // dq/dt = Σ P_i F_i; dp/dt = −Σ P_i ∂P_i/∂q (x, y do not enter).
  for (int k = 0; k < kState; ++k) {
    double sum = 0.0;
    for (int i = 0; i < Legs; ++i) sum += P[i] * FieldComponent(jet, i, k);
    f[k] = sum;
  }
  f[kState + core::kX] = 0.0;
  f[kState + core::kY] = 0.0;
  for (int a = 0; a < kVars; ++a) {
    double sum = 0.0;
    for (int i = 0; i < Legs; ++i) sum += P[i] * G[i][a];
    f[kState + 2 + a] = -sum;
  }
  if (!jacobian) return;
  auto J = [jacobian](int row, int col) -> double& { return jacobian[row + kDim * col]; };
  for (int j = 0; j < kDim * kDim; ++j) jacobian[j] = 0.0;
  for (int k = 0; k < kState; ++k) {
    // ∂(dq_k/dt)/∂s_a = Σ_i F_i[k] G_ia + P_i ∂_a F_i[k].
    for (int a = 0; a < kVars; ++a) {
      double sum = 0.0;
      for (int i = 0; i < Legs; ++i) {
        sum += FieldComponent(jet, i, k) * G[i][a];
        if (k < 3) sum += P[i] * jet.dw[k][i][a];
      }
      J(k, 2 + a) = sum;
    }
    // ∂(dq_k/dt)/∂p_m = Σ_i F_i[k] F_i[m].
    for (int m = 0; m < kState; ++m) {
      double sum = 0.0;
      for (int i = 0; i < Legs; ++i) {
        sum += A[i] * FieldComponent(jet, i, k) * FieldComponent(jet, i, m);
      }
      J(k, kState + m) = sum;
    }
  }
  for (int a = 0; a < kVars; ++a) {
    // ∂(dp_a/dt)/∂s_b = −Σ_i G_ia G_ib + P_i Σ_r p_r ∂_a∂_b w_ri.
    for (int b = 0; b < kVars; ++b) {
      double sum = 0.0;
      for (int i = 0; i < Legs; ++i) {
        double second = 0.0;
        for (int r = 0; r < 3; ++r) second += p[r] * jet.d2w[r][i][a][b];
        sum += G[i][a] * G[i][b] + P[i] * second;
      }
      J(kState + 2 + a, 2 + b) = -sum;
    }
    // ∂(dp_a/dt)/∂p = −(∂(dq/dt)/∂s_a)ᵀ (the Hessian of H is symmetric).
    for (int m = 0; m < kState; ++m) J(kState + 2 + a, kState + m) = -J(m, 2 + a);
  }
}

template <typename Kernel>
auto DispatchLegs(int legs, Kernel&& kernel) {
  switch (legs) {
    case 1:
      return kernel(std::integral_constant<int, 1>{});
    case 2:
      return kernel(std::integral_constant<int, 2>{});
    case 3:
      return kernel(std::integral_constant<int, 3>{});
    case 4:
      return kernel(std::integral_constant<int, 4>{});
    case 5:
      return kernel(std::integral_constant<int, 5>{});
    default:
      return kernel(std::integral_constant<int, 6>{});
  }
}

}  // namespace

NormalHamiltonian::NormalHamiltonian(const core::SwimmerModel& model, unsigned active_legs)
    : model_(model) {
  core::ValidateModel(model);
  if (model.legs > core::kMaxLegs) {
    throw core::InputError("the Hamiltonian flows support 1.." + std::to_string(core::kMaxLegs) +
                           " legs, got " + std::to_string(model.legs));
  }
  active_legs_ = active_legs & ((1u << model.legs) - 1u);
}

double NormalHamiltonian::Value(const double* z) const {
  std::array<double, core::kMaxLegs> u;
  Controls(z, u.data());
  double h = 0.0;
  for (int leg = 0; leg < model_.legs; ++leg) h += 0.5 * u[leg] * u[leg];
  return h;
}

void NormalHamiltonian::Controls(const double* z, double* u) const {
  const int d = model_.state_dim();
  std::array<double, core::kMaxStateDim> field;
  for (int leg = 0; leg < model_.legs; ++leg) {
    core::ControlField(model_, leg, z, field.data());
    u[leg] = ActiveFactor(active_legs_, leg) * Pairing(d, z + d, field.data());
  }
}

double NormalHamiltonian::Momentum(const double* z, int leg) const {
  const int d = model_.state_dim();
  std::array<double, core::kMaxStateDim> field;
  core::ControlField(model_, leg, z, field.data());
  return Pairing(d, z + d, field.data());
}

void NormalHamiltonian::MomentumGradient(const double* z, int leg, double* gradient) const {
  using D = core::Dual<double, 2 * core::kMaxStateDim>;
  const int d = model_.state_dim();
  std::array<D, 2 * core::kMaxStateDim> zd;
  for (int k = 0; k < 2 * d; ++k) zd[k] = D::Variable(z[k], k);
  std::array<D, core::kMaxStateDim> field;
  core::ControlField(model_, leg, zd.data(), field.data());
  const D P = Pairing(d, zd.data() + d, field.data());
  for (int k = 0; k < 2 * d; ++k) gradient[k] = P.d[k];
}

void NormalHamiltonian::VectorField(const double* z, double* f) const {
  DispatchLegs(model_.legs, [&](auto legs) {
    VectorFieldKernel<legs.value>(model_, active_legs_, z, f, nullptr);
  });
}

void NormalHamiltonian::VectorFieldAndJacobian(const double* z, double* f, double* jacobian) const {
  DispatchLegs(model_.legs, [&](auto legs) {
    VectorFieldKernel<legs.value>(model_, active_legs_, z, f, jacobian);
  });
}

Eigen::VectorXd HamiltonianVectorField(const NormalHamiltonian& h, const Eigen::VectorXd& z) {
  Eigen::VectorXd f(h.dim());
  h.VectorField(z.data(), f.data());
  return f;
}

Eigen::MatrixXd HamiltonianJacobian(const NormalHamiltonian& h, const Eigen::VectorXd& z) {
  Eigen::VectorXd f(h.dim());
  Eigen::MatrixXd jacobian(h.dim(), h.dim());
  h.VectorFieldAndJacobian(z.data(), f.data(), jacobian.data());
  return jacobian;
}

}  // namespace nauplius::hamiltonian
