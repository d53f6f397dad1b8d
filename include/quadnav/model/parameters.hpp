#pragma once
// Parameters θ ∈ R^16 of the quadrotor model, in the order of spec/model.md: the 9 physical
// parameters, then 7 operating conditions (rotor effectiveness, wind) that are 1 and 0 nominally.
#include <Eigen/Core>
#include <array>
#include <optional>
#include <string_view>

namespace quadnav {

inline constexpr int kNx = 12;          ///< state dimension [px,py,pz,phi,theta,psi,vx,vy,vz,p,q,r]
inline constexpr int kNu = 4;           ///< input dimension: rotor thrusts u1..u4 [N]
inline constexpr int kNphysical = 9;    ///< physical parameters: mass … gravity
inline constexpr int kNconditions = 7;  ///< operating conditions: rotor effectiveness, wind
inline constexpr int kNtheta = kNphysical + kNconditions;  ///< parameter dimension (16)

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
  kGravity,
  kRotor1,  ///< effectiveness ε_i of rotor i: it delivers η·ε_i·u_i (nominal 1)
  kRotor2,
  kRotor3,
  kRotor4,
  kWindN,  ///< velocity of the air, NED [m/s] (nominal 0): drag acts on v − w
  kWindE,
  kWindD
};

/// Names of θ's entries, in order, as used in files ("mass", "arm", ..., "wind_d").
inline constexpr std::array<std::string_view, kNtheta> kParamNames = {
    "mass",    "arm",    "Ixx",    "Iyy",    "Izz",    "yaw_coeff", "thrust_gain", "drag",
    "gravity", "rotor1", "rotor2", "rotor3", "rotor4", "wind_n",    "wind_e",      "wind_d"};

/// Names of the state entries, in order (spec/model.md).
inline constexpr std::array<std::string_view, kNx> kStateNames = {
    "px", "py", "pz", "phi", "theta", "psi", "vx", "vy", "vz", "p", "q", "r"};

/// The nominal parameter vector of spec/model.md (rotors fully effective, still air).
Params nominalParams();

/// Index of the parameter called `name`, or nullopt.
std::optional<int> paramIndex(std::string_view name);

/// Whether θ's entry i is an operating condition (rotor effectiveness or wind).
inline constexpr bool isCondition(int i) { return i >= kNphysical; }

/// Hover thrust per rotor m·g/(4η) [N] for parameters θ (of fully effective rotors).
inline double hoverThrust(const Params& th) {
  return th[kMass] * th[kGravity] / (4.0 * th[kThrustGain]);
}

/// The commands at which rotors of effectiveness ε_i deliver equal thrusts summing to m·g:
/// hoverThrust(θ)/ε_i each (zero torque).
inline Input hoverInput(const Params& th) {
  Input u;
  for (int i = 0; i < kNu; ++i) u[i] = hoverThrust(th) / th[kRotor1 + i];
  return u;
}

/// Actuator limits and collision size of the vehicle (course key `vehicle`).
struct VehicleLimits {
  double thrust_min = 0.0;        ///< per rotor [N]
  double thrust_max = 1.5;        ///< per rotor [N]
  double total_thrust_max = 6.0;  ///< soft limit on Σu [N]; 4·thrust_max means inactive
  double radius = 0.0;            ///< collision sphere radius [m]
};

}  // namespace quadnav
