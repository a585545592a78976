// Forward-mode automatic differentiation: dual numbers v + Σ d_k ε_k with ε_j ε_k = 0.
// Nesting (Dual<Dual<double, N>, N>) gives exact higher derivatives; the Lie brackets of
// docs/model.md §4 and the Hamiltonian Jacobians of §3 are computed this way.
//
// Why not ceres::Jet: core/ must not depend on Ceres (STYLE.md), and hamiltonian/ needs the
// same derivatives. Why not Eigen::AutoDiffScalar: its expression templates nest poorly at the
// depth F10 needs (four levels). This type is a plain aggregate, so it never allocates.
#pragma once

#include <array>
#include <cmath>
#include <type_traits>

namespace nauplius::core {

template <typename T, int N>
struct Dual;

template <typename T>
struct IsDual : std::false_type {};
template <typename T, int N>
struct IsDual<Dual<T, N>> : std::true_type {};

// A coefficient that may multiply a Dual<T, N>: a plain number or its own value type.
template <typename A, typename T>
concept DualCoefficient = std::is_arithmetic_v<A> || std::is_same_v<A, T>;

// Value v and the N partial derivatives d. T may itself be a Dual (nesting).
template <typename T, int N>
struct Dual {
  T v{};
  std::array<T, N> d{};

  Dual() = default;
  // A constant: zero derivatives.
  template <DualCoefficient<T> A>
  Dual(const A& value) : v(static_cast<T>(value)) {}  // NOLINT: implicit on purpose
  Dual(const T& value, const std::array<T, N>& derivatives) : v(value), d(derivatives) {}

  // The k-th independent variable with value `value`.
  static Dual Variable(const T& value, int k) {
    Dual x(value);
    x.d[k] = T(1.0);
    return x;
  }

  Dual& operator+=(const Dual& b) {
    v += b.v;
    for (int k = 0; k < N; ++k) d[k] += b.d[k];
    return *this;
  }
  Dual& operator-=(const Dual& b) {
    v -= b.v;
    for (int k = 0; k < N; ++k) d[k] -= b.d[k];
    return *this;
  }
  Dual& operator*=(const Dual& b) {
    for (int k = 0; k < N; ++k) d[k] = d[k] * b.v + v * b.d[k];
    v *= b.v;
    return *this;
  }
  Dual& operator/=(const Dual& b) {
    const T inv = T(1.0) / b.v;
    v *= inv;
    for (int k = 0; k < N; ++k) d[k] = (d[k] - v * b.d[k]) * inv;
    return *this;
  }
  template <DualCoefficient<T> A>
  Dual& operator+=(const A& b) {
    v += b;
    return *this;
  }
  template <DualCoefficient<T> A>
  Dual& operator-=(const A& b) {
    v -= b;
    return *this;
  }
  template <DualCoefficient<T> A>
  Dual& operator*=(const A& b) {
    v *= b;
    for (int k = 0; k < N; ++k) d[k] *= b;
    return *this;
  }
  template <DualCoefficient<T> A>
  Dual& operator/=(const A& b) {
    return *this *= (T(1.0) / b);
  }
};

template <typename T, int N>
Dual<T, N> operator-(const Dual<T, N>& a) {
  Dual<T, N> r;
  r.v = -a.v;
  for (int k = 0; k < N; ++k) r.d[k] = -a.d[k];
  return r;
}
template <typename T, int N>
Dual<T, N> operator+(const Dual<T, N>& a) {
  return a;
}

#define NAUPLIUS_DUAL_BINARY(op)                              \
  template <typename T, int N>                                \
  Dual<T, N> operator op(Dual<T, N> a, const Dual<T, N>& b) { \
    a op## = b;                                               \
    return a;                                                 \
  }                                                           \
  template <typename T, int N, DualCoefficient<T> A>          \
  Dual<T, N> operator op(Dual<T, N> a, const A& b) {          \
    a op## = b;                                               \
    return a;                                                 \
  }
NAUPLIUS_DUAL_BINARY(+)
NAUPLIUS_DUAL_BINARY(-)
NAUPLIUS_DUAL_BINARY(*)
NAUPLIUS_DUAL_BINARY(/)
#undef NAUPLIUS_DUAL_BINARY

template <typename T, int N, DualCoefficient<T> A>
Dual<T, N> operator+(const A& a, Dual<T, N> b) {
  b += a;
  return b;
}
template <typename T, int N, DualCoefficient<T> A>
Dual<T, N> operator-(const A& a, const Dual<T, N>& b) {
  Dual<T, N> r = -b;
  r += a;
  return r;
}
template <typename T, int N, DualCoefficient<T> A>
Dual<T, N> operator*(const A& a, Dual<T, N> b) {
  b *= a;
  return b;
}
template <typename T, int N, DualCoefficient<T> A>
Dual<T, N> operator/(const A& a, const Dual<T, N>& b) {
  return Dual<T, N>(a) / b;
}

// Comparisons look at values only (used for branch decisions, never differentiated).
template <typename T, int N>
bool operator<(const Dual<T, N>& a, const Dual<T, N>& b) {
  return a.v < b.v;
}
template <typename T, int N>
bool operator>(const Dual<T, N>& a, const Dual<T, N>& b) {
  return a.v > b.v;
}

// Chain rule for a scalar function with value fv and derivative f1 at a.v.
template <typename T, int N>
Dual<T, N> ApplyChainRule(const Dual<T, N>& a, const T& fv, const T& f1) {
  Dual<T, N> r;
  r.v = fv;
  for (int k = 0; k < N; ++k) r.d[k] = f1 * a.d[k];
  return r;
}

template <typename T, int N>
Dual<T, N> sin(const Dual<T, N>& a) {
  using std::cos;
  using std::sin;
  return ApplyChainRule(a, T(sin(a.v)), T(cos(a.v)));
}
template <typename T, int N>
Dual<T, N> cos(const Dual<T, N>& a) {
  using std::cos;
  using std::sin;
  return ApplyChainRule(a, T(cos(a.v)), T(-sin(a.v)));
}
template <typename T, int N>
Dual<T, N> sqrt(const Dual<T, N>& a) {
  using std::sqrt;
  const T s = sqrt(a.v);
  return ApplyChainRule(a, s, T(0.5 / s));
}

// The value of a possibly nested dual as a double.
inline double ValueOf(double x) { return x; }
template <typename T, int N>
double ValueOf(const Dual<T, N>& x) {
  return ValueOf(x.v);
}

}  // namespace nauplius::core
