#include <gtest/gtest.h>

#include <string>

#include "quadnav/sim/closed_loop.hpp"
#include "quadnav/solvers/riccati_solver.hpp"
#include "quadnav/solvers/sqp_solver.hpp"
#include "tests/bundled_courses.hpp"

namespace quadnav {
namespace {

using testing::astarGuess;
using testing::bundledCourse;

Params perturbed(const Course& c, double p, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  return perturbParams(c.vehicle.params, p, rng);
}

// A rotor fault ("I:F@T") with the rotors' effectiveness estimated.
ClosedLoopOptions weakRotor(const std::string& fault) {
  ClosedLoopOptions o;
  setRotorFault(o.faults, fault);
  o.ekf.estimate_rotors = true;
  return o;
}

// Rotor 2 loses 20 % at t = 3 s. Estimating each rotor's effectiveness, the EKF learns the
// loss and the NMPC flies the course with it.
TEST(ConditionEstimates, AWeakRotorIsLearnedAndTheCourseIsFlown) {
  const Course c = bundledCourse("default");
  ClosedLoopOptions o = weakRotor("2:0.8@3.0");
  RiccatiSolver solver;
  const FlightResult r = flyClosedLoop(c, perturbed(c, 0.1, 1), astarGuess(c), o, solver);
  EXPECT_TRUE(r.verdict.success) << (r.verdict.failures.empty() ? "" : r.verdict.failures[0]);
  EXPECT_TRUE(r.verdict.clearance.collisionFree());
  EXPECT_EQ(r.final_params[kRotor2], 0.8);
  const Params& est = r.steps.back().th_est;
  // Only the product η·ε_i enters the model: judge rotor 2 relative to the healthy ones.
  const double healthy = (est[kRotor1] + est[kRotor3] + est[kRotor4]) / 3.0;
  EXPECT_NEAR(est[kRotor2] / healthy, 0.8, 0.03);
  for (int i : {kRotor1, kRotor3, kRotor4}) EXPECT_NEAR(est[i] / healthy, 1.0, 0.03);
  // Before the fault the rotors are judged alike.
  const Params& before = r.steps[29].th_est;
  EXPECT_NEAR(before[kRotor2] / before[kRotor1], 1.0, 0.03);
  // Without the estimate the same flight is lost: no other parameter can carry the torque.
  o.ekf.estimate_rotors = false;
  RiccatiSolver again;
  const FlightResult lost = flyClosedLoop(c, perturbed(c, 0.1, 1), astarGuess(c), o, again);
  EXPECT_FALSE(lost.verdict.success);
  // It leaves the box; the step that flew it there is named.
  ASSERT_FALSE(lost.verdict.clearance.collisionFree());
  const auto& f = *lost.verdict.clearance.first_violation;
  const int k = static_cast<int>(std::ceil(f.t / c.timing.sample_time - 1e-9)) - 1;
  EXPECT_EQ(lost.violation_input, lost.steps[k].input_source);
  EXPECT_FALSE(lost.violation_input.empty());
}

// Rotor 2 loses 40 %. Its torque-free hover command is then 1/0.6 of the others': the effort is
// measured from it, rotor by rotor, so the plans balance the yaw torque the weak rotor leaves.
// Measured from one hover thrust for all four (before 2026-12-23), the plans spent less on
// rotor 2 and let the vehicle spin up: 6.1 rad/s about z with the Riccati solver, 18 rad/s
// with RTI, whose flight was lost.
TEST(ConditionEstimates, AWeakRotorIsBalancedInsteadOfSpinningUp) {
  const Course c = bundledCourse("default");
  const ClosedLoopOptions o = weakRotor("2:0.6@3.0");
  RiccatiSolver riccati;
  SqpOptions gauss_newton;  // RTI as the program runs it
  gauss_newton.hessian = HessianApproximation::kGaussNewton;
  RtiSolver rti(gauss_newton);
  for (OcpSolver* solver : {static_cast<OcpSolver*>(&riccati), static_cast<OcpSolver*>(&rti)}) {
    const FlightResult r = flyClosedLoop(c, perturbed(c, 0.1, 1), astarGuess(c), o, *solver);
    EXPECT_TRUE(r.verdict.success) << (r.verdict.failures.empty() ? "" : r.verdict.failures[0]);
    double r_max = 0.0;
    for (const State& x : r.plant.x) r_max = std::max(r_max, std::abs(x[kRateR]));
    EXPECT_LT(r_max, 1.0);  // rad/s
  }
}

// A steady 3 m/s wind with gusts: estimating the air's velocity, the EKF finds its direction and
// speed from the drag it causes.
TEST(ConditionEstimates, TheWindIsLearnedFromItsDrag) {
  const Course c = bundledCourse("default");
  ClosedLoopOptions o;
  o.faults.wind_speed = 3.0;
  o.ekf.estimate_wind = true;
  RiccatiSolver solver;
  const FlightResult r = flyClosedLoop(c, perturbed(c, 0.2, 2), astarGuess(c), o, solver);
  EXPECT_TRUE(r.verdict.success) << (r.verdict.failures.empty() ? "" : r.verdict.failures[0]);
  // The mean over the hold (the last 2 s) against the true air's mean over the same time.
  Eigen::Vector3d est = Eigen::Vector3d::Zero();
  const int n = 20;
  for (std::size_t k = r.steps.size() - n; k < r.steps.size(); ++k)
    est += r.steps[k].th_est.segment<3>(kWindN) / n;
  const Eigen::Vector2d truth = r.final_params.segment<2>(kWindN);
  EXPECT_GT(est.head<2>().dot(truth.normalized()), 1.5);              // the right way
  EXPECT_LT((est.head<2>() - truth).norm(), 1.5) << est.transpose();  // about the right speed
}

}  // namespace
}  // namespace quadnav
