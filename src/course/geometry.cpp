#include "quadnav/course/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace quadnav {

Eigen::Matrix3d rotationZYX(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

OrientedBox::OrientedBox(const Eigen::Vector3d& center, const Eigen::Vector3d& size,
                         const Eigen::Vector3d& rotation_rad)
    : center_(center),
      size_(size),
      rotation_rad_(rotation_rad),
      R_(rotationZYX(rotation_rad[0], rotation_rad[1], rotation_rad[2])) {}

double OrientedBox::signedDistance(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d q = toBox(p);
  return (0.5 * size_ - q.cwiseAbs()).minCoeff();
}

int OrientedBox::nearestFace(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d q = toBox(p);
  Eigen::Index axis;
  (0.5 * size_ - q.cwiseAbs()).minCoeff(&axis);
  return 2 * static_cast<int>(axis) + (q[axis] >= 0.0 ? 1 : 0);
}

Eigen::Matrix<double, 3, 8> OrientedBox::corners() const {
  Eigen::Matrix<double, 3, 8> c;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d s((i & 1) ? 0.5 : -0.5, (i & 2) ? 0.5 : -0.5, (i & 4) ? 0.5 : -0.5);
    c.col(i) = fromBox(s.cwiseProduct(size_));
  }
  return c;
}

bool OrientedBox::verticalExtent(double x, double y, double& z_top, double& z_bottom) const {
  // Slab intersection of the line (x, y, t) with the box in its own frame.
  const Eigen::Vector3d q0 = toBox(Eigen::Vector3d(x, y, 0.0));
  const Eigen::Vector3d d = R_.transpose().col(2);
  double lo = -std::numeric_limits<double>::infinity(), hi = -lo;
  for (int i = 0; i < 3; ++i) {
    const double h = 0.5 * size_[i];
    if (std::abs(d[i]) < 1e-15) {
      if (std::abs(q0[i]) > h) return false;
      continue;
    }
    double t0 = (-h - q0[i]) / d[i], t1 = (h - q0[i]) / d[i];
    if (t0 > t1) std::swap(t0, t1);
    lo = std::max(lo, t0);
    hi = std::min(hi, t1);
  }
  if (lo > hi) return false;
  z_top = lo;
  z_bottom = hi;
  return true;
}

double OrientedBox::minZ() const { return corners().row(2).minCoeff(); }
double OrientedBox::maxZ() const { return corners().row(2).maxCoeff(); }

namespace {

// Root of the secular equation of Eberly, "Distance from a Point to an Ellipse" (2013).
double ellipseRoot(double r0, double z0, double z1, double g) {
  const double n0 = r0 * z0;
  double s0 = z1 - 1.0;
  double s1 = g < 0.0 ? 0.0 : std::hypot(n0, z1) - 1.0;
  double s = 0.0;
  // Bisection to ~1e-13 relative: far below the 1e-9 m that any use of the distance needs.
  for (int i = 0; i < 200; ++i) {
    s = 0.5 * (s0 + s1);
    if (s == s0 || s == s1 || s1 - s0 <= 1e-13 * (1.0 + std::abs(s))) break;
    const double ratio0 = n0 / (s + r0), ratio1 = z1 / (s + 1.0);
    g = ratio0 * ratio0 + ratio1 * ratio1 - 1.0;
    if (g > 0.0)
      s0 = s;
    else if (g < 0.0)
      s1 = s;
    else
      break;
  }
  return s;
}

// Unsigned distance from (y0, y1), y0, y1 ≥ 0, to the ellipse with e0 ≥ e1 > 0.
double ellipseDistanceQuadrant(double e0, double e1, double y0, double y1) {
  if (y1 > 0.0) {
    if (y0 > 0.0) {
      const double z0 = y0 / e0, z1 = y1 / e1;
      const double g = z0 * z0 + z1 * z1 - 1.0;
      if (g == 0.0) return 0.0;
      const double r0 = (e0 / e1) * (e0 / e1);
      const double sbar = ellipseRoot(r0, z0, z1, g);
      const double x0 = r0 * y0 / (sbar + r0), x1 = y1 / (sbar + 1.0);
      return std::hypot(x0 - y0, x1 - y1);
    }
    return std::abs(y1 - e1);
  }
  const double numer0 = e0 * y0, denom0 = e0 * e0 - e1 * e1;
  if (numer0 < denom0) {
    const double xde0 = numer0 / denom0;
    const double x0 = e0 * xde0, x1 = e1 * std::sqrt(std::max(0.0, 1.0 - xde0 * xde0));
    return std::hypot(x0 - y0, x1);
  }
  return std::abs(y0 - e0);
}

}  // namespace

double ellipseSignedDistance(double a, double b, double x, double y) {
  if (a == b) return std::hypot(x, y) - a;  // a circle
  x = std::abs(x);
  y = std::abs(y);
  if (a < b) {
    std::swap(a, b);
    std::swap(x, y);
  }
  const double d = ellipseDistanceQuadrant(a, b, x, y);
  const double level = (x / a) * (x / a) + (y / b) * (y / b);
  return level < 1.0 ? -d : d;
}

Eigen::Matrix2d EllipticCylinder::toLocal() const {
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  Eigen::Matrix2d R;
  R << c, s, -s, c;
  return R;
}

Eigen::Vector2d EllipticCylinder::local(const Eigen::Vector3d& p) const {
  return toLocal() * (p.head<2>() - center);
}

double EllipticCylinder::ellipseLevel(const Eigen::Vector3d& p) const {
  const Eigen::Vector2d d = local(p);
  return (d[0] / semi_axes[0]) * (d[0] / semi_axes[0]) +
         (d[1] / semi_axes[1]) * (d[1] / semi_axes[1]);
}

bool EllipticCylinder::occupies(const Eigen::Vector3d& p) const {
  return ellipseLevel(p) < 1.0 && p[2] > top_z;
}

double EllipticCylinder::horizontalSignedDistance(const Eigen::Vector3d& p) const {
  const Eigen::Vector2d d = local(p);
  return ellipseSignedDistance(semi_axes[0], semi_axes[1], d[0], d[1]);
}

double EllipticCylinder::signedDistance(const Eigen::Vector3d& p) const {
  return signedDistance(local(p), p[2]);
}

double EllipticCylinder::signedDistance(const Eigen::Vector2d& l, double z) const {
  const double dh = ellipseSignedDistance(semi_axes[0], semi_axes[1], l[0], l[1]);  // > 0 outside
  const double dv = top_z - z;                        // > 0 above the top
  if (dh < 0.0 && dv < 0.0) return std::max(dh, dv);  // inside: minus the shallower depth
  return std::hypot(std::max(dh, 0.0), std::max(dv, 0.0));
}

EllipticCylinder EllipticCylinder::inflated(double delta) const {
  EllipticCylinder e = *this;
  e.semi_axes.array() += delta;
  e.top_z -= delta;
  return e;
}

}  // namespace quadnav
