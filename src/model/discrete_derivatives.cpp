#include <Eigen/Core>

#include "quadnav/model/discrete_model.hpp"

namespace quadnav {

namespace {

// Positions of the nonlinear variables (NonlinearHessian order: φ θ ψ p q r u1..u4).
constexpr int kPhi = 0, kThe = 1, kP = 3, kQ = 4, kR = 5, kU1 = 6;  // ψ is 2
constexpr int kNw = kNx + kNu;

// The partial derivatives below are those of the three blocks of dynamics() (eulerRates,
// thrustAcceleration, angularAcceleration), written out by hand: with them the whole pass takes
// 1.09 µs per stage against 2.46 µs with AD of the blocks (docs/benchmarks.md, "Hand-written
// derivatives of the model's blocks"). The test OnePassDerivativesEqualTheWholeStepReference
// holds them to the whole-step AD of dynamics() itself, so a change of the model that is not
// made here too fails it.

/// What the blocks' derivatives share at a stage point (y, u): the angles' trigonometric values
/// and the factors of the thrust direction.
template <typename T>
struct PointTerms {
  AttitudeTrig<T> t;
  T sec;                     // 1 / cos θ
  T qsrc;                    // q sin φ + r cos φ
  T qcrs;                    // q cos φ − r sin φ
  Eigen::Matrix<T, 3, 1> e;  // R e_z = −a m / F: the thrust's direction
  T F_m;                     // total thrust over mass
};

template <typename T>
PointTerms<T> pointTerms(const StateT<T>& y, const InputT<T>& u, const Params& th) {
  PointTerms<T> s;
  s.t = AttitudeTrig<T>(y[kRoll], y[kPitch], y[kYaw]);
  const AttitudeTrig<T>& t = s.t;
  s.sec = 1.0 / t.cthe;
  s.qsrc = y[kRateQ] * t.sphi + y[kRateR] * t.cphi;
  s.qcrs = y[kRateQ] * t.cphi - y[kRateR] * t.sphi;
  s.e << t.cphi * t.sthe * t.cpsi + t.sphi * t.spsi, t.cphi * t.sthe * t.spsi - t.sphi * t.cpsi,
      t.cphi * t.cthe;
  s.F_m = totalThrust<T, double>(u, th) * (1.0 / th[kMass]);
  return s;
}

/// ∂f/∂(x, u) at a stage point by its nonzero blocks (positions enter nowhere; ṗ = v).
template <typename T>
struct FlowJacobian {
  using Mat3 = Eigen::Matrix<T, 3, 3>;
  using Tangent = Eigen::Matrix<T, kNw, kNx>;
  Eigen::Matrix<T, 3, 2> euler_angles;        // ∂(φ̇, θ̇, ψ̇)/∂(φ, θ)
  Mat3 euler_rates;                           // ∂(φ̇, θ̇, ψ̇)/∂(p, q, r)
  Mat3 accel_angles;                          // ∂v̇/∂(φ, θ, ψ)
  double drag = 0.0;                          // ∂v̇_i/∂v_i
  Eigen::Matrix<T, 3, kNu> accel_inputs;      // ∂v̇/∂u
  Mat3 rate_rates;                            // ∂ω̇/∂ω
  Eigen::Matrix<double, 3, kNu> rate_inputs;  // ∂ω̇/∂u

