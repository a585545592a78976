// Boundary conditions of the normal two-leg problem (docs/model.md §6, docs/cli.md "--bc"): which
// components of q(0), q(T) are fixed, free or coupled, the boundary equations they impose and
// the transversality conditions that go with them, and which continuous symmetries (§2) the
// specification leaves unbroken.
//
// Every equation of the grammar involves one component c, as a·c(0) + b·c(T) = v. Per
// component the equations span a subspace S_c of R² of dimension r ≤ 2; transversality
// (−p_c(0), p_c(T)) ∈ S_c adds 2 − r equations, so each component always contributes exactly
// two equations and the count of equations equals the 10 unknowns of z(0). A third equation
// for a component, or two dependent ones, is an input error (duplicate or contradictory).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace nauplius::shooting {

inline constexpr int kComponents = 5;      // x, y, phi, theta1, theta2
inline constexpr int kPhaseDim = 10;       // z = (q, p)
const char* ComponentName(int component);  // "x", "y", "phi", "theta1", "theta2"

// a·c(0) + b·c(T) = value for component c (0..4).
// The largest |value| a boundary equation may have (x(T)=1e308 used to overflow inside the
// far-target homotopy after seconds of work).
inline constexpr double kMaxBoundaryValue = 1e6;

struct BoundaryEquation {
  int component = 0;
  double at_start = 0.0;  // a
  double at_end = 0.0;    // b
  double value = 0.0;     // v
  std::string text;       // as written (or "x(0)=0 (implied)")
  bool implied = false;
  std::string lhs() const;  // "x(T)", "phi(0)", ...
};

// The 10 equations on (z(0), z(T)) as A0·z(0) + AT·z(T) = rhs, with a label per row.
struct BoundarySystem {
  Eigen::Matrix<double, 10, 10> start = Eigen::Matrix<double, 10, 10>::Zero();
  Eigen::Matrix<double, 10, 10> end = Eigen::Matrix<double, 10, 10>::Zero();
  Eigen::Matrix<double, 10, 1> rhs = Eigen::Matrix<double, 10, 1>::Zero();
  std::vector<std::string> labels;
  std::vector<bool> transversality;  // row is a transversality condition
  std::vector<int> equation_row;     // row of BoundaryConditions::equations()[j]
};

class BoundaryConditions {
 public:
  // Parses the docs/cli.md grammar: comma- or semicolon-separated items `c(0)=v`, `c(T)=v`,
  // `c(T)=c(0)`, `c(T)=c(0)+v`, `c(T)=c(0)-v`, and `stroke`; values are expressions
  // (value_expression.h). x(0) = 0 and y(0) = 0 are implied unless given.
  // Throws std::invalid_argument naming the offending item for malformed text, unknown
  // components, couplings between different components, and duplicate, contradictory or too
  // many equations for one component.
  static BoundaryConditions Parse(std::string_view text);

  const std::vector<BoundaryEquation>& equations() const { return equations_; }

  // The 10 boundary and transversality equations (docs/model.md §6).
  BoundarySystem System() const;

  // Canonical text, re-parseable ("x(T)=0.1, y(T)=0.1, theta1(T)=theta1(0), ...").
  std::string ToText() const;

  // Invariance of the equations under the continuous symmetries of docs/model.md §2. The
  // symmetries that matter here form the group {B^c R^τ}: the body-label shift B^c
  // (φ+c, θ−c) and the plane rotation R^τ about the origin (φ+τ, (x, y) and (p_x, p_y)
  // rotated by τ). B^c R^τ maps solutions to solutions iff: c + τ = 0 unless every φ equation
  // is shift-invariant; c = 0 unless every θ equation is; τ = 0 unless the x, y equations are
  // rotation-invariant.
  bool phi_shift_invariant() const;       // every φ equation has a + b = 0
  bool theta_shift_invariant() const;     // every θ1, θ2 equation has a + b = 0
  bool plane_rotation_invariant() const;  // (x,y)(0) = 0 and (x,y)(T) both free or both 0
  // The time shift along periodic solutions (composed with a body-label shift where φ(0) is
  // fixed): θ1, θ2 periodic (c(T) = c(0) + 2πk) and φ coupled, periodic (2πk), or fixed at both
  // ends 2πk apart, or with any offset when (x, y)(T) are both free.
  bool has_time_shift_symmetry() const;
  // How far the BC is from that symmetry: 0 when it has it, the distance of the φ offset to
  // the nearest 2πk when only that breaks it (a near-symmetric problem, nearly singular),
  // infinity when the legs are not periodic or φ is otherwise constrained.
  double time_shift_defect() const;
  // The nearest BC with that symmetry (the φ offset moved to the nearest 2πk), when the defect
  // is finite.
  std::optional<BoundaryConditions> NearestTimeShiftSymmetric() const;

  // True when c(0) (resp. c(T)) has a fixed value, i.e. an equation with b = 0 (resp. a = 0).
  bool fixed_at_start(int component) const;
  bool fixed_at_end(int component) const;

  // The equation whose left side is `lhs` ("phi(T)", "x(T)"): its index, for sweeps.
  // Throws std::invalid_argument if there is none.
  int FindEquation(std::string_view lhs) const;
  // Changes the value v of equation `index`.
  void SetValue(int index, double value);

 private:
  void Validate() const;
  std::vector<BoundaryEquation> equations_;
};

}  // namespace nauplius::shooting
