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
struct PointTerms {
  AttitudeTrig<double> t;
  double sec = 0.0;   // 1 / cos θ
  double qsrc = 0.0;  // q sin φ + r cos φ
  double qcrs = 0.0;  // q cos φ − r sin φ
  Eigen::Vector3d e;  // R e_z = −a m / F: the thrust's direction
  double F_m = 0.0;   // total thrust over mass
};

PointTerms pointTerms(const State& y, const Input& u, const Params& th) {
  PointTerms s;
  s.t = AttitudeTrig<double>(y[kRoll], y[kPitch], y[kYaw]);
  const AttitudeTrig<double>& t = s.t;
  s.sec = 1.0 / t.cthe;
  s.qsrc = y[kRateQ] * t.sphi + y[kRateR] * t.cphi;
  s.qcrs = y[kRateQ] * t.cphi - y[kRateR] * t.sphi;
  s.e << t.cphi * t.sthe * t.cpsi + t.sphi * t.spsi, t.cphi * t.sthe * t.spsi - t.sphi * t.cpsi,
      t.cphi * t.cthe;
  s.F_m = totalThrust<double, double>(u, th) * (1.0 / th[kMass]);
  return s;
}

/// ∂f/∂(x, u) at a stage point by its nonzero blocks (positions enter nowhere; ṗ = v).
struct FlowJacobian {
  Eigen::Matrix<double, 3, 2> euler_angles;    // ∂(φ̇, θ̇, ψ̇)/∂(φ, θ)
  Eigen::Matrix3d euler_rates;                 // ∂(φ̇, θ̇, ψ̇)/∂(p, q, r)
  Eigen::Matrix3d accel_angles;                // ∂v̇/∂(φ, θ, ψ)
  double drag = 0.0;                           // ∂v̇_i/∂v_i
  Eigen::Matrix<double, 3, kNu> accel_inputs;  // ∂v̇/∂u
  Eigen::Matrix3d rate_rates;                  // ∂ω̇/∂ω
  Eigen::Matrix<double, 3, kNu> rate_inputs;   // ∂ω̇/∂u

  FlowJacobian(const PointTerms& s, const State& y, const Params& th) {
    const AttitudeTrig<double>& t = s.t;
    const double sec2 = 1.0 / (t.cthe * t.cthe);
    euler_angles << s.qcrs * t.tthe, s.qsrc * sec2,  //
        -s.qsrc, 0.0,                                //
        s.qcrs * s.sec, s.qsrc * s.sec * t.tthe;
    euler_rates << 1.0, t.sphi * t.tthe, t.cphi * t.tthe,  //
        0.0, t.cphi, -t.sphi,                              //
        0.0, t.sphi * s.sec, t.cphi * s.sec;
    // a = −(F/m) e(φ, θ, ψ)
    const double dphi0 = -t.sphi * t.sthe * t.cpsi + t.cphi * t.spsi;
    const double dphi1 = -t.sphi * t.sthe * t.spsi - t.cphi * t.cpsi;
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
    const double p = y[kRateP], q = y[kRateQ], r = y[kRateR];
    rate_rates << 0.0, r * c0, q * c0,  //
        r * c1, 0.0, p * c1,            //
        q * c2, p * c2, 0.0;
  }

  /// (∂f/∂(x, u) · Y)ᵀ for Yᵀ = ∂y/∂(x, u)ᵀ (16×12, a column per state: contiguous rows of Y).
  void times(const Eigen::Matrix<double, kNw, kNx>& YT, Eigen::Matrix<double, kNw, kNx>& KT) const {
    KT.middleCols<3>(kPx) = YT.middleCols<3>(kVx);
    for (int i = 0; i < 3; ++i) {
      KT.col(kRoll + i) = euler_angles(i, 0) * YT.col(kRoll) + euler_angles(i, 1) * YT.col(kPitch);
      KT.col(kVx + i) = drag * YT.col(kVx + i);
      KT.col(kRateP + i).setZero();
      for (int j = 0; j < 3; ++j) {
        KT.col(kRoll + i) += euler_rates(i, j) * YT.col(kRateP + j);
        KT.col(kVx + i) += accel_angles(i, j) * YT.col(kRoll + j);
        KT.col(kRateP + i) += rate_rates(i, j) * YT.col(kRateP + j);
      }
      KT.col(kVx + i).tail<kNu>() += accel_inputs.row(i).transpose();
      KT.col(kRateP + i).tail<kNu>() += rate_inputs.row(i).transpose();
    }
  }

  /// νᵀ ∂f/∂x.
  State adjoint(const State& nu) const {
    State out = State::Zero();
    out.segment<3>(kVx) = nu.segment<3>(kPx) + drag * nu.segment<3>(kVx);
    out.segment<2>(kRoll) = euler_angles.transpose() * nu.segment<3>(kRoll);
    out.segment<3>(kRoll) += accel_angles.transpose() * nu.segment<3>(kVx);
    out.segment<3>(kRateP) = euler_rates.transpose() * nu.segment<3>(kRoll) +
                             rate_rates.transpose() * nu.segment<3>(kRateP);
    return out;
  }
};

