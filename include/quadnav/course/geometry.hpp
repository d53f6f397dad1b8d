#pragma once
// Geometry of a course: the oriented flight box and vertical elliptic cylinders (NED, z down).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace quadnav {

/// Rotation matrix of ZYX Euler angles (roll φ, pitch θ, yaw ψ) [rad]: body → world.
Eigen::Matrix3d rotationZYX(double roll, double pitch, double yaw);

/// A rectangular box of any orientation. Points are inside when |Rᵀ(p − c)|_i ≤ size_i/2.
class OrientedBox {
 public:
  OrientedBox() = default;
  /// centre [m], full edge lengths [m], roll/pitch/yaw of the box axes relative to NED [rad].
  OrientedBox(const Eigen::Vector3d& center, const Eigen::Vector3d& size,
              const Eigen::Vector3d& rotation_rad);
  const Eigen::Vector3d& center() const { return center_; }
  const Eigen::Vector3d& size() const { return size_; }
  const Eigen::Vector3d& rotationRad() const { return rotation_rad_; }
  /// Columns are the box axes in NED.
  const Eigen::Matrix3d& rotation() const { return R_; }
  /// Coordinates of a NED point in the box frame (origin at the centre).
  Eigen::Vector3d toBox(const Eigen::Vector3d& p) const { return R_.transpose() * (p - center_); }
  Eigen::Vector3d fromBox(const Eigen::Vector3d& q) const { return center_ + R_ * q; }
  /// Distance from p to the nearest face, positive inside, negative outside [m]. For a point
  /// outside, the value is minus the distance by which it exceeds the farthest-violated face.
  double signedDistance(const Eigen::Vector3d& p) const;
  /// Index 0..5 of the face nearest to p (2a: −axis a, 2a+1: +axis a).
  int nearestFace(const Eigen::Vector3d& p) const;
  bool contains(const Eigen::Vector3d& p, double margin = 0.0) const {
    return signedDistance(p) >= margin;
  }
  /// Highest (smallest z) and lowest (largest z) NED z reached by the box.
  double minZ() const;
  double maxZ() const;
  /// The z-interval [z_top, z_bottom] of the box on the vertical line through (x, y); false
  /// when the line misses the box.
  bool verticalExtent(double x, double y, double& z_top, double& z_bottom) const;
  /// The 8 corners in NED.
  Eigen::Matrix<double, 3, 8> corners() const;

 private:
  Eigen::Vector3d center_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d size_ = Eigen::Vector3d::Ones();
  Eigen::Vector3d rotation_rad_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_ = Eigen::Matrix3d::Identity();
};

/// Signed distance from (x, y) to the ellipse x²/a² + y²/b² = 1, negative inside (Eberly's
/// robust bisection; exact to ~1e-12 m).
double ellipseSignedDistance(double a, double b, double x, double y);

/// A vertical elliptic cylinder standing on the floor: occupies every point whose horizontal
/// offset d = Rz(−yaw)([x, y] − centre) is inside the ellipse (d1/a)² + (d2/b)² < 1 and with
/// z > top_z (below its top; NED).
struct EllipticCylinder {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  Eigen::Vector2d semi_axes = Eigen::Vector2d::Ones();  ///< a, b [m]
  double top_z = 0.0;                                   ///< NED z of the top [m]
  double yaw_rad = 0.0;

  /// Rz(−yaw), the rotation into the ellipse frame (computed once by callers that evaluate many
  /// points; local() computes it on every call).
  Eigen::Matrix2d toLocal() const;
  /// Horizontal offset in the ellipse frame, toLocal()·([x, y] − centre).
  Eigen::Vector2d local(const Eigen::Vector3d& p) const;
  /// (d1/a)² + (d2/b)²: < 1 strictly inside the ellipse.
  double ellipseLevel(const Eigen::Vector3d& p) const;
  /// Whether p is inside the obstacle (the open set of spec/course-format.md).
  bool occupies(const Eigen::Vector3d& p) const;
  /// Euclidean signed distance to the solid [m]: positive outside (distance to the surface),
  /// negative inside (minus the penetration depth: the smaller of the depth below the top and
  /// the horizontal depth inside the ellipse).
  double signedDistance(const Eigen::Vector3d& p) const;
  /// signedDistance of a point given by its horizontal offset l = local(p) and its NED z.
  double signedDistance(const Eigen::Vector2d& l, double z) const;
  /// Horizontal signed distance to the ellipse boundary (ignoring the top) [m].
  double horizontalSignedDistance(const Eigen::Vector3d& p) const;
  /// The same cylinder with both semi-axes grown by δ and its top raised by δ.
  EllipticCylinder inflated(double delta) const;
};

}  // namespace quadnav
