#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include "quadnav/autodiff/second_order.hpp"
#include "quadnav/model/discrete_model.hpp"

namespace quadnav {

namespace {

// Positions of the nonlinear variables (NonlinearHessian order: φ θ ψ p q r u1..u4).
constexpr int kPhi = 0, kThe = 1, kPsi = 2, kP = 3, kQ = 4, kR = 5, kU1 = 6;

// The sines, cosines and tangent of a stage point's angles are computed once (as doubles) and
// lifted to each AD type that passes through the point, with the chain rule std::sin etc. and
// Eigen's AutoDiff would apply (the same arithmetic, so the results are those of the AD types'
// own trigonometric functions).
template <typename AD>
AttitudeTrig<AD> liftTrig(const AttitudeTrig<double>& t, const AD& phi, const AD& the,
                          const AD& psi) {
  AttitudeTrig<AD> a;
  a.sphi = AD(t.sphi, phi.derivatives() * t.cphi);
  a.cphi = AD(t.cphi, phi.derivatives() * (-t.sphi));
  a.sthe = AD(t.sthe, the.derivatives() * t.cthe);
  a.cthe = AD(t.cthe, the.derivatives() * (-t.sthe));
  a.tthe = AD(t.tthe, the.derivatives() * (1.0 / (t.cthe * t.cthe)));
  a.spsi = AD(t.spsi, psi.derivatives() * t.cpsi);
  a.cpsi = AD(t.cpsi, psi.derivatives() * (-t.spsi));
  return a;
}
// ∇²(νᵀ f)(y, u) on the nonlinear variables, block by block of the model; `t` holds the
// trigonometric values of y's angles.
NonlinearHessian stageHessian(const State& y, const Input& u, const Params& th, const State& nu,
                              const AttitudeTrig<double>& t) {
  NonlinearHessian H = NonlinearHessian::Zero();
  {  // Euler-angle rates: linear in the body rates, l = p ν₀ + q l_q(φ, θ) + r l_r(φ, θ).
    using S = SecondOrder<2>;
    const S phi = S::variable(y[kRoll], 0), the = S::variable(y[kPitch], 1);
    const S sphi = sinOf(phi, t.sphi, t.cphi), cphi = cosOf(phi, t.sphi, t.cphi);
    const S cthe = cosOf(the, t.sthe, t.cthe), tthe = tanOf(the, t.tthe);
    auto rateTerm = [&](double q, double r) {  // νᵀ d at p = 0 and the rates (q, r)
      const Eigen::Matrix<S, 3, 1> d = eulerRates<S>(sphi, cphi, cthe, tthe, S(0.0), S(q), S(r));
      return d[0] * nu[kRoll] + d[1] * nu[kPitch] + d[2] * nu[kYaw];
    };
    const S lq = rateTerm(1.0, 0.0), lr = rateTerm(0.0, 1.0);
    H.block<2, 2>(kPhi, kPhi) += y[kRateQ] * lq.hessian() + y[kRateR] * lr.hessian();
    for (int j = 0; j < 2; ++j) {
      H(kQ, kPhi + j) += lq.g[j];
      H(kPhi + j, kQ) += lq.g[j];
      H(kR, kPhi + j) += lr.g[j];
      H(kPhi + j, kR) += lr.g[j];
    }
  }
  {  // Thrust acceleration: F a₁(φ, θ, ψ), linear in the total thrust F = η Σu (a₁: F = 1).
    using S = SecondOrder<3>;
    const double F = totalThrust<double, double>(u, th);
    const S phi = S::variable(y[kRoll], 0), the = S::variable(y[kPitch], 1);
    const S psi = S::variable(y[kYaw], 2);
    const Eigen::Matrix<S, 3, 1> a = thrustAcceleration<S, double>(
        sinOf(phi, t.sphi, t.cphi), cosOf(phi, t.sphi, t.cphi), sinOf(the, t.sthe, t.cthe),
        cosOf(the, t.sthe, t.cthe), sinOf(psi, t.spsi, t.cpsi), cosOf(psi, t.spsi, t.cpsi), 1.0,
        th);
    const S l1 = a[0] * nu[kVx] + a[1] * nu[kVy] + a[2] * nu[kVz];
    H.block<3, 3>(kPhi, kPhi) += F * l1.hessian();
    for (int i = 0; i < kNu; ++i) {
      const double eta = th[kThrustGain] * th[kRotor1 + i];  // ∂F/∂u_i
      for (int j = 0; j < 3; ++j) {
        H(kU1 + i, kPhi + j) += eta * l1.g[j];
        H(kPhi + j, kU1 + i) += eta * l1.g[j];
      }
    }
  }
  {  // Angular acceleration: bilinear in the rates, linear in u.
    using S = SecondOrder<3>;
    const Eigen::Matrix<S, 3, 1> w = angularAcceleration<S, double, double>(
        S::variable(y[kRateP], 0), S::variable(y[kRateQ], 1), S::variable(y[kRateR], 2), u, th);
    const S l = w[0] * nu[kRateP] + w[1] * nu[kRateQ] + w[2] * nu[kRateR];
    const S::Mat h = l.hessian();
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) H(kP + a, kP + b) += h(a, b);
  }
  return H;
}

// νᵀ ∂f/∂y at (y, u); `t` holds the trigonometric values of y's angles.
State adjointOfState(const State& y, const Input& u, const Params& th, const State& nu,
                     const AttitudeTrig<double>& t) {
  using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, kNx, 1>>;
  StateT<AD> ya;
  InputT<AD> ua;
  for (int i = 0; i < kNx; ++i) ya[i] = AD(y[i], kNx, i);
  for (int i = 0; i < kNu; ++i) ua[i] = AD(u[i], Eigen::Matrix<double, kNx, 1>::Zero());
  const StateT<AD> f =
      dynamics<AD, double>(ya, ua, th, liftTrig(t, ya[kRoll], ya[kPitch], ya[kYaw]));
  State out = State::Zero();
  for (int i = 0; i < kNx; ++i) out += nu[i] * f[i].derivatives();
  return out;
}

}  // namespace

