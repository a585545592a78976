// Second-order forward-mode automatic differentiation: a value with its gradient and Hessian in N
// variables, the Hessian stored once per unordered pair (N(N+1)/2 numbers). The same numbers
// as the nested Dual<Dual<double, N>, N> of dual.h, which stores every mixed derivative twice and
// the gradient twice and spends its products on both copies: for N = 4 a product here costs
// ~60 flops against ~400 (measured in benchmarks/README.md, "interior point").
//
// Used where the second derivatives of many small functions are needed every iteration (the
// direct transcription's interval steps, docs/box.md B8); dual.h stays the general tool (higher
// orders, Lie brackets).
#pragma once

#include <array>
#include <cmath>

namespace nauplius::core {

template <int N>
struct Jet {
  static constexpr int kPairs = N * (N + 1) / 2;
  double v = 0.0;
  std::array<double, N> g{};
  std::array<double, kPairs> h{};  // (i, j), j ≤ i, at Pair(i, j)

  Jet() = default;
  Jet(double value) : v(value) {}  // NOLINT: a constant, implicit on purpose

  // The k-th independent variable with value `value`.
  static Jet Variable(double value, int k) {
    Jet x(value);
    x.g[k] = 1.0;
    return x;
  }
  static constexpr int Pair(int i, int j) { return i >= j ? i * (i + 1) / 2 + j : Pair(j, i); }
  double hessian(int i, int j) const { return h[Pair(i, j)]; }

  Jet& operator+=(const Jet& b) {
    v += b.v;
    for (int k = 0; k < N; ++k) g[k] += b.g[k];
    for (int k = 0; k < kPairs; ++k) h[k] += b.h[k];
    return *this;
  }
  Jet& operator-=(const Jet& b) {
    v -= b.v;
    for (int k = 0; k < N; ++k) g[k] -= b.g[k];
    for (int k = 0; k < kPairs; ++k) h[k] -= b.h[k];
    return *this;
  }
  // (ab)'' = a b'' + b a'' + a' b'ᵀ + b' a'ᵀ.
  Jet& operator*=(const Jet& b) {
    for (int i = 0, e = 0; i < N; ++i) {
      for (int j = 0; j <= i; ++j, ++e) {
        h[e] = v * b.h[e] + b.v * h[e] + g[i] * b.g[j] + g[j] * b.g[i];
      }
    }
    for (int k = 0; k < N; ++k) g[k] = v * b.g[k] + b.v * g[k];
    v *= b.v;
    return *this;
  }
  Jet& operator/=(const Jet& b) { return *this *= Reciprocal(b); }
  Jet& operator+=(double b) {
    v += b;
    return *this;
  }
  Jet& operator-=(double b) {
    v -= b;
    return *this;
  }
  Jet& operator*=(double b) {
    v *= b;
    for (int k = 0; k < N; ++k) g[k] *= b;
    for (int k = 0; k < kPairs; ++k) h[k] *= b;
    return *this;
  }
  Jet& operator/=(double b) { return *this *= 1.0 / b; }

  // f(a) for f with value f0 and derivatives f1, f2 at a.v: (f∘a)'' = f1 a'' + f2 a' a'ᵀ.
  static Jet Compose(const Jet& a, double f0, double f1, double f2) {
    Jet r(f0);
    for (int i = 0, e = 0; i < N; ++i) {
      for (int j = 0; j <= i; ++j, ++e) r.h[e] = f1 * a.h[e] + f2 * a.g[i] * a.g[j];
    }
    for (int k = 0; k < N; ++k) r.g[k] = f1 * a.g[k];
    return r;
  }
  static Jet Reciprocal(const Jet& a) {
    const double inv = 1.0 / a.v;
    return Compose(a, inv, -inv * inv, 2 * inv * inv * inv);
  }
};

template <int N>
Jet<N> operator-(Jet<N> a) {
  a *= -1.0;
  return a;
}

#define NAUPLIUS_JET_BINARY(op)                   \
  template <int N>                                \
  Jet<N> operator op(Jet<N> a, const Jet<N>& b) { \
    a op## = b;                                   \
    return a;                                     \
  }                                               \
  template <int N>                                \
  Jet<N> operator op(Jet<N> a, double b) {        \
    a op## = b;                                   \
    return a;                                     \
  }
NAUPLIUS_JET_BINARY(+)
NAUPLIUS_JET_BINARY(-)
NAUPLIUS_JET_BINARY(*)
NAUPLIUS_JET_BINARY(/)
#undef NAUPLIUS_JET_BINARY

template <int N>
Jet<N> operator+(double a, Jet<N> b) {
  b += a;
  return b;
}
template <int N>
Jet<N> operator-(double a, const Jet<N>& b) {
  Jet<N> r = -b;
  r += a;
  return r;
}
template <int N>
Jet<N> operator*(double a, Jet<N> b) {
  b *= a;
  return b;
}
template <int N>
Jet<N> operator/(double a, const Jet<N>& b) {
  return a * Jet<N>::Reciprocal(b);
}

template <int N>
Jet<N> sin(const Jet<N>& a) {
  const double s = std::sin(a.v), c = std::cos(a.v);
  return Jet<N>::Compose(a, s, c, -s);
}
template <int N>
Jet<N> cos(const Jet<N>& a) {
  const double s = std::sin(a.v), c = std::cos(a.v);
  return Jet<N>::Compose(a, c, -s, -c);
}
template <int N>
Jet<N> sqrt(const Jet<N>& a) {
  const double r = std::sqrt(a.v);
  return Jet<N>::Compose(a, r, 0.5 / r, -0.25 / (r * a.v));
}

}  // namespace nauplius::core
