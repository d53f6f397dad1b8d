#pragma once
// Continuous dynamics ẋ = f(x, u, θ) of spec/model.md, written once for any scalar type.
#include <cmath>

#include "quadnav/model/parameters.hpp"

namespace quadnav {

/// ẋ = f(x, u, θ) exactly as in spec/model.md (NED, ZYX Euler, X rotor layout).
/// T is the scalar of x and u, P that of θ (both may be automatic-differentiation types;
/// P = double when θ is a constant). The result has the scalar type of x.
template <typename T, typename P>
StateT<T> dynamics(const StateT<T>& x, const InputT<T>& u, const ParamsT<P>& th) {
  using std::cos;
  using std::sin;
  using std::tan;
  const T& phi = x[3];
  const T& the = x[4];
  const T& psi = x[5];
  const T& p = x[9];
  const T& q = x[10];
  const T& r = x[11];
  const P inv_m = P(1.0) / th[kMass];
  const P drag_m = th[kDrag] * inv_m;

  const T T1 = u[0] * th[kThrustGain], T2 = u[1] * th[kThrustGain];
  const T T3 = u[2] * th[kThrustGain], T4 = u[3] * th[kThrustGain];
  const T F = T1 + T2 + T3 + T4;
  const T sphi = sin(phi), cphi = cos(phi), sthe = sin(the), cthe = cos(the);
  const T spsi = sin(psi), cpsi = cos(psi);
  const T qs_rc = q * sphi + r * cphi;
  const T F_m = F * inv_m;

  StateT<T> dx;
  dx[0] = x[6];
  dx[1] = x[7];
  dx[2] = x[8];
  dx[3] = p + qs_rc * tan(the);
  dx[4] = q * cphi - r * sphi;
  dx[5] = qs_rc / cthe;
  dx[6] = -F_m * (cphi * sthe * cpsi + sphi * spsi) - x[6] * drag_m;
  dx[7] = -F_m * (cphi * sthe * spsi - sphi * cpsi) - x[7] * drag_m;
  dx[8] = -F_m * (cphi * cthe) - x[8] * drag_m + T(th[kGravity]);
  const T tau_x = (T1 - T2 - T3 + T4) * th[kArm];
  const T tau_y = (T1 + T2 - T3 - T4) * th[kArm];
  const T tau_z = (T2 - T1 - T3 + T4) * th[kYawCoeff];
  const P Ixx = th[kIxx], Iyy = th[kIyy], Izz = th[kIzz];
  dx[9] = tau_x / Ixx + q * r * ((Iyy - Izz) / Ixx);
  dx[10] = tau_y / Iyy + p * r * ((Izz - Ixx) / Iyy);
  dx[11] = tau_z / Izz + p * q * ((Ixx - Iyy) / Izz);
  return dx;
}

}  // namespace quadnav
