#pragma once
// The obstacle constraint of the multiple-shooting problem: "outside the ellipse OR above the
// top" of an inflated elliptic cylinder, as one smooth function of the position.
#include <Eigen/Core>

#include "quadnav/course/geometry.hpp"

namespace quadnav {

/// Value, gradient and Hessian of one obstacle constraint at a position p = (x, y, z).
struct ObstacleEvaluation {
  double value = 0.0;
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
  Eigen::Matrix3d hessian = Eigen::Matrix3d::Zero();
};

/// c(p) ≥ lowerBound() keeps p out of an (already inflated) elliptic cylinder.
///
/// Branch functions, both in metres near the surface:
///   h_e(p) = (L/2)·((d₁/A)² + (d₂/B)² − 1),  d = Rz(−yaw)([x, y] − centre), L = min(A, B)
///            (≈ the horizontal distance outside the ellipse; exact along the short axis),
///   h_t(p) = top_z − z  (> 0 above the top; NED).
/// An obstacle that can be flown over uses the smooth maximum
///   c = (1/s)·log(exp(s·h_e) + exp(s·h_t)) ≥ log(2)/s,
/// which implies max(h_e, h_t) ≥ 0 because c ≤ max + log(2)/s; the bound adds a margin of at
/// most log(2)/s where one branch dominates. An obstacle that cannot be flown over uses
/// c = h_e ≥ margin.
class ObstacleConstraint {
 public:
  /// `obstacle` already inflated; `sharpness` s [1/m]; `flyable` selects the smooth maximum;
  /// `margin` [m] is the lower bound of the ellipse-only form.
  ObstacleConstraint(const EllipticCylinder& obstacle, bool flyable, double sharpness,
                     double margin);
  double lowerBound() const { return lower_; }
  bool flyable() const { return flyable_; }
  /// c(p) only.
  double value(const Eigen::Vector3d& p) const;
  /// c(p), ∇c, ∇²c.
  ObstacleEvaluation evaluate(const Eigen::Vector3d& p) const;

 private:
  EllipticCylinder o_;
  bool flyable_;
  double s_;
  double lower_;
  double half_l_;      // L/2
  Eigen::Matrix2d R_;  // d = R ([x, y] − centre)
  Eigen::Vector2d inv_axes2_;
  Eigen::Matrix3d He_;  // ∇²h_e: constant (h_e is quadratic in x, y)
};

}  // namespace quadnav