  FlowJacobian(const PointTerms<T>& s, const StateT<T>& y, const Params& th) {
    const AttitudeTrig<T>& t = s.t;
    const T sec2 = 1.0 / (t.cthe * t.cthe);
    euler_angles << s.qcrs * t.tthe, s.qsrc * sec2,  //
        -s.qsrc, 0.0,                                //
        s.qcrs * s.sec, s.qsrc * s.sec * t.tthe;
    euler_rates << 1.0, t.sphi * t.tthe, t.cphi * t.tthe,  //
        0.0, t.cphi, -t.sphi,                              //
        0.0, t.sphi * s.sec, t.cphi * s.sec;
    // a = −(F/m) e(φ, θ, ψ)
    const T dphi0 = -t.sphi * t.sthe * t.cpsi + t.cphi * t.spsi;
    const T dphi1 = -t.sphi * t.sthe * t.spsi - t.cphi * t.cpsi;
    accel_angles << dphi0, t.cphi * t.cthe * t.cpsi, -t.cphi * t.sthe * t.spsi + t.sphi * t.cpsi,
        dphi1, t.cphi * t.cthe * t.spsi, s.e[0],  //
        -t.sphi * t.cthe, -t.cphi * t.sthe, 0.0;
    accel_angles *= -s.F_m;
    drag = -th[kDrag] * (1.0 / th[kMass]);
    const double inv_m = 1.0 / th[kMass];
    const double Ixx = th[kIxx], Iyy = th[kIyy], Izz = th[kIzz];
    for (int i = 0; i < kNu; ++i) {
      const double eta = th[kThrustGain] * th[kRotor1 + i];  // ∂F/∂u_i
      accel_inputs.col(i) = -(eta * inv_m) * s.e;
      // X layout: τ_x ∝ T1 − T2 − T3 + T4, τ_y ∝ T1 + T2 − T3 − T4, τ_z ∝ −T1 + T2 − T3 + T4.
      static constexpr double kX[kNu] = {1, -1, -1, 1}, kY[kNu] = {1, 1, -1, -1},
                              kZ[kNu] = {-1, 1, -1, 1};
      rate_inputs.col(i) << kX[i] * eta * th[kArm] / Ixx, kY[i] * eta * th[kArm] / Iyy,
          kZ[i] * eta * th[kYawCoeff] / Izz;
    }
    const double c0 = (Iyy - Izz) / Ixx, c1 = (Izz - Ixx) / Iyy, c2 = (Ixx - Iyy) / Izz;
    const T p = y[kRateP], q = y[kRateQ], r = y[kRateR];
    rate_rates << 0.0, r * c0, q * c0,  //
        r * c1, 0.0, p * c1,            //
        q * c2, p * c2, 0.0;
  }

  /// (∂f/∂(x, u) · Y)ᵀ for Yᵀ = ∂y/∂(x, u)ᵀ (16×12, a column per state: contiguous rows of Y).
  void times(const Tangent& YT, Tangent& KT) const {
    KT.template middleCols<3>(kPx) = YT.template middleCols<3>(kVx);
    for (int i = 0; i < 3; ++i) {
      KT.col(kRoll + i) = euler_angles(i, 0) * YT.col(kRoll) + euler_angles(i, 1) * YT.col(kPitch);
      KT.col(kVx + i) = drag * YT.col(kVx + i);
      KT.col(kRateP + i).setZero();
      for (int j = 0; j < 3; ++j) {
        KT.col(kRoll + i) += euler_rates(i, j) * YT.col(kRateP + j);
        KT.col(kVx + i) += accel_angles(i, j) * YT.col(kRoll + j);
        KT.col(kRateP + i) += rate_rates(i, j) * YT.col(kRateP + j);
      }
      KT.col(kVx + i).template tail<kNu>() += accel_inputs.row(i).transpose();
      KT.col(kRateP + i).template tail<kNu>() += rate_inputs.row(i).transpose().template cast<T>();
    }
  }

