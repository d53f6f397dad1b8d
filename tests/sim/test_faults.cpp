#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "quadnav/estimation/ekf.hpp"
#include "quadnav/model/discrete_model.hpp"
#include "quadnav/sim/faults.hpp"
#include "tests/bundled_courses.hpp"

namespace quadnav {
namespace {

TEST(Faults, RotorFaultIsParsedAndValidated) {
  FaultOptions f;
  setRotorFault(f, "2:0.8@3.0");
  EXPECT_EQ(f.rotor, 1);
  EXPECT_DOUBLE_EQ(f.rotor_factor, 0.8);
  EXPECT_DOUBLE_EQ(f.rotor_time, 3.0);
  for (const char* bad :
       {"", "2", "2:0.8", "0:0.8@1", "5:0.8@1", "2:1.5@1", "2:0.8@-1", "2:x@1", "2:0.8@1s", "@:"})
    EXPECT_THROW(setRotorFault(f, bad), std::invalid_argument) << bad;
}

TEST(Faults, TheWeakRotorDeliversItsFractionFromItsTimeOn) {
  FaultOptions f;
  setRotorFault(f, "3:0.5@2.0");
  const FaultInjector inj(f, 1, 0.1);
  EXPECT_EQ(inj.rotors(1.9), Eigen::Vector4d::Ones());
  EXPECT_EQ(inj.rotors(2.0), Eigen::Vector4d(1.0, 1.0, 0.5, 1.0));
  // The plant's rotor 3 then delivers half its command: the model's effectiveness ε_3.
  Params th = nominalParams();
  const Input u = Input::Constant(0.6);
  const State healthy = discreteStep<double, double>(State::Zero(), u, th, 0.1);
  th.segment<4>(kRotor1) = inj.rotors(2.0);
  Input halved = u;
  halved[2] = 0.3;
  const Params nominal = nominalParams();
  const State weak = discreteStep<double, double>(State::Zero(), u, th, 0.1);
  EXPECT_EQ(weak, (discreteStep<double, double>(State::Zero(), halved, nominal, 0.1)));
  EXPECT_NE(weak, healthy);
}

TEST(Faults, OutliersAreGrossAndDropoutsLose) {
  FaultOptions f;
  f.outlier_prob = 1.0;
  FaultInjector inj(f, 3, 0.1);
  for (int k = 0; k < 50; ++k) {
    State y = State::Zero();
    bool outlier = false;
    ASSERT_TRUE(inj.deliver(y, outlier));
    EXPECT_TRUE(outlier);
    EXPECT_GE(y.head<3>().norm(), 0.5 - 1e-12);
    for (int i = kRoll; i <= kYaw; ++i) EXPECT_GE(std::abs(y[i]), 0.3);
  }
  FaultOptions g;
  g.dropout_prob = 0.3;
  FaultInjector drop(g, 3, 0.1);
  int lost = 0;
  for (int k = 0; k < 2000; ++k) {
    State y = State::Zero();
    bool outlier = false;
    lost += !drop.deliver(y, outlier);
    EXPECT_FALSE(outlier);
  }
  EXPECT_NEAR(lost / 2000.0, 0.3, 0.04);
}

TEST(Faults, TheWindHasItsMeanSpeedHorizontallyWithGusts) {
  FaultOptions f;
  f.wind_speed = 3.0;
  FaultInjector inj(f, 5, 0.1);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double spread = 0.0;
  const int n = 20000;
  std::vector<Eigen::Vector3d> w(n);
  for (int k = 0; k < n; ++k) mean += (w[k] = inj.wind()) / n;
  for (const auto& v : w) spread += (v - mean).squaredNorm() / n;
  EXPECT_NEAR(mean.head<2>().norm(), 3.0, 0.15);
  EXPECT_NEAR(mean.z(), 0.0, 0.05);
  EXPECT_GT(std::sqrt(spread), 0.3);  // gusts
  FaultInjector calm(FaultOptions{}, 5, 0.1);
  EXPECT_EQ(calm.wind(), Eigen::Vector3d::Zero());
}

TEST(Faults, TheSameSeedGivesTheSameFaults) {
  FaultOptions f;
  f.outlier_prob = 0.2;
  f.dropout_prob = 0.2;
  f.wind_speed = 2.0;
  FaultInjector a(f, 9, 0.1), b(f, 9, 0.1);
  for (int k = 0; k < 100; ++k) {
    State ya = State::Zero(), yb = State::Zero();
    bool oa, ob;
    EXPECT_EQ(a.deliver(ya, oa), b.deliver(yb, ob));
    EXPECT_EQ(ya, yb);
    EXPECT_EQ(a.wind(), b.wind());
  }
}

TEST(EkfGate, AnOutlierIsRejectedAGoodMeasurementIsNot) {
  const State x0 = State::Zero();
  Ekf ekf(x0, nominalParams(), EkfOptions{}, 0.1);
  ekf.predict(Input::Constant(hoverThrust(nominalParams())));
  State good = ekf.state();
  good[kPx] += 0.004;
  EXPECT_TRUE(ekf.update(good));
  EXPECT_LT(ekf.lastNis(), 1000.0);
  ekf.predict(Input::Constant(hoverThrust(nominalParams())));
  State bad = ekf.state();
  bad[kPx] += 0.5;
  const State before = ekf.state();
  EXPECT_FALSE(ekf.update(bad));
  EXPECT_GT(ekf.lastNis(), 1000.0);
  EXPECT_EQ(ekf.state(), before);
  // After gate_patience rejections in a row the filter takes them again (it may be the one
  // that is wrong) until one passes the gate; then the gate is back.
  EXPECT_FALSE(ekf.update(bad));
  EXPECT_FALSE(ekf.update(bad));
  EXPECT_TRUE(ekf.update(bad));
  EXPECT_EQ(ekf.rejected(), 3);
  State far = ekf.state();
  far[kPx] += 5.0;
  EXPECT_TRUE(ekf.update(far));          // still re-synchronising
  EXPECT_TRUE(ekf.update(ekf.state()));  // passes: the gate is armed again
  far = ekf.state();
  far[kPx] += 0.5;
  EXPECT_FALSE(ekf.update(far));
}

// Outliers in random directions, many in a row, never make the filter resynchronise on them.
TEST(EkfGate, ARunOfOutliersStaysRejected) {
  Ekf ekf(State::Zero(), nominalParams(), EkfOptions{}, 0.1);
  const Input hover = Input::Constant(hoverThrust(nominalParams()));
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 10; ++k) {
    ekf.predict(hover);
    State y = ekf.state();
    Eigen::Vector3d d(n(rng), n(rng), n(rng));
    y.head<3>() += (0.5 + 0.1 * k) * d.normalized();
    EXPECT_FALSE(ekf.update(y)) << "outlier " << k;
  }
  EXPECT_EQ(ekf.rejected(), 10);
  EXPECT_LT(ekf.state().head<3>().norm(), 1e-3);  // the estimate did not follow them
}

// With the rotors estimated, a measurement that a sudden rotor loss explains is taken as a fault
// and that rotor's estimate jumps; a position outlier is still rejected. (A 40 % loss at hover
// gives NIS ≈ 120 under the fault hypothesis and well above 500 with the filter's own
// covariance; the gate is set between them.)
TEST(EkfGate, ASuddenRotorLossIsTakenAsAFaultNotAnOutlier) {
  EkfOptions o;
  o.estimate_rotors = true;
  o.gate = 500.0;
  Params weak = nominalParams();
  weak[kRotor2] = 0.6;  // far outside the random walk
  State x = State::Zero();
  Ekf ekf(x, nominalParams(), o, 0.1);
  const Input hover = Input::Constant(hoverThrust(nominalParams()));
  for (int k = 0; k < 30; ++k) {  // a healthy hover first: the filter grows confident
    ekf.predict(hover);
    ASSERT_TRUE(ekf.update(x));
  }
  ekf.predict(hover);
  x = discreteStep<double, double>(x, hover, weak, 0.1);  // the rotor fails during the step
  EXPECT_TRUE(ekf.update(x));
  EXPECT_EQ(ekf.faultsDetected(), 1);
  EXPECT_EQ(ekf.rejected(), 0);
  EXPECT_LT(ekf.params()[kRotor2], 0.8);
  EXPECT_GT(ekf.params()[kRotor1], 0.9);
  ekf.predict(hover);
  State y = ekf.state();
  y[kPx] += 0.5;
  EXPECT_FALSE(ekf.update(y));
  EXPECT_EQ(ekf.faultsDetected(), 1);
}

}  // namespace
}  // namespace quadnav
