#pragma once
// A stabilising state feedback about hover (discrete LQR on the RK4 model linearised at hover,
// with the estimated parameters): the closed loop's fallback when no plan is usable.
#include <Eigen/Core>

#include "quadnav/course/course.hpp"
#include "quadnav/model/parameters.hpp"

namespace quadnav {

using FeedbackGain = Eigen::Matrix<double, kNu, kNx>;

/// u = u_ref + K e, clamped to the thrust limits; K from the discrete algebraic Riccati equation
/// of the model linearised at hover (zero attitude and velocity, yaw 0) with θ, and e = x − x_ref
/// with its horizontal position and velocity seen from the reference's heading (the model is the
/// same in every heading) and its yaw error wrapped to (−π, π].
class HoverLqr {
 public:
  HoverLqr(const Params& theta, double dt, const VehicleLimits& limits);
  /// Brakes to and holds position `p` at rest, in the heading the vehicle has.
  Input hold(const State& x, const Eigen::Vector3d& p) const;
  /// Tracks a reference state and input (a plan's node) with the same gain.
  Input track(const State& x, const State& x_ref, const Input& u_ref) const;
  const FeedbackGain& gain() const { return K_; }
  /// Spectral radius of A + B K (< 1: the linearised closed loop is stable).
  double closedLoopRadius() const { return radius_; }

 private:
  FeedbackGain K_;
  Input u_hover_;  // equal delivered thrusts summing to m·g (hoverInput)
  double radius_ = 0.0;
  VehicleLimits limits_;
};

}  // namespace quadnav
