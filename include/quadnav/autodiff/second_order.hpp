#pragma once
// Second-order forward-mode automatic differentiation: a value with its gradient and Hessian
// with respect to N seed variables. Used for the exact Hessian of the Lagrangian.
#include <Eigen/Core>
#include <cmath>

namespace quadnav {

/// v, ∇v ∈ R^N and ∇²v ∈ R^{N×N}, propagated exactly by the chain rule. The Hessian is
/// symmetric and stored packed (upper triangle, row by row: N(N+1)/2 entries).
template <int N>
struct SecondOrder {
  static constexpr int kPacked = N * (N + 1) / 2;
  using Vec = Eigen::Matrix<double, N, 1>;
  using Packed = Eigen::Matrix<double, kPacked, 1>;
  using Mat = Eigen::Matrix<double, N, N>;
  double v = 0.0;
  Vec g = Vec::Zero();
  Packed h = Packed::Zero();

  SecondOrder() = default;
  SecondOrder(double value) : v(value) {}  // NOLINT: constants convert implicitly
  /// The i-th seed variable with value `value`.
  static SecondOrder variable(double value, int i) {
    SecondOrder a(value);
    a.g[i] = 1.0;
    return a;
  }
  /// The full symmetric Hessian.
  Mat hessian() const {
    Mat H;
    int e = 0;
    for (int i = 0; i < N; ++i)
      for (int j = i; j < N; ++j) H(i, j) = H(j, i) = h[e++];
    return H;
  }

  SecondOrder& operator+=(const SecondOrder& b) {
    v += b.v;
    g += b.g;
    h += b.h;
    return *this;
  }
  SecondOrder& operator-=(const SecondOrder& b) {
    v -= b.v;
    g -= b.g;
    h -= b.h;
    return *this;
  }
  SecondOrder& operator*=(const SecondOrder& b) { return *this = *this * b; }
  SecondOrder& operator/=(const SecondOrder& b) { return *this = *this / b; }
  SecondOrder& operator*=(double s) {
    v *= s;
    g *= s;
    h *= s;
    return *this;
  }

  friend SecondOrder operator-(const SecondOrder& a) { return apply(a, -a.v, -1.0, 0.0); }
  friend SecondOrder operator+(SecondOrder a, const SecondOrder& b) { return a += b; }
  friend SecondOrder operator-(SecondOrder a, const SecondOrder& b) { return a -= b; }
  friend SecondOrder operator+(SecondOrder a, double s) {
    a.v += s;
    return a;
  }
  friend SecondOrder operator+(double s, SecondOrder a) {
    a.v += s;
    return a;
  }
  friend SecondOrder operator-(SecondOrder a, double s) {
    a.v -= s;
    return a;
  }
  friend SecondOrder operator-(double s, const SecondOrder& a) {
    return apply(a, s - a.v, -1.0, 0.0);
  }
  friend SecondOrder operator*(SecondOrder a, double s) { return a *= s; }
  friend SecondOrder operator*(double s, SecondOrder a) { return a *= s; }
  friend SecondOrder operator/(SecondOrder a, double s) { return a *= 1.0 / s; }
  friend SecondOrder operator/(double s, const SecondOrder& a) {
    const double inv = 1.0 / a.v;
    return apply(a, s * inv, -s * inv * inv, 2.0 * s * inv * inv * inv);
  }
  friend SecondOrder operator*(const SecondOrder& a, const SecondOrder& b) {
    SecondOrder c;
    c.v = a.v * b.v;
    c.g = a.v * b.g + b.v * a.g;
    c.h = a.v * b.h + b.v * a.h;
    int e = 0;
    for (int i = 0; i < N; ++i)
      for (int j = i; j < N; ++j, ++e) c.h[e] += a.g[i] * b.g[j] + b.g[i] * a.g[j];
    return c;
  }
  friend SecondOrder operator/(const SecondOrder& a, const SecondOrder& b) { return a * (1.0 / b); }

  /// φ(a) for a scalar function with value f0 = φ(a.v), slope f1 and curvature f2 at a.v.
  static SecondOrder apply(const SecondOrder& a, double f0, double f1, double f2) {
    SecondOrder c;
    c.v = f0;
    c.g = f1 * a.g;
    c.h = f1 * a.h;
    if (f2 != 0.0) {
      int e = 0;
      for (int i = 0; i < N; ++i) {
        const double gi = f2 * a.g[i];
        for (int j = i; j < N; ++j, ++e) c.h[e] += gi * a.g[j];
      }
    }
    return c;
  }
};

template <int N>
SecondOrder<N> sin(const SecondOrder<N>& a) {
  const double s = std::sin(a.v), c = std::cos(a.v);
  return SecondOrder<N>::apply(a, s, c, -s);
}
template <int N>
SecondOrder<N> cos(const SecondOrder<N>& a) {
  const double s = std::sin(a.v), c = std::cos(a.v);
  return SecondOrder<N>::apply(a, c, -s, -c);
}
template <int N>
SecondOrder<N> tan(const SecondOrder<N>& a) {
  const double t = std::tan(a.v), d = 1.0 + t * t;
  return SecondOrder<N>::apply(a, t, d, 2.0 * t * d);
}
template <int N>
SecondOrder<N> exp(const SecondOrder<N>& a) {
  const double e = std::exp(a.v);
  return SecondOrder<N>::apply(a, e, e, e);
}
template <int N>
SecondOrder<N> log(const SecondOrder<N>& a) {
  return SecondOrder<N>::apply(a, std::log(a.v), 1.0 / a.v, -1.0 / (a.v * a.v));
}

}  // namespace quadnav

namespace Eigen {
template <int N>
struct NumTraits<quadnav::SecondOrder<N>> : NumTraits<double> {
  using Real = quadnav::SecondOrder<N>;
  using NonInteger = quadnav::SecondOrder<N>;
  using Nested = quadnav::SecondOrder<N>;
  using Literal = double;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 1,
    AddCost = 3 * N * N,
    MulCost = 6 * N * N
  };
};
template <int N, typename BinOp>
struct ScalarBinaryOpTraits<quadnav::SecondOrder<N>, double, BinOp> {
  using ReturnType = quadnav::SecondOrder<N>;
};
template <int N, typename BinOp>
struct ScalarBinaryOpTraits<double, quadnav::SecondOrder<N>, BinOp> {
  using ReturnType = quadnav::SecondOrder<N>;
};
}  // namespace Eigen
