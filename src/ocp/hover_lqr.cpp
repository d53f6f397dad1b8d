#include "quadnav/ocp/hover_lqr.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <utility>

#include "quadnav/model/discrete_model.hpp"

namespace quadnav {

namespace {
using MatX = Eigen::Matrix<double, kNx, kNx>;
using MatU = Eigen::Matrix<double, kNu, kNu>;
using MatXU = Eigen::Matrix<double, kNx, kNu>;

// Weights: position errors dominate, attitude and velocity damp, rates and thrust changes are
// cheap enough that the gain reacts within a second (units: m, rad, m/s, rad/s, N).
MatX stateWeight() {
  Eigen::Matrix<double, kNx, 1> q;
  q << 200, 200, 400, 4, 4, 1, 20, 20, 20, 0.1, 0.1, 0.1;
  return q.asDiagonal();
}
constexpr double kInputWeight = 20.0;
// The largest position [m] and velocity [m/s] errors the gain acts on (horizontal norm, and
// vertical): braking from 1 m/s it tilts the vehicle by 0.7 rad.
constexpr double kPositionErrorMax = 0.5;
constexpr double kVelocityErrorMax = 1.0;
}  // namespace

HoverLqr::HoverLqr(const Params& theta, double dt, const VehicleLimits& limits)
    : u_hover_(hoverInput(theta)), limits_(limits) {
  StateJacobian J;
  discreteStepJacobian(State::Zero(), u_hover_, theta, dt, J);
  const MatX A = J.leftCols<kNx>();
  const MatXU B = J.rightCols<kNu>();
  const MatX Q = stateWeight();
  const MatU R = kInputWeight * MatU::Identity();
  // Value iteration on the discrete Riccati equation until P stops changing.
  MatX P = Q;
  for (int it = 0; it < 5000; ++it) {
    const MatU S = R + B.transpose() * P * B;
    const FeedbackGain K = -S.llt().solve(B.transpose() * P * A);
    const MatX Pn = Q + A.transpose() * P * (A + B * K);
    const double change = (Pn - P).cwiseAbs().maxCoeff();
    P = 0.5 * (Pn + Pn.transpose());
    K_ = K;
    if (change <= 1e-10 * P.cwiseAbs().maxCoeff()) break;
  }
  radius_ = (A + B * K_).eigenvalues().cwiseAbs().maxCoeff();
  if (!K_.allFinite() || !(radius_ < 1.0))
    throw std::runtime_error("HoverLqr: no stabilising gain for these parameters");
}

Input HoverLqr::track(const State& x, const State& x_ref, const Input& u_ref) const {
  State e = x - x_ref;
  e[kYaw] = std::remainder(e[kYaw], 2.0 * std::numbers::pi);
  // The model is the same in every heading (gravity and drag do not turn with it; φ and θ are
  // taken in the yawed frame): K, made at yaw 0, acts on the horizontal errors seen from the
  // reference's heading, Rz(ψ_ref)ᵀ e.
  const double c = std::cos(x_ref[kYaw]), s = std::sin(x_ref[kYaw]);
  for (const int i : {kPx, kVx}) {
    const double ex = e[i], ey = e[i + 1];
    e[i] = c * ex + s * ey;
    e[i + 1] = -s * ex + c * ey;
  }
  // The gain is linear and the vehicle is not: a large position or velocity error asks for more
  // tilt than the thrust can turn back (braking from 3 m/s it flipped). Each error is clipped
  // to a ball of the size the gain handles, per axis group, so that the feedback brakes with a
  // bounded tilt and is linear near the reference.
  for (const auto& [i, limit] :
       {std::pair{kPx, kPositionErrorMax}, std::pair{kVx, kVelocityErrorMax}}) {
    const double h = std::hypot(e[i], e[i + 1]);
    if (h > limit) {
      e[i] *= limit / h;
      e[i + 1] *= limit / h;
    }
    e[i + 2] = std::clamp(e[i + 2], -limit, limit);
  }
  const Input u = u_ref + K_ * e;
  // Within the thrust limits with the torque kept before the total: clamping rotor by rotor
  // unbalanced the torques when the total was low (braking a climb), and the vehicle flipped.
  // The commands' differences from their mean are kept (scaled down when their spread is wider
  // than the limits), and the mean moves to fit them in.
  const double lo = limits_.thrust_min, hi = limits_.thrust_max;
  const double mean = u.mean();
  Input d = u.array() - mean;
  const double spread = d.maxCoeff() - d.minCoeff();
  if (spread > hi - lo) d *= (hi - lo) / spread;
  const double m = std::clamp(mean, lo - d.minCoeff(), hi - d.maxCoeff());
  return (d.array() + m).cwiseMax(lo).cwiseMin(hi);
}

Input HoverLqr::hold(const State& x, const Eigen::Vector3d& p) const {
  State ref = State::Zero();
  ref.segment<3>(kPx) = p;
  ref[kYaw] = x[kYaw];  // the heading it has: braking needs none in particular
  return track(x, ref, u_hover_);
}

}  // namespace quadnav