  /// νᵀ ∂f/∂x.
  StateT<T> adjoint(const StateT<T>& nu) const {
    StateT<T> out = StateT<T>::Zero();
    out.template segment<3>(kVx) = nu.template segment<3>(kPx) + drag * nu.template segment<3>(kVx);
    out.template segment<2>(kRoll) = euler_angles.transpose() * nu.template segment<3>(kRoll);
    out.template segment<3>(kRoll) += accel_angles.transpose() * nu.template segment<3>(kVx);
    out.template segment<3>(kRateP) = euler_rates.transpose() * nu.template segment<3>(kRoll) +
                                      rate_rates.transpose() * nu.template segment<3>(kRateP);
    return out;
  }
};

/// ∇²(νᵀ f)(y, u) on the nonlinear variables. f is linear in the body rates inside the Euler
/// rates, linear in the total thrust inside the acceleration, and bilinear in the rates inside
/// the angular acceleration: the blocks' curvature is over the angles, plus cross terms.
template <typename T>
NonlinearHessianT<T> flowCurvature(const PointTerms<T>& s, const StateT<T>& nu, const Params& th) {
  const AttitudeTrig<T>& t = s.t;
  const T sec = s.sec, sec2 = sec * sec, tt = t.tthe;
  NonlinearHessianT<T> H = NonlinearHessianT<T>::Zero();
  // Euler rates: φ̇ = p + A tan θ, θ̇ = B, ψ̇ = A / cos θ with A = q sin φ + r cos φ,
  // B = q cos φ − r sin φ (∂A/∂φ = B, ∂B/∂φ = −A).
  const T nf = nu[kRoll], nt = nu[kPitch], ns = nu[kYaw];
  const T A = s.qsrc, B = s.qcrs;
  H(kPhi, kPhi) = -nf * A * tt - nt * B - ns * A * sec;
  H(kPhi, kThe) = nf * B * sec2 + ns * B * sec * tt;
  H(kThe, kThe) = nf * A * 2.0 * tt * sec2 + ns * A * sec * (tt * tt + sec2);
  H(kPhi, kQ) = nf * t.cphi * tt - nt * t.sphi + ns * t.cphi * sec;
  H(kPhi, kR) = -nf * t.sphi * tt - nt * t.cphi - ns * t.sphi * sec;
  H(kThe, kQ) = (nf * sec2 + ns * sec * tt) * t.sphi;
  H(kThe, kR) = (nf * sec2 + ns * sec * tt) * t.cphi;
  // Acceleration: a = −(F/m) e(φ, θ, ψ); G = ν_vᵀ e.
  const T n0 = nu[kVx], n1 = nu[kVy], n2 = nu[kVz];
  const T G = n0 * s.e[0] + n1 * s.e[1] + n2 * s.e[2];
  const T nc = n0 * t.cpsi + n1 * t.spsi, ns_ = -n0 * t.spsi + n1 * t.cpsi;
  Eigen::Matrix<T, 3, 1> dG;  // ∂G/∂(φ, θ, ψ)
  dG << n0 * (-t.sphi * t.sthe * t.cpsi + t.cphi * t.spsi) +
            n1 * (-t.sphi * t.sthe * t.spsi - t.cphi * t.cpsi) - n2 * t.sphi * t.cthe,
      t.cphi * t.cthe * nc - n2 * t.cphi * t.sthe,  //
      t.cphi * t.sthe * ns_ + t.sphi * nc;
  Eigen::Matrix<T, 3, 3> d2G;
  d2G(0, 0) = -G;
  d2G(0, 1) = -t.sphi * t.cthe * nc + n2 * t.sphi * t.sthe;
  d2G(0, 2) = -t.sphi * t.sthe * ns_ + t.cphi * nc;
  d2G(1, 1) = -t.cphi * t.sthe * nc - n2 * t.cphi * t.cthe;
  d2G(1, 2) = t.cphi * t.cthe * ns_;
  d2G(2, 2) = -(n0 * s.e[0] + n1 * s.e[1]);
  const double inv_m = 1.0 / th[kMass];
  for (int a = 0; a < 3; ++a)
    for (int b = a; b < 3; ++b) H(kPhi + a, kPhi + b) -= s.F_m * d2G(a, b);
  for (int i = 0; i < kNu; ++i) {
    const double g = -th[kThrustGain] * th[kRotor1 + i] * inv_m;  // ∂(F/m)/∂u_i, with the sign
    for (int j = 0; j < 3; ++j) H(kPhi + j, kU1 + i) = g * dG[j];
  }
  // Angular acceleration: ṗ ∋ c₀ q r, q̇ ∋ c₁ p r, ṙ ∋ c₂ p q.
  const double Ixx = th[kIxx], Iyy = th[kIyy], Izz = th[kIzz];
  H(kQ, kR) = nu[kRateP] * ((Iyy - Izz) / Ixx);
  H(kP, kR) = nu[kRateQ] * ((Izz - Ixx) / Iyy);
  H(kP, kQ) = nu[kRateR] * ((Ixx - Iyy) / Izz);
  return H.template selfadjointView<Eigen::Upper>();
}

// rk4Step's arithmetic on the values, with the Jacobians of the stage points alongside:
// Y_j = ∂y_j/∂(x, u), stored transposed (a column per state). T is double, or Lanes for
// several stages at once (each lane computed alone, as by T = double, but for sin and cos).
template <typename T>
StateT<T> stepDerivatives(const StateT<T>& x, const InputT<T>& u, const Params& th, double h,
                          const StateT<T>& lambda, Eigen::Matrix<T, kNx, kNw>& J,
                          NonlinearHessianT<T>& H) {
  using Tangent = Eigen::Matrix<T, kNw, kNx>;
  StateT<T> y[4], k[4];
  Tangent YT0, YT, KT, KS;  // Y_0ᵀ, the current Y_jᵀ and K_jᵀ, and Σ_j c_j K_jᵀ
  // The angles' and rates' rows of Y_j, j = 1..3 (W_j below).
  Eigen::Matrix<T, 6, kNonlinearVars> V[4];
  PointTerms<T> terms[4];
  auto f = [&](int j) {
    terms[j] = pointTerms<T>(y[j], u, th);
    const FlowJacobian<T> D(terms[j], y[j], th);
    D.times(j == 0 ? YT0 : YT, KT);
    k[j] = dynamics<T, double>(y[j], u, th, terms[j].t);
    return D;
  };
  auto rowsOf = [&](int j) {
    for (int a = 0; a < 6; ++a)
      for (int b = 0; b < kNonlinearVars; ++b)
        V[j](a, b) = YT(kNonlinearIndex[b], kNonlinearIndex[a]);
  };
  y[0] = x;
  YT0.setZero();
  YT0.template topRows<kNx>().setIdentity();
  f(0);  // the first stage point's adjoint is not needed
  KS = KT;
  y[1] = x + k[0] * (0.5 * h);
  YT = YT0 + KT * (0.5 * h);
  rowsOf(1);
  const FlowJacobian<T> D1 = f(1);
  KS = KS + KT * 2.0;
  y[2] = x + k[1] * (0.5 * h);
  YT = YT0 + KT * (0.5 * h);
  rowsOf(2);
  const FlowJacobian<T> D2 = f(2);
  KS = KS + KT * 2.0;
  y[3] = x + k[2] * h;
  YT = YT0 + KT * h;
  rowsOf(3);
  const FlowJacobian<T> D3 = f(3);
  KS = KS + KT;
  const StateT<T> out = x + (k[0] + k[1] * 2.0 + k[2] * 2.0 + k[3]) * (h / 6.0);
  J = (YT0 + KS * (h / 6.0)).transpose();
  // Adjoints of the stages: F = x + h/6 (k1 + 2 k2 + 2 k3 + k4), y_{j+1} = x + c_j h k_j.
  StateT<T> nu[4];
  nu[3] = (h / 6.0) * lambda;
  nu[2] = (h / 3.0) * lambda + h * D3.adjoint(nu[3]);
  nu[1] = (h / 3.0) * lambda + (0.5 * h) * D2.adjoint(nu[2]);
  nu[0] = (h / 6.0) * lambda + (0.5 * h) * D1.adjoint(nu[1]);
  // H = Σ_j W_jᵀ H_j W_j with W_j = ∂(nonlinear variables of (y_j, u))/∂(those of (x, u)).
  // u is the same at every stage point, so W_j = [V_j; 0 I] with V_j the rows of the angles and
  // rates, and y_0 = x: W_0 = I.
  H = flowCurvature<T>(terms[0], nu[0], th);
  for (int j = 1; j < 4; ++j) {
    const NonlinearHessianT<T> Hj = flowCurvature<T>(terms[j], nu[j], th);
    // H_j W_j, then W_jᵀ (H_j W_j): V's products plus the identity block's columns and rows
    // (GEMM kernels are slower at these sizes than lazyProduct).
    NonlinearHessianT<T> HW = Hj.template leftCols<6>().lazyProduct(V[j]);
    HW.template rightCols<kNu>() += Hj.template rightCols<kNu>();
    H.noalias() += V[j].transpose().lazyProduct(HW.template topRows<6>());
    H.template bottomRows<kNu>() += HW.template bottomRows<kNu>();
  }
  return out;
}

}  // namespace

State discreteStepDerivatives(const State& x, const Input& u, const Params& th, double h,
                              const State& lambda, StateJacobian& J, NonlinearHessian& H) {
  return stepDerivatives<double>(x, u, th, h, lambda, J, H);
}

StateT<Lanes> discreteStepDerivatives(const StateT<Lanes>& x, const InputT<Lanes>& u,
                                      const Params& th, double h, const StateT<Lanes>& lambda,
                                      StateJacobianT<Lanes>& J, NonlinearHessianT<Lanes>& H) {
  return stepDerivatives<Lanes>(x, u, th, h, lambda, J, H);
}

}  // namespace quadnav
