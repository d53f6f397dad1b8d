#pragma once
// How good a parameter estimate is, judged by what matters: prediction error and the
// identifiable combinations of parameters.
#include <array>
#include <string_view>
#include <vector>

#include "quadnav/model/parameters.hpp"

namespace quadnav {

/// Mean ‖x̂_{k+h} − x_{k+h}‖ (positions, angles, velocities; rates excluded) of the model with θ
/// predicting h steps ahead from the true states x_k with the applied inputs.
double predictionError(const std::vector<State>& x, const std::vector<Input>& u, const Params& th,
                       double dt, int horizon);

/// The combinations of θ that enter the dynamics (spec/model.md): η/m, l·η/Ixx, l·η/Iyy,
/// κ·η/Izz, c_D/m, g.
inline constexpr std::array<std::string_view, 6> kIdentifiableNames = {
    "thrust_gain/mass",          "arm*thrust_gain/Ixx", "arm*thrust_gain/Iyy",
    "yaw_coeff*thrust_gain/Izz", "drag/mass",           "gravity"};
std::array<double, 6> identifiableCombinations(const Params& th);

}  // namespace quadnav
