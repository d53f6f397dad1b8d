#pragma once
// Central finite differences: the reference every analytic or AD derivative is tested against.
#include <Eigen/Core>
#include <cmath>

namespace quadnav::numdiff {

/// Step used for variable x_i: h·max(1, |x_i|).
inline double stepFor(double xi, double h) { return h * std::max(1.0, std::abs(xi)); }

/// J ≈ ∂F/∂x by central differences, F: R^n → R^m given as `F(x) -> Eigen::VectorXd`.
template <typename F>
Eigen::MatrixXd jacobian(const F& fun, const Eigen::VectorXd& x, double h = 1e-6) {
  const Eigen::VectorXd f0 = fun(x);
  Eigen::MatrixXd J(f0.size(), x.size());
  Eigen::VectorXd xp = x;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double hi = stepFor(x[i], h);
    xp[i] = x[i] + hi;
    const Eigen::VectorXd fp = fun(xp);
    xp[i] = x[i] - hi;
    const Eigen::VectorXd fm = fun(xp);
    xp[i] = x[i];
    J.col(i) = (fp - fm) / (2.0 * hi);
  }
  return J;
}

/// ∇²φ(x) ≈ central differences of the scalar function `phi(x) -> double` (symmetrised).
template <typename F>
Eigen::MatrixXd hessian(const F& phi, const Eigen::VectorXd& x, double h = 1e-4) {
  const Eigen::Index n = x.size();
  Eigen::MatrixXd H(n, n);
  Eigen::VectorXd y = x;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = i; j < n; ++j) {
      const double hi = stepFor(x[i], h), hj = stepFor(x[j], h);
      auto at = [&](double si, double sj) {
        y = x;
        y[i] += si * hi;
        y[j] += sj * hj;
        return phi(y);
      };
      H(i, j) = H(j, i) = (at(1, 1) - at(1, -1) - at(-1, 1) + at(-1, -1)) / (4.0 * hi * hj);
    }
  }
  return H;
}

}  // namespace quadnav::numdiff
