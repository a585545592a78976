// The n-leg slender-body swimmer of docs/model.md §1–§2: state layout q = (x, y, φ, θ1..θn), the
// resistance matrix M(α) and forcing K_i(α), and the control fields F_i = (M⁻¹K_i, e_i).
// Everything is written once, templated on the scalar type, so that dual numbers (dual.h)
// give exact derivatives of any order; the closed forms of the paper live elsewhere
// (closed_form_fields.h) and only serve as an independent check.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>

namespace nauplius::core {

// Largest number of legs the fixed-capacity buffers below support.
// The one limit on legs for the whole program (docs/guarantees.md, "Limits": legs 1..6).
inline constexpr int kMaxLegs = 6;
inline constexpr int kMaxStateDim = 3 + kMaxLegs;

// State indices (docs/model.md §1).
inline constexpr int kX = 0;
inline constexpr int kY = 1;
inline constexpr int kPhi = 2;
inline constexpr int ThetaIndex(int leg) { return 3 + leg; }  // leg = 0..n-1

// The (3,3) entry of M as printed in the paper (docs/model.md (2.2)). With it the one- and
// two-leg closed forms are reproduced exactly; it is the default for n ≤ 3 (DefaultModel).
inline constexpr double kRotationalResistance = 2.0;
// The (3,3) entry resistive-force theory gives for n unit legs on a body of negligible size,
// Σ_i ∫₀¹ 2 s² ds = 2n/3 (docs/model.md §10): the printed 2 only for n = 3.
inline constexpr double DerivedRotationalResistance(int legs) { return 2.0 * legs / 3.0; }

// Immutable model description. legs: 1..kMaxLegs.
struct SwimmerModel {
  int legs = 2;
  double rotational_resistance = kRotationalResistance;

  int state_dim() const { return 3 + legs; }
};

// The model of `legs` legs with its default M33: the paper's 2 for n ≤ 3 (the derived value at
// n = 3), the derived 2n/3 for n ≥ 4, where 2 makes M(α) singular (docs/model.md §10).
SwimmerModel DefaultModel(int legs);

// Throws std::invalid_argument when legs is outside 1..kMaxLegs or M33 ≤ n/2: M(α) is
// positive definite at every configuration exactly when M33 > n/2 (aligned legs attain the
// bound, docs/model.md §10).
void ValidateModel(const SwimmerModel& model);

// M(α) (upper triangle; M33 constant) and the forcing vectors K_i = (sin α_i, −cos α_i, −2/3)
// at one configuration, docs/model.md §2. α_i = θ_i + φ.
template <typename S>
struct ResistanceSystem {
  S m11, m12, m13, m22, m23;
  double m33;
  std::array<S, kMaxLegs> k1, k2;  // first two components of K_i; the third is kLegTorque
};
inline constexpr double kLegTorque = -2.0 / 3.0;

template <typename S>
ResistanceSystem<S> AssembleResistanceSystem(const SwimmerModel& model, const S& phi,
                                             const S* theta) {
  using std::cos;
  using std::sin;
  ResistanceSystem<S> sys;
  S s11(0.0), s22(0.0), s12(0.0), s1(0.0), c1(0.0);
  for (int i = 0; i < model.legs; ++i) {
    const S alpha = theta[i] + phi;
    const S sa = sin(alpha), ca = cos(alpha);
    s11 += sa * sa;
    s22 += ca * ca;
    s12 += sa * ca;
    s1 += sa;
    c1 += ca;
    sys.k1[i] = sa;
    sys.k2[i] = -ca;
  }
  // M = [[Σ(1+s²), −Σsc, −Σs], [−Σsc, Σ(1+c²), Σc], [−Σs, Σc, M33]].
  sys.m11 = s11 + double(model.legs);
  sys.m22 = s22 + double(model.legs);
  sys.m12 = -s12;
  sys.m13 = -s1;
  sys.m23 = c1;
  sys.m33 = model.rotational_resistance;
  return sys;
}

// Body velocities w_i = M(α)⁻¹ K_i(α) ∈ R³ (the (x, y, φ) part of F_i), docs/model.md §2.
// phi: body orientation; theta: n leg angles; w: 3·n values, w[3*i + r] = (M⁻¹K_i)_r.
// Depends on (φ, θ) only. The 3×3 system is solved by the adjugate, which is exact in
// any scalar type (M is symmetric positive definite, det M > 0).
template <typename S>
void BodyVelocities(const SwimmerModel& model, const S& phi, const S* theta, S* w) {
  const ResistanceSystem<S> m = AssembleResistanceSystem(model, phi, theta);
  const S a11 = m.m22 * m.m33 - m.m23 * m.m23;
  const S a12 = m.m13 * m.m23 - m.m12 * m.m33;
  const S a13 = m.m12 * m.m23 - m.m13 * m.m22;
  const S a22 = m.m11 * m.m33 - m.m13 * m.m13;
  const S a23 = m.m12 * m.m13 - m.m11 * m.m23;
  const S a33 = m.m11 * m.m22 - m.m12 * m.m12;
  const S inv_det = 1.0 / (m.m11 * a11 + m.m12 * a12 + m.m13 * a13);
  for (int i = 0; i < model.legs; ++i) {
    const S& k1 = m.k1[i];
    const S& k2 = m.k2[i];
    w[3 * i + 0] = (a11 * k1 + a12 * k2 + kLegTorque * a13) * inv_det;
    w[3 * i + 1] = (a12 * k1 + a22 * k2 + kLegTorque * a23) * inv_det;
    w[3 * i + 2] = (a13 * k1 + a23 * k2 + kLegTorque * a33) * inv_det;
  }
}

// Control field F_leg(q) = (M⁻¹K_leg, e_leg) ∈ R^{3+n}. q, out: state_dim() values.
template <typename S>
void ControlField(const SwimmerModel& model, int leg, const S* q, S* out) {
  std::array<S, 3 * kMaxLegs> w;
  BodyVelocities(model, q[kPhi], q + 3, w.data());
  out[kX] = w[3 * leg + 0];
  out[kY] = w[3 * leg + 1];
  out[kPhi] = w[3 * leg + 2];
  for (int j = 0; j < model.legs; ++j) out[ThetaIndex(j)] = S(j == leg ? 1.0 : 0.0);
}

// The control field F_{leg+1} as a vector field object, usable in Lie brackets (lie_brackets.h).
struct ControlFieldOf {
  const SwimmerModel* model;
  int leg;
  int dim() const { return model->state_dim(); }
  template <typename S>
  void operator()(const S* q, S* out) const {
    ControlField(*model, leg, q, out);
  }
};

// All control fields at q as the columns of a (3+n)×n matrix. q: size 3+n.
// Throws std::invalid_argument on a size mismatch or an invalid model.
Eigen::MatrixXd ControlFields(const SwimmerModel& model,
                              const Eigen::Ref<const Eigen::VectorXd>& q);

// The resistance matrix M(α) (3×3) and the forcing vectors K_i (3×n) of docs/model.md §2,
// exposed for tests and documentation. q: size 3+n.
Eigen::Matrix3d ResistanceMatrix(const SwimmerModel& model,
                                 const Eigen::Ref<const Eigen::VectorXd>& q);
Eigen::MatrixXd ForcingVectors(const SwimmerModel& model,
                               const Eigen::Ref<const Eigen::VectorXd>& q);

}  // namespace nauplius::core