/// ∇²(νᵀ f)(y, u) on the nonlinear variables. f is linear in the body rates inside the Euler
/// rates, linear in the total thrust inside the acceleration, and bilinear in the rates inside
/// the angular acceleration: the blocks' curvature is over the angles, plus cross terms.
NonlinearHessian flowCurvature(const PointTerms& s, const State& nu, const Params& th) {
  const AttitudeTrig<double>& t = s.t;
  const double sec = s.sec, sec2 = sec * sec, tt = t.tthe;
  NonlinearHessian H = NonlinearHessian::Zero();
  // Euler rates: φ̇ = p + A tan θ, θ̇ = B, ψ̇ = A / cos θ with A = q sin φ + r cos φ,
  // B = q cos φ − r sin φ (∂A/∂φ = B, ∂B/∂φ = −A).
  const double nf = nu[kRoll], nt = nu[kPitch], ns = nu[kYaw];
  const double A = s.qsrc, B = s.qcrs;
  H(kPhi, kPhi) = -nf * A * tt - nt * B - ns * A * sec;
  H(kPhi, kThe) = nf * B * sec2 + ns * B * sec * tt;
  H(kThe, kThe) = nf * A * 2.0 * tt * sec2 + ns * A * sec * (tt * tt + sec2);
  H(kPhi, kQ) = nf * t.cphi * tt - nt * t.sphi + ns * t.cphi * sec;
  H(kPhi, kR) = -nf * t.sphi * tt - nt * t.cphi - ns * t.sphi * sec;
  H(kThe, kQ) = (nf * sec2 + ns * sec * tt) * t.sphi;
  H(kThe, kR) = (nf * sec2 + ns * sec * tt) * t.cphi;
  // Acceleration: a = −(F/m) e(φ, θ, ψ); G = ν_vᵀ e.
  const double n0 = nu[kVx], n1 = nu[kVy], n2 = nu[kVz];
  const double G = n0 * s.e[0] + n1 * s.e[1] + n2 * s.e[2];
  const double nc = n0 * t.cpsi + n1 * t.spsi, ns_ = -n0 * t.spsi + n1 * t.cpsi;
  Eigen::Vector3d dG;  // ∂G/∂(φ, θ, ψ)
  dG << n0 * (-t.sphi * t.sthe * t.cpsi + t.cphi * t.spsi) +
            n1 * (-t.sphi * t.sthe * t.spsi - t.cphi * t.cpsi) - n2 * t.sphi * t.cthe,
      t.cphi * t.cthe * nc - n2 * t.cphi * t.sthe,  //
      t.cphi * t.sthe * ns_ + t.sphi * nc;
  Eigen::Matrix3d d2G;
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
  return H.selfadjointView<Eigen::Upper>();
}

}  // namespace

State discreteStepDerivatives(const State& x, const Input& u, const Params& th, double h,
                              const State& lambda, StateJacobian& J, NonlinearHessian& H) {
  // rk4Step's arithmetic on the values, with the Jacobians of the stage points alongside:
  // Y_j = ∂y_j/∂(x, u), stored transposed (a column per state).
  using Tangent = Eigen::Matrix<double, kNw, kNx>;
  State y[4], k[4];
  Tangent YT[4], KT[4];
  PointTerms terms[4];
  auto f = [&](int j) {
    terms[j] = pointTerms(y[j], u, th);
    const FlowJacobian D(terms[j], y[j], th);
    D.times(YT[j], KT[j]);
    k[j] = dynamics<double, double>(y[j], u, th, terms[j].t);
    return D;
  };
  y[0] = x;
  YT[0].setZero();
  YT[0].topRows<kNx>().setIdentity();
  f(0);  // the first stage point's adjoint is not needed
  y[1] = x + k[0] * (0.5 * h);
  YT[1] = YT[0] + KT[0] * (0.5 * h);
  const FlowJacobian D1 = f(1);
  y[2] = x + k[1] * (0.5 * h);
  YT[2] = YT[0] + KT[1] * (0.5 * h);
  const FlowJacobian D2 = f(2);
  y[3] = x + k[2] * h;
  YT[3] = YT[0] + KT[2] * h;
  const FlowJacobian D3 = f(3);
  const State out = x + (k[0] + k[1] * 2.0 + k[2] * 2.0 + k[3]) * (h / 6.0);
  J = (YT[0] + (KT[0] + KT[1] * 2.0 + KT[2] * 2.0 + KT[3]) * (h / 6.0)).transpose();
  // Adjoints of the stages: F = x + h/6 (k1 + 2 k2 + 2 k3 + k4), y_{j+1} = x + c_j h k_j.
  State nu[4];
  nu[3] = (h / 6.0) * lambda;
  nu[2] = (h / 3.0) * lambda + h * D3.adjoint(nu[3]);
  nu[1] = (h / 3.0) * lambda + (0.5 * h) * D2.adjoint(nu[2]);
  nu[0] = (h / 6.0) * lambda + (0.5 * h) * D1.adjoint(nu[1]);
  // H = Σ_j W_jᵀ H_j W_j with W_j = ∂(nonlinear variables of (y_j, u))/∂(those of (x, u)).
  // u is the same at every stage point, so W_j = [V_j; 0 I] with V_j the rows of the angles and
  // rates, and y_0 = x: W_0 = I.
  H = flowCurvature(terms[0], nu[0], th);
  for (int j = 1; j < 4; ++j) {
    Eigen::Matrix<double, 6, kNonlinearVars> V;
    for (int a = 0; a < 6; ++a)
      for (int b = 0; b < kNonlinearVars; ++b)
        V(a, b) = YT[j](kNonlinearIndex[b], kNonlinearIndex[a]);
    const NonlinearHessian Hj = flowCurvature(terms[j], nu[j], th);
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
