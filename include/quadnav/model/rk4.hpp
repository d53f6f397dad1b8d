#pragma once
// Classic fourth-order Runge-Kutta step, generic over any ẋ = f(x, u) and scalar type.
#include <Eigen/Core>

namespace quadnav {

/// One RK4 step of length h [s] with u held constant (zero-order hold).
/// `f(x, u)` returns ẋ with the type of x; X is any fixed-size Eigen vector type.
template <typename F, typename X, typename U>
X rk4Step(const F& f, const X& x, const U& u, double h) {
  const X k1 = f(x, u);
  const X k2 = f(X(x + k1 * (0.5 * h)), u);
  const X k3 = f(X(x + k2 * (0.5 * h)), u);
  const X k4 = f(X(x + k3 * h), u);
  return x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
}

/// `n` RK4 sub-steps of length h/n each.
template <typename F, typename X, typename U>
X rk4Steps(const F& f, const X& x, const U& u, double h, int n) {
  X y = x;
  for (int i = 0; i < n; ++i) y = rk4Step(f, y, u, h / n);
  return y;
}

}  // namespace quadnav
