#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "quadnav/model/discrete_model.hpp"
#include "quadnav/ocp/hover_lqr.hpp"

namespace quadnav {
namespace {

VehicleLimits limits() { return VehicleSpec{}.limits; }

// The hold of point p flown for 15 s (150 control periods of 10 RK4 sub-steps) on a vehicle of
// parameters `truth`, from x to the state it ends in; every command within the thrust limits.
struct HoldFlight {
  double worst = 0.0;  // the largest distance from p [m]
  double tilt = 0.0;   // the largest |φ| or |θ| [rad]
  bool finite = true;
};
HoldFlight flyHold(const HoverLqr& lqr, const Params& truth, const Eigen::Vector3d& p, State& x) {
  HoldFlight f;
  for (int k = 0; k < 150 && f.finite; ++k) {
    const Input u = lqr.hold(x, p);
    EXPECT_TRUE((u.array() >= limits().thrust_min).all() &&
                (u.array() <= limits().thrust_max).all());
    for (int s = 0; s < 10; ++s) x = discreteStep<double, double>(x, u, truth, 0.01);
    f.worst = std::max(f.worst, (x.head<3>() - p).norm());
    f.tilt = std::max({f.tilt, std::abs(x[kRoll]), std::abs(x[kPitch])});
    f.finite = x.allFinite();
  }
  return f;
}

TEST(HoverLqr, TheLinearisedClosedLoopIsStable) {
  const HoverLqr lqr(nominalParams(), 0.1, limits());
  EXPECT_LT(lqr.closedLoopRadius(), 1.0);
  EXPECT_TRUE(lqr.gain().allFinite());
}

TEST(HoverLqr, AtItsReferenceItCommandsTheReferenceInput) {
  const HoverLqr lqr(nominalParams(), 0.1, limits());
  State x = State::Zero();
  x.head<3>() << 1.0, 2.0, -1.5;
  EXPECT_EQ(lqr.hold(x, x.head<3>()), Input::Constant(hoverThrust(nominalParams())));
  const Input u = Input(0.40, 0.45, 0.50, 0.55);
  EXPECT_EQ(lqr.track(x, x, u), u);
}

// Braking from 1 m/s toward a point 0.5 m away, on a plant 20 % lighter than the gain was made
// for (the EKF's θ̂ would know better; this is the worst case): it stops and settles near the
// point — no integral action, so a small steady offset remains — within the thrust limits.
TEST(HoverLqr, BrakesToAndHoldsThePointOnAPerturbedVehicle) {
  const Params nominal = nominalParams();
  const HoverLqr lqr(nominal, 0.1, limits());
  Params truth = nominal;
  truth[kMass] *= 0.8;
  State x = State::Zero();
  x[kVx] = 1.0;
  x[kPz] = -2.0;
  const Eigen::Vector3d p(0.5, 0.0, -2.0);
  const HoldFlight f = flyHold(lqr, truth, p, x);
  ASSERT_TRUE(f.finite);
  EXPECT_LT((x.head<3>() - p).norm(), 0.1);
  EXPECT_LT(x.segment<3>(kVx).norm(), 0.02);
  EXPECT_LT(f.worst, 0.6);
}

// The same braking with the vehicle turned about z (its heading is free in the plans and drifts
// under a weak rotor): the model is the same in any heading, so the gain, made at yaw 0, acts on
// the errors in the vehicle's heading frame, and a hold keeps the heading it finds. A gain
// applied to world-frame errors at 2.5 rad tilts the vehicle the wrong way.
TEST(HoverLqr, BrakesToAndHoldsThePointInAnyHeading) {
  const Params nominal = nominalParams();
  const HoverLqr lqr(nominal, 0.1, limits());
  for (const double yaw : {0.8, 1.6, 2.5, -3.0, 12.7}) {
    State x = State::Zero();
    x[kYaw] = yaw;
    x[kVx] = 1.0;
    x[kVy] = -0.5;
    x[kRateR] = 1.0;  // turning, too
    x[kPz] = -2.0;
    const Eigen::Vector3d p(0.5, 0.0, -2.0);
    const HoldFlight f = flyHold(lqr, nominal, p, x);
    ASSERT_TRUE(f.finite);
    EXPECT_LT((x.head<3>() - p).norm(), 0.05) << "yaw " << yaw;
    EXPECT_LT(x.segment<3>(kVx).norm(), 0.02) << "yaw " << yaw;
    EXPECT_LT(std::abs(x[kRateR]), 0.02) << "yaw " << yaw;
    EXPECT_LT(f.worst, 0.8) << "yaw " << yaw;
  }
  // Tracking a reference turned by ψ: the same gain on the errors in the reference's heading.
  State ref = State::Zero();
  ref[kYaw] = 2.0;
  ref.head<3>() << 1.0, 1.0, -2.0;
  State x = ref;
  x[kPx] += 0.3;
  State turned = State::Zero();
  turned.head<3>() = ref.head<3>();
  turned[kPx] += 0.3 * std::cos(2.0);  // the same offset seen from a heading of 0
  turned[kPy] -= 0.3 * std::sin(2.0);
  State ref0 = ref;
  ref0[kYaw] = 0.0;
  const Input u = Input::Constant(hoverThrust(nominal));
  EXPECT_TRUE(lqr.track(x, ref, u).isApprox(lqr.track(turned, ref0, u), 1e-12));
}

// Braking from speed, climbing too: the gain acts on errors clipped to what it handles, and the
// commands keep their torques when they meet the thrust limits. Before either, the vehicle
// flipped from 3 m/s (the gain asked for more tilt than it could turn back), and with the
// climb from 4 m/s (rotor-by-rotor clamping at low total thrust unbalanced the torques).
TEST(HoverLqr, BrakesFromSpeedWithoutFlipping) {
  const Params nominal = nominalParams();
  const HoverLqr lqr(nominal, 0.1, limits());
  for (const double v : {3.0, 6.0, 8.0}) {
    for (const double yaw : {0.0, 2.5}) {
      State x = State::Zero();
      x[kYaw] = yaw;
      x[kVx] = v;
      x[kVz] = -0.7 * v;  // climbing
      x[kPz] = -2.0;
      const Eigen::Vector3d p(0.0, 0.0, -2.0);
      const HoldFlight f = flyHold(lqr, nominal, p, x);
      ASSERT_TRUE(f.finite);
      EXPECT_LT(f.tilt, 1.2) << "v " << v << " yaw " << yaw;
      EXPECT_LT((x.head<3>() - p).norm(), 0.05) << "v " << v << " yaw " << yaw;
      EXPECT_LT(x.segment<3>(kVx).norm(), 0.02) << "v " << v << " yaw " << yaw;
    }
  }
}

}  // namespace
}  // namespace quadnav
