#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include "quadnav/autodiff/second_order.hpp"
#include "quadnav/model/discrete_model.hpp"

namespace quadnav {

template State dynamics<double, double>(const State&, const Input&, const Params&);
template State discreteStep<double, double>(const State&, const Input&, const Params&, double);

State discreteStepJacobian(const State& x, const Input& u, const Params& th, double h,
                           StateJacobian& J) {
  using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, kNx + kNu, 1>>;
  StateT<AD> xa;
  InputT<AD> ua;
  for (int i = 0; i < kNx; ++i) xa[i] = AD(x[i], kNx + kNu, i);
  for (int i = 0; i < kNu; ++i) ua[i] = AD(u[i], kNx + kNu, kNx + i);
  const StateT<AD> y = discreteStep<AD, double>(xa, ua, th, h);
  State out;
  for (int i = 0; i < kNx; ++i) {
    out[i] = y[i].value();
    J.row(i) = y[i].derivatives().transpose();
  }
  return out;
}

State discreteStepFullJacobian(const State& x, const Input& u, const Params& th, double h,
                               StateJacobian& Jxu, ParamJacobian& Jth) {
  constexpr int n = kNx + kNu + kNtheta;
  using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, n, 1>>;
  StateT<AD> xa;
  InputT<AD> ua;
  ParamsT<AD> tha;
  for (int i = 0; i < kNx; ++i) xa[i] = AD(x[i], n, i);
  for (int i = 0; i < kNu; ++i) ua[i] = AD(u[i], n, kNx + i);
  for (int i = 0; i < kNtheta; ++i) tha[i] = AD(th[i], n, kNx + kNu + i);
  const StateT<AD> y = discreteStep<AD, AD>(xa, ua, tha, h);
  State out;
  for (int i = 0; i < kNx; ++i) {
    out[i] = y[i].value();
    Jxu.row(i) = y[i].derivatives().head<kNx + kNu>().transpose();
    Jth.row(i) = y[i].derivatives().tail<kNtheta>().transpose();
  }
  return out;
}

double discreteStepLagrangianHessian(const State& x, const Input& u, const Params& th, double h,
                                     const State& lambda, NonlinearHessian& H) {
  using SO = SecondOrder<kNonlinearVars>;
  StateT<SO> xs;
  InputT<SO> us;
  for (int i = 0; i < kNx; ++i) xs[i] = SO(x[i]);
  for (int i = 0; i < kNu; ++i) us[i] = SO(u[i]);
  for (int k = 0; k < kNonlinearVars; ++k) {
    const int idx = kNonlinearIndex[k];
    if (idx < kNx)
      xs[idx] = SO::variable(x[idx], k);
    else
      us[idx - kNx] = SO::variable(u[idx - kNx], k);
  }
  const StateT<SO> y = discreteStep<SO, double>(xs, us, th, h);
  double value = 0.0;
  SO::Packed packed = SO::Packed::Zero();
  for (int i = 0; i < kNx; ++i) {
    value += lambda[i] * y[i].v;
    packed += lambda[i] * y[i].h;
  }
  SO sum;
  sum.h = packed;
  H = sum.hessian();
  return value;
}

}  // namespace quadnav