State discreteStepDerivatives(const State& x, const Input& u, const Params& th, double h,
                              const State& lambda, StateJacobian& J, NonlinearHessian& H) {
  using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, kNx + kNu, 1>>;
  StateT<AD> xa;
  InputT<AD> ua;
  for (int i = 0; i < kNx; ++i) xa[i] = AD(x[i], kNx + kNu, i);
  for (int i = 0; i < kNu; ++i) ua[i] = AD(u[i], kNx + kNu, kNx + i);
  // rk4Step's arithmetic, keeping the stage points and their angles' trigonometric values.
  StateT<AD> y[4], k[4];
  AttitudeTrig<double> trig[4];
  auto f = [&](int j) {
    trig[j] = AttitudeTrig<double>(y[j][kRoll].value(), y[j][kPitch].value(), y[j][kYaw].value());
    return dynamics<AD, double>(y[j], ua, th,
                                liftTrig(trig[j], y[j][kRoll], y[j][kPitch], y[j][kYaw]));
  };
  y[0] = xa;
  k[0] = f(0);
  y[1] = xa + k[0] * (0.5 * h);
  k[1] = f(1);
  y[2] = xa + k[1] * (0.5 * h);
  k[2] = f(2);
  y[3] = xa + k[2] * h;
  k[3] = f(3);
  const StateT<AD> xn = xa + (k[0] + k[1] * 2.0 + k[2] * 2.0 + k[3]) * (h / 6.0);
  State out;
  for (int i = 0; i < kNx; ++i) {
    out[i] = xn[i].value();
    J.row(i) = xn[i].derivatives().transpose();
  }
  // Adjoints of the stages: F = x + h/6 (k1 + 2 k2 + 2 k3 + k4), y_{j+1} = x + c_j h k_j.
  State yv[4];
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < kNx; ++i) yv[j][i] = y[j][i].value();
  State nu[4];
  nu[3] = (h / 6.0) * lambda;
  nu[2] = (h / 3.0) * lambda + h * adjointOfState(yv[3], u, th, nu[3], trig[3]);
  nu[1] = (h / 3.0) * lambda + (0.5 * h) * adjointOfState(yv[2], u, th, nu[2], trig[2]);
  nu[0] = (h / 6.0) * lambda + (0.5 * h) * adjointOfState(yv[1], u, th, nu[1], trig[1]);
  // H = Σ_j W_jᵀ H_j W_j with W_j = ∂(nonlinear variables of (y_j, u))/∂(those of (x, u)).
  // u is the same at every stage point, so W_j = [V_j; 0 I] with V_j the rows of the angles and
  // rates, and y_0 = x: W_0 = I.
  H = stageHessian(yv[0], u, th, nu[0], trig[0]);
  for (int j = 1; j < 4; ++j) {
    Eigen::Matrix<double, 6, kNonlinearVars> V;
    for (int a = 0; a < 6; ++a)
      for (int b = 0; b < kNonlinearVars; ++b)
        V(a, b) = y[j][kNonlinearIndex[a]].derivatives()[kNonlinearIndex[b]];
    const NonlinearHessian Hj = stageHessian(yv[j], u, th, nu[j], trig[j]);
    // H_j W_j, then W_jᵀ (H_j W_j): V's products plus the identity block's columns and rows
    // (GEMM kernels are slower at these sizes than lazyProduct).
    NonlinearHessian HW = Hj.leftCols<6>().lazyProduct(V);
    HW.rightCols<kNu>() += Hj.rightCols<kNu>();
    H.noalias() += V.transpose().lazyProduct(HW.topRows<6>());
    H.bottomRows<kNu>() += HW.bottomRows<kNu>();
  }
  return out;
}

}  // namespace quadnav
