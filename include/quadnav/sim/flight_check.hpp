#pragma once
// The verdict on a flight, from the true plant alone (independent of the controller's beliefs).
#include <optional>
#include <string>
#include <vector>

#include "quadnav/course/trajectory_check.hpp"
#include "quadnav/sim/plant.hpp"

namespace quadnav {

struct FlightVerdict {
  bool success = false;
  std::vector<std::string> failures;   ///< each names what failed and when
  ClearanceReport clearance;           ///< true geometry, true vehicle radius
  std::optional<double> reached_at_s;  ///< first time from which the vehicle stays in tolerance
                                       ///< through T_t + T_e (null if it never does)
  double max_target_error = 0.0;       ///< max |p − target|∞ over [T_t, T_t + T_e] [m]
  double effort = 0.0;                 ///< mean over control steps of Σ_i (u_i − u_hover,true)²
  double max_total_thrust = 0.0;       ///< max Σu [N]
  double total_thrust_excess = 0.0;    ///< max(0, max Σu − total_thrust_max) [N]
  int thrust_limit_steps = 0;          ///< control steps above the soft limit
  std::optional<double> tumbled_at_s;  ///< when the vehicle tumbled out of the model (closed loop)
  /// Inside the box, outside every obstacle and never tumbled: with success false, a safe failure.
  bool safe() const { return clearance.collisionFree() && !tumbled_at_s; }
};

/// Judges a plant record on the course: inside the box and outside every un-inflated obstacle
/// at every sub-step (vehicle radius included), and |p − target|∞ ≤ ε for every sample with
/// t ∈ [T_t, T_t + T_e]. `applied` are the inputs of the control steps, `true_params` the plant's;
/// `tumbled_at`: the record ends where the plant tumbled out of the model then (a failure first).
FlightVerdict judgeFlight(const Course& course, const PlantRecord& rec,
                          const std::vector<Input>& applied, const Params& true_params,
                          std::optional<double> tumbled_at = std::nullopt);

}  // namespace quadnav
