#pragma once
// Physical parameters θ ∈ R^9 of the quadrotor, in the order of spec/model.md.
#include <Eigen/Core>
#include <array>
#include <optional>
#include <string_view>

namespace quadnav {

inline constexpr int kNx = 12;     ///< state dimension [px,py,pz,phi,theta,psi,vx,vy,vz,p,q,r]
inline constexpr int kNu = 4;      ///< input dimension: rotor thrusts u1..u4 [N]
inline constexpr int kNtheta = 9;  ///< parameter dimension

template <typename T>
using StateT = Eigen::Matrix<T, kNx, 1>;
template <typename T>
using InputT = Eigen::Matrix<T, kNu, 1>;
template <typename T>
using ParamsT = Eigen::Matrix<T, kNtheta, 1>;
using State = StateT<double>;
using Input = InputT<double>;
using Params = ParamsT<double>;

/// Index of each entry of the state x (spec/model.md).
enum StateIndex : int {
  kPx = 0,
  kPy,
  kPz,  ///< position, NED [m]
  kRoll,
  kPitch,
  kYaw,  ///< ZYX Euler angles [rad]
  kVx,
  kVy,
  kVz,  ///< velocity [m/s]
  kRateP,
  kRateQ,
  kRateR,  ///< body rates [rad/s]
};

/// Index of each parameter in θ (spec/model.md, table "Parameters").
enum ParamIndex : int {
  kMass = 0,
  kArm,
  kIxx,
  kIyy,
  kIzz,
  kYawCoeff,
  kThrustGain,
  kDrag,
  kGravity
};

/// Names of θ's entries, in order, as used in files ("mass", "arm", ..., "gravity").
inline constexpr std::array<std::string_view, kNtheta> kParamNames = {
    "mass", "arm", "Ixx", "Iyy", "Izz", "yaw_coeff", "thrust_gain", "drag", "gravity"};

/// Names of the state entries, in order (spec/model.md).
inline constexpr std::array<std::string_view, kNx> kStateNames = {
    "px", "py", "pz", "phi", "theta", "psi", "vx", "vy", "vz", "p", "q", "r"};

/// The nominal parameter vector of spec/model.md.
Params nominalParams();

/// Index of the parameter called `name`, or nullopt.
std::optional<int> paramIndex(std::string_view name);

/// Hover thrust per rotor m·g/(4η) [N] for parameters θ.
inline double hoverThrust(const Params& th) {
  return th[kMass] * th[kGravity] / (4.0 * th[kThrustGain]);
}

/// Actuator limits and collision size of the vehicle (course key `vehicle`).
struct VehicleLimits {
  double thrust_min = 0.0;        ///< per rotor [N]
  double thrust_max = 1.5;        ///< per rotor [N]
  double total_thrust_max = 6.0;  ///< soft limit on Σu [N]; 4·thrust_max means inactive
  double radius = 0.0;            ///< collision sphere radius [m]
};

}  // namespace quadnav
