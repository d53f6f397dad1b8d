#include <gtest/gtest.h>

#include "quadnav/autodiff/second_order.hpp"
#include "quadnav/numdiff/finite_differences.hpp"

namespace quadnav {
namespace {

// φ(a, b, c) mixes every operation the model uses.
template <typename T>
T phi(const T& a, const T& b, const T& c) {
  using std::cos;
  using std::exp;
  using std::log;
  using std::sin;
  using std::tan;
  return sin(a) * cos(b) / (2.0 + c * c) + tan(0.3 * a - b) -
         1.5 * exp(0.2 * c) * log(3.0 + a * b) + (4.0 - a) / (1.0 + b * b) - c;
}

TEST(SecondOrder, GradientAndHessianMatchFiniteDifferences) {
  const Eigen::Vector3d x(0.3, -0.7, 1.1);
  using SO = SecondOrder<3>;
  const SO r = phi(SO::variable(x[0], 0), SO::variable(x[1], 1), SO::variable(x[2], 2));
  auto f = [](const Eigen::VectorXd& y) { return phi(y[0], y[1], y[2]); };
  EXPECT_NEAR(r.v, f(x), 1e-14);
  const Eigen::MatrixXd g = numdiff::jacobian(
      [&](const Eigen::VectorXd& y) { return Eigen::VectorXd::Constant(1, f(y)); }, x);
  EXPECT_LT((r.g.transpose() - g).cwiseAbs().maxCoeff(), 1e-8);
  const Eigen::MatrixXd H = numdiff::hessian(f, x);
  EXPECT_LT((r.hessian() - H).cwiseAbs().maxCoeff(), 1e-6);
}

}  // namespace
}  // namespace quadnav
