#pragma once
// Continuous dynamics ẋ = f(x, u, θ) of spec/model.md, written once for any scalar type.
#include <cmath>

#include "quadnav/model/parameters.hpp"

namespace quadnav {

// The model in three blocks, each a function of the few variables it depends on; dynamics()
// assembles them. discreteStepDerivatives differentiates them block by block, by hand (a change
// here must be made there too: its test against the AD of dynamics() fails otherwise).

/// The trigonometric values of the ZYX angles that the blocks below use, computed once per
/// evaluation of dynamics() (the blocks take them as arguments, so that derivative code computes
/// them once per point too).
template <typename T>
struct AttitudeTrig {
  T sphi, cphi, sthe, cthe, tthe, spsi, cpsi;
  AttitudeTrig() = default;
  AttitudeTrig(const T& phi, const T& the, const T& psi) {
    using std::cos;
    using std::sin;
    // tan θ as sin θ / cos θ: a division instead of a libm call as long as a sine's (four per
    // RK4 step; docs/benchmarks.md).
    sphi = sin(phi), cphi = cos(phi), sthe = sin(the), cthe = cos(the), tthe = sthe / cthe;
    spsi = sin(psi), cpsi = cos(psi);
  }
};

/// Euler-angle rates [φ̇, θ̇, ψ̇] of the ZYX angles from the body rates (spec/model.md), from
/// sin φ, cos φ, cos θ and tan θ.
template <typename T>
Eigen::Matrix<T, 3, 1> eulerRates(const T& sphi, const T& cphi, const T& cthe, const T& tthe,
                                  const T& p, const T& q, const T& r) {
  const T qs_rc = q * sphi + r * cphi;
  Eigen::Matrix<T, 3, 1> d;
  d[0] = p + qs_rc * tthe;
  d[1] = q * cphi - r * sphi;
  d[2] = qs_rc / cthe;
  return d;
}

/// Thrust acceleration −(F/m)·R e_z (NED) of a total thrust F [N] at attitude (φ, θ, ψ), from
/// the angles' sines and cosines. F may have its own scalar type (a constant for derivatives
/// over the angles alone).
template <typename T, typename P, typename TF = T>
Eigen::Matrix<T, 3, 1> thrustAcceleration(const T& sphi, const T& cphi, const T& sthe,
                                          const T& cthe, const T& spsi, const T& cpsi, const TF& F,
                                          const ParamsT<P>& th) {
  const P inv_m = P(1.0) / th[kMass];
  const TF F_m = F * inv_m;
  Eigen::Matrix<T, 3, 1> a;
  a[0] = -F_m * (cphi * sthe * cpsi + sphi * spsi);
  a[1] = -F_m * (cphi * sthe * spsi - sphi * cpsi);
  a[2] = -F_m * (cphi * cthe);
  return a;
}
/// Total thrust F = η Σ ε_i u_i [N] of the commands u.
template <typename U, typename P>
U totalThrust(const InputT<U>& u, const ParamsT<P>& th) {
  return u[0] * (th[kThrustGain] * th[kRotor1]) + u[1] * (th[kThrustGain] * th[kRotor2]) +
         u[2] * (th[kThrustGain] * th[kRotor3]) + u[3] * (th[kThrustGain] * th[kRotor4]);
}

/// Angular acceleration [ṗ, q̇, ṙ] from the rotor torques (X layout) and the gyroscopic terms.
template <typename T, typename P, typename U>
Eigen::Matrix<T, 3, 1> angularAcceleration(const T& p, const T& q, const T& r, const InputT<U>& u,
                                           const ParamsT<P>& th) {
  const U T1 = u[0] * (th[kThrustGain] * th[kRotor1]), T2 = u[1] * (th[kThrustGain] * th[kRotor2]);
  const U T3 = u[2] * (th[kThrustGain] * th[kRotor3]), T4 = u[3] * (th[kThrustGain] * th[kRotor4]);
  const U tau_x = (T1 - T2 - T3 + T4) * th[kArm];
  const U tau_y = (T1 + T2 - T3 - T4) * th[kArm];
  const U tau_z = (T2 - T1 - T3 + T4) * th[kYawCoeff];
  const P Ixx = th[kIxx], Iyy = th[kIyy], Izz = th[kIzz];
  Eigen::Matrix<T, 3, 1> w;
  w[0] = tau_x / Ixx + q * r * ((Iyy - Izz) / Ixx);
  w[1] = tau_y / Iyy + p * r * ((Izz - Ixx) / Iyy);
  w[2] = tau_z / Izz + p * q * ((Ixx - Iyy) / Izz);
  return w;
}

/// ẋ = f(x, u, θ) exactly as in spec/model.md (NED, ZYX Euler, X rotor layout); with ε = 1 and
/// w = 0 it is the 9-parameter model term for term.
/// T is the scalar of x and u, P that of θ (both may be automatic-differentiation types;
/// P = double when θ is a constant). The result has the scalar type of x.
/// `t` holds the trigonometric values of x's angles (the overload below computes them).
template <typename T, typename P>
StateT<T> dynamics(const StateT<T>& x, const InputT<T>& u, const ParamsT<P>& th,
                   const AttitudeTrig<T>& t) {
  const P drag_m = th[kDrag] * (P(1.0) / th[kMass]);
  const T F = totalThrust<T, P>(u, th);
  StateT<T> dx;
  dx.template segment<3>(kPx) = x.template segment<3>(kVx);
  dx.template segment<3>(kRoll) =
      eulerRates<T>(t.sphi, t.cphi, t.cthe, t.tthe, x[kRateP], x[kRateQ], x[kRateR]);
  const Eigen::Matrix<T, 3, 1> a =
      thrustAcceleration<T, P>(t.sphi, t.cphi, t.sthe, t.cthe, t.spsi, t.cpsi, F, th);
  // Drag on the velocity relative to the air, −(c_D/m)(v − w).
  dx[kVx] = a[0] - x[kVx] * drag_m + T(th[kWindN] * drag_m);
  dx[kVy] = a[1] - x[kVy] * drag_m + T(th[kWindE] * drag_m);
  dx[kVz] = a[2] - x[kVz] * drag_m + T(th[kGravity]) + T(th[kWindD] * drag_m);
  dx.template segment<3>(kRateP) =
      angularAcceleration<T, P, T>(x[kRateP], x[kRateQ], x[kRateR], u, th);
  return dx;
}
template <typename T, typename P>
StateT<T> dynamics(const StateT<T>& x, const InputT<T>& u, const ParamsT<P>& th) {
  return dynamics<T, P>(x, u, th, AttitudeTrig<T>(x[kRoll], x[kPitch], x[kYaw]));
}

/// Whether the model holds at x: every entry finite and the pitch strictly inside ±90°, where
/// the ZYX Euler angles are singular (a state beyond it has tumbled out of the model).
inline bool inModelDomain(const State& x) {
  return x.allFinite() && std::abs(x[4]) < 1.5707963267948966;
}

}  // namespace quadnav
