#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

#include "quadnav/estimation/ekf.hpp"
#include "quadnav/model/discrete_model.hpp"
#include "quadnav/sim/identification.hpp"
#include "quadnav/sim/plant.hpp"

namespace quadnav {
namespace {

// A hovering plant with a small rate excitation, true parameters 10 % off nominal.
struct HoverRun {
  Params nominal = nominalParams();
  Params truth;
  HoverRun() {
    truth = nominal;
    truth[kMass] *= 1.1;
    truth[kThrustGain] *= 0.95;
  }
  Input input(int k, const State& x) const {
    // Hover thrust of the truth, plus a tiny attitude-stabilising PD on roll/pitch/yaw so the
    // run stays near hover for its whole length, plus excitation.
    const double uh = hoverThrust(truth);
    const double r = -0.02 * x[3] - 0.004 * x[9], p = -0.02 * x[4] - 0.004 * x[10];
    const double y = -0.02 * x[5] - 0.01 * x[11];
    const double e = 0.01 * std::sin(0.3 * k);
    const double lift = 0.5 * x[8] + 0.2 * (x[2] + 1.0);
    return Input(uh + r + p - y + e + lift, uh - r + p + y + lift, uh - r - p - y - e + lift,
                 uh + r - p + y + lift);
  }
  /// One filter cycle at step k: update with a measurement of x, choose u from the estimate,
  /// predict, and advance the true state x by one period. Returns u and the update's result.
  std::pair<Input, bool> step(int k, Ekf& ekf, Sensor& sensor, State& x) const {
    const bool accepted = ekf.update(sensor.measure(x));
    const Input u = input(k, ekf.state());
    ekf.predict(u);
    x = rk4Steps([&](const State& s, const Input& v) { return dynamics(s, v, truth); }, x, u, 0.1,
                 10);
    return {u, accepted};
  }
};

// With every condition estimated too (the whole 28-dimensional state is uncertain).
TEST(Ekf, CovarianceStaysSymmetricPositiveDefiniteOver1000Steps) {
  HoverRun run;
  State x = State::Zero();
  x[2] = -1.0;
  EkfOptions o;
  o.estimate_rotors = o.estimate_wind = true;
  Ekf ekf(x, run.nominal, o, 0.1);
  Sensor sensor(StateNoise{}, 3);
  for (int k = 0; k < 1000; ++k) {
    ASSERT_TRUE(run.step(k, ekf, sensor, x).second);
    const AugMatrix& P = ekf.covariance();
    ASSERT_TRUE(P.allFinite()) << k;
    ASSERT_EQ(P, P.transpose()) << k;
    if (k % 50 == 0) {
      const double min_eig = Eigen::SelfAdjointEigenSolver<AugMatrix>(P).eigenvalues().minCoeff();
      ASSERT_GT(min_eig, 0.0) << "step " << k;
    }
  }
  EXPECT_LT((ekf.state() - x).head<3>().norm(), 0.05);
  for (int i = 0; i < kNphysical; ++i) EXPECT_GT(ekf.params()[i], 0.0);
}

TEST(Ekf, LearnsThrustPerMassAndPredictsBetterThanNominal) {
  HoverRun run;
  State x = State::Zero();
  x[2] = -1.0;
  Ekf ekf(x, run.nominal, EkfOptions{}, 0.1);
  Sensor sensor(StateNoise{}, 5);
  std::vector<State> xs;
  std::vector<Input> us;
  for (int k = 0; k < 300; ++k) {
    xs.push_back(x);
    us.push_back(run.step(k, ekf, sensor, x).first);
  }
  xs.push_back(x);
  const Params est = ekf.params();
  // Not asked to estimate the conditions, the filter leaves them exactly nominal.
  EXPECT_EQ(est.tail<kNconditions>(), run.nominal.tail<kNconditions>());
  const double ratio_true = run.truth[kThrustGain] / run.truth[kMass];
  const double ratio_est = est[kThrustGain] / est[kMass];
  const double ratio_nom = run.nominal[kThrustGain] / run.nominal[kMass];
  EXPECT_LT(std::abs(ratio_est / ratio_true - 1.0), 0.25 * std::abs(ratio_nom / ratio_true - 1.0));
  // One-step and 1-s (10-step) open-loop prediction error over the last 100 steps.
  const std::vector<State> x_end(xs.begin() + 200, xs.end());
  const std::vector<Input> u_end(us.begin() + 200, us.end());
  auto error = [&](const Params& th, int horizon) {
    return predictionError(x_end, u_end, th, 0.1, horizon);
  };
  EXPECT_LT(error(est, 1), 0.5 * error(run.nominal, 1));
  EXPECT_LT(error(est, 10), 0.5 * error(run.nominal, 10));
}

// EkfOptions::input_noise adds σ² B Bᵀ to the predicted covariance of the vehicle states, B the
// step's input Jacobian; the parameters' blocks and the state are those of the filter without it.
TEST(Ekf, AssumedInputNoiseEntersThePredictionThroughTheInputJacobian) {
  const Params th = nominalParams();
  State x = State::Zero();
  x[2] = -1.0;
  x[3] = 0.1;
  x[10] = 0.3;
  const Input u = hoverInput(th) + Input(0.01, -0.02, 0.0, 0.03);
  EkfOptions noisy;
  noisy.input_noise = 0.01;
  Ekf plain(x, th, EkfOptions{}, 0.1), with(x, th, noisy, 0.1);
  plain.predict(u);
  with.predict(u);
  EXPECT_EQ(with.state(), plain.state());
  StateJacobian J;
  discreteStepJacobian(x, u, th, 0.1, J);
  const Eigen::Matrix<double, kNx, kNx> expected =
      1e-4 * J.rightCols<kNu>() * J.rightCols<kNu>().transpose();
  const AugMatrix d = with.covariance() - plain.covariance();
  EXPECT_LT((d.topLeftCorner<kNx, kNx>() - expected).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_GT(expected.diagonal().maxCoeff(), 1e-6);  // the rates: l/I·σ·h per rotor
  EXPECT_TRUE(d.rightCols<kNtheta>().isZero());
  EXPECT_TRUE(d.bottomRows<kNtheta>().isZero());
}

TEST(Ekf, RejectsNonFiniteMeasurements) {
  Ekf ekf(State::Zero(), nominalParams(), EkfOptions{}, 0.1);
  const State before = ekf.state();
  const AugMatrix P = ekf.covariance();
  State y = State::Zero();
  y[4] = std::nan("");
  EXPECT_FALSE(ekf.update(y));
  y[4] = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(ekf.update(y));
  EXPECT_EQ(ekf.state(), before);
  EXPECT_EQ(ekf.covariance(), P);
  EXPECT_EQ(ekf.rejected(), 2);
  EXPECT_TRUE(ekf.update(State::Zero()));
}

// A prediction through pitch 90° (the Euler angles' singularity) is not taken: the filter is
// lost, keeps its last finite estimate, and restarts from the next measurement in the domain.
TEST(Ekf, APredictionOutOfTheModelLeavesItLostUntilAMeasurementRestartsIt) {
  const Params th = nominalParams();
  State x = State::Zero();
  x[4] = 1.5;   // pitch, rad
  x[10] = 5.0;  // pitch rate q, rad/s: 0.5 rad in one period
  Ekf ekf(x, th, EkfOptions{}, 0.1);
  ASSERT_TRUE(ekf.update(x));
  const State before = ekf.state();
  const AugMatrix P = ekf.covariance();
  ekf.predict(hoverInput(th));
  EXPECT_TRUE(ekf.lost());
  EXPECT_EQ(ekf.state(), before);
  EXPECT_EQ(ekf.covariance(), P);
  ekf.predict(hoverInput(th));  // still lost: nothing changes
  EXPECT_EQ(ekf.state(), before);
  State beyond = x;
  beyond[4] = 1.6;
  EXPECT_FALSE(ekf.update(beyond));  // not a state of the model: rejected
  EXPECT_TRUE(ekf.lost());
  State y = State::Zero();
  y[0] = 2.0;
  EXPECT_TRUE(ekf.update(y));
  EXPECT_FALSE(ekf.lost());
  EXPECT_EQ(ekf.reinitialisations(), 1);
  EXPECT_EQ(ekf.state(), y);
  EXPECT_EQ(ekf.params(), th);
  const AugMatrix& Q = ekf.covariance();
  EXPECT_EQ(Q.bottomRightCorner(kNtheta, kNtheta), P.bottomRightCorner(kNtheta, kNtheta));
  EXPECT_TRUE(Q.topRightCorner(kNx, kNtheta).isZero());
  EXPECT_GT(Q.topLeftCorner(kNx, kNx).diagonal().minCoeff(), 0.0);
  ekf.predict(hoverInput(th));
  EXPECT_FALSE(ekf.lost());
}

TEST(Perturbation, DrawsWithinTheRangeAndLeavesGravity) {
  std::mt19937_64 rng(9);
  const Params nom = nominalParams();
  for (int t = 0; t < 100; ++t) {
    const Params p = perturbParams(nom, 0.2, rng);
    for (int i = 0; i < kNphysical - 1; ++i) {
      EXPECT_GE(p[i], 0.8 * nom[i]);
      EXPECT_LE(p[i], 1.2 * nom[i]);
    }
    EXPECT_EQ(p[kGravity], nom[kGravity]);
    EXPECT_EQ(p.tail<kNconditions>(), nom.tail<kNconditions>());  // rotors and air untouched
  }
  std::mt19937_64 a(4), b(4);
  EXPECT_EQ(perturbParams(nom, 0.2, a), perturbParams(nom, 0.2, b));
}

}  // namespace
}  // namespace quadnav
