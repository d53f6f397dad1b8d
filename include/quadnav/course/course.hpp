#pragma once
// A course (spec/course-format.md, `quadnav-course/1`), after parsing and validation.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "quadnav/course/geometry.hpp"
#include "quadnav/model/parameters.hpp"

namespace quadnav {

/// The vehicle as a course describes it: the 9 parameters and the actuator/collision limits.
struct VehicleSpec {
  Params params = nominalParams();
  VehicleLimits limits;
};

/// Initial state of the flight (angles converted to radians).
struct StartSpec {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d attitude_rad = Eigen::Vector3d::Zero();  ///< roll, pitch, yaw
  Eigen::Vector3d rates = Eigen::Vector3d::Zero();         ///< p, q, r [rad/s]
  /// The 12-vector [p, angles, v, rates] of spec/model.md.
  State state() const;
};

struct TargetSpec {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double tolerance = 0.1;  ///< ε: reached means |p − target|∞ ≤ ε [m]
};

struct TimingSpec {
  double target_time = 0.0;  ///< T_t [s]
  double hold_time = 0.0;    ///< T_e [s]
  double sample_time = 0.1;  ///< T_s [s]
  /// Number of control steps to the end of the hold, round((T_t + T_e) / T_s).
  int totalSteps() const;
  /// Number of control steps to the target time, round(T_t / T_s).
  int targetSteps() const;
  /// When a terminal window opening `margin_steps` samples before T_t opens [s].
  double windowTime(int margin_steps) const { return target_time - margin_steps * sample_time; }
};

struct Course {
  std::string name;
  std::string description;
  OrientedBox box;
  StartSpec start;
  TargetSpec target;
  TimingSpec timing;
  std::vector<EllipticCylinder> obstacles;
  std::optional<double> min_gap;  ///< as given in the file
  VehicleSpec vehicle;            ///< what the controller believes
  VehicleSpec true_vehicle;       ///< the simulated plant (= vehicle where the file is silent)
  bool has_true_vehicle = false;  ///< whether the file had a `true_vehicle` key

  /// d_min: `min_gap` when given, else computeMinGap(); kDefaultMinGap when neither exists
  /// (fewer than two obstacles and no `min_gap`).
  double minGap() const;
  /// Whether minGap() was computed rather than read from the file.
  bool minGapComputed() const { return !min_gap.has_value(); }
  /// Obstacle inflation ρ = d_min / 3 (0 when there is no obstacle).
  double inflation() const;
  /// Whether an obstacle's top is below the box ceiling everywhere over its ellipse, so it can be
  /// flown over.
  bool canFlyOver(const EllipticCylinder& obstacle) const;
};

/// d_min used when the file gives none and there are fewer than two obstacles [m].
inline constexpr double kDefaultMinGap = 0.3;

/// Smallest horizontal clearance between any two obstacle ellipses (0 when they overlap);
/// nullopt with fewer than two obstacles.
std::optional<double> computeMinGap(const std::vector<EllipticCylinder>& obstacles);

/// Smallest distance between the boundaries of two ellipses in the plane (0 if they intersect
/// or one contains the other).
double ellipseGap(const EllipticCylinder& a, const EllipticCylinder& b);

}  // namespace quadnav
