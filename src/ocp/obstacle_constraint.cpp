#include "quadnav/ocp/obstacle_constraint.hpp"

#include <algorithm>
#include <cmath>

namespace quadnav {

ObstacleConstraint::ObstacleConstraint(const EllipticCylinder& obstacle, bool flyable,
                                       double sharpness, double margin)
    : o_(obstacle), flyable_(flyable), s_(sharpness) {
  lower_ = flyable ? std::log(2.0) / sharpness : margin;
  half_l_ = 0.5 * std::min(o_.semi_axes[0], o_.semi_axes[1]);
  R_ = o_.toLocal();
  inv_axes2_ = o_.semi_axes.cwiseProduct(o_.semi_axes).cwiseInverse();
  He_.setZero();
  He_.topLeftCorner<2, 2>() = R_.transpose() * (2.0 * half_l_ * inv_axes2_).asDiagonal() * R_;
}

double ObstacleConstraint::value(const Eigen::Vector3d& p) const {
  const Eigen::Vector2d d = R_ * (p.head<2>() - o_.center);
  const double he = half_l_ * (d.cwiseProduct(d).dot(inv_axes2_) - 1.0);
  if (!flyable_) return he;
  const double ht = o_.top_z - p[2];
  const double m = std::max(he, ht);
  return m + std::log(std::exp(s_ * (he - m)) + std::exp(s_ * (ht - m))) / s_;
}

ObstacleEvaluation ObstacleConstraint::evaluate(const Eigen::Vector3d& p) const {
  ObstacleEvaluation r;
  const Eigen::Vector2d d = R_ * (p.head<2>() - o_.center);
  const double he = half_l_ * (d.cwiseProduct(d).dot(inv_axes2_) - 1.0);
  Eigen::Vector3d ge = Eigen::Vector3d::Zero();
  ge.head<2>() = R_.transpose() * (2.0 * half_l_ * d.cwiseProduct(inv_axes2_));
  if (!flyable_) {
    r.value = he;
    r.gradient = ge;
    r.hessian = He_;
    return r;
  }
  const double ht = o_.top_z - p[2];
  const Eigen::Vector3d gt(0.0, 0.0, -1.0);
  // Softmax weights w_e + w_t = 1; ∇²c = w_e ∇²h_e + s·w_e·w_t (∇h_e − ∇h_t)(∇h_e − ∇h_t)ᵀ.
  const double m = std::max(he, ht);
  const double ee = std::exp(s_ * (he - m)), et = std::exp(s_ * (ht - m));
  const double sum = ee + et;
  const double we = ee / sum, wt = et / sum;
  r.value = m + std::log(sum) / s_;
  r.gradient = we * ge + wt * gt;
  const Eigen::Vector3d dg = ge - gt;
  r.hessian = we * He_ + (s_ * we * wt) * dg * dg.transpose();
  return r;
}

}  // namespace quadnav
