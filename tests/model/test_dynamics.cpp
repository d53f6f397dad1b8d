#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "quadnav/model/discrete_model.hpp"
#include "quadnav/numdiff/finite_differences.hpp"

namespace quadnav {
namespace {

State hoverState() {
  State x = State::Zero();
  x.head<3>() << 1.0, 2.0, -1.5;
  return x;
}

// A generic, non-trivial point: tilted, moving, rotating, unequal thrusts.
void randomPoint(std::mt19937& rng, State& x, Input& u) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int i = 0; i < kNx; ++i) x[i] = U(rng);
  x.segment<3>(3) *= 0.6;
  for (int i = 0; i < kNu; ++i) u[i] = 0.47 + 0.3 * U(rng);
}

// ∂F/∂(x, u) of the RK4 step (T_s = 0.1 s) by central finite differences.
Eigen::MatrixXd stepJacobianByDifferences(const State& x, const Input& u, const Params& th) {
  Eigen::VectorXd xu(kNx + kNu);
  xu << x, u;
  return numdiff::jacobian(
      [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
        return discreteStep<double, double>(z.head<kNx>(), z.tail<kNu>(), th, 0.1);
      },
      xu);
}

TEST(Dynamics, HoverIsAnEquilibrium) {
  Params th = nominalParams();
  th[kDrag] = 0.01;
  const Input u = Input::Constant(hoverThrust(th));
  const State dx = dynamics(hoverState(), u, th);
  EXPECT_LT(dx.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(hoverThrust(th), 0.473017, 1e-6);
}

TEST(Dynamics, CoefficientsEqualTheSpec) {
  const Params th = nominalParams();
  EXPECT_NEAR(1.0 / th[kMass], 5.184807619047619, 1e-12);
  EXPECT_NEAR(th[kArm] / th[kIxx], 247.1256, 1e-4);
  EXPECT_NEAR(th[kArm] / th[kIyy], 200.9339, 1e-4);
  EXPECT_NEAR(th[kYawCoeff] / th[kIzz], 6.659016, 1e-6);
  EXPECT_NEAR((th[kIyy] - th[kIzz]) / th[kIxx], -0.485675, 1e-6);
  EXPECT_NEAR((th[kIzz] - th[kIxx]) / th[kIyy], 0.581811, 1e-6);
  EXPECT_NEAR((th[kIxx] - th[kIyy]) / th[kIzz], -0.134, 1e-3);

  // The same coefficients as they appear in f: probe each with unit inputs.
  Params t0 = th;
  t0[kDrag] = 0.0;
  State x = State::Zero();
  const Input du(1.0, 0.0, 0.0, 0.0);
  const State dx = dynamics(x, du, t0);
  EXPECT_NEAR(dx[8], 9.81 - 5.184807619047619, 1e-12);  // one newton up
  EXPECT_NEAR(dx[9], 247.1256, 1e-3);                   // rotor 1 rolls positively
  EXPECT_NEAR(dx[10], 200.9339, 1e-3);                  // and pitches positively
  EXPECT_NEAR(dx[11], -6.659016, 1e-5);                 // and yaws negatively
  x[10] = 1.0;
  x[11] = 1.0;  // q = r = 1: gyroscopic term in ṗ
  EXPECT_NEAR(dynamics(x, Input::Zero().eval(), t0)[9], -0.485675, 1e-6);
}

TEST(Dynamics, RotorLayoutAndYawSigns) {
  const Params th = nominalParams();
  const State x = State::Zero();
  // Rotors 2 and 4 yaw positively, 1 and 3 negatively.
  EXPECT_GT(dynamics(x, Input(0, 1, 0, 0), th)[11], 0.0);
  EXPECT_GT(dynamics(x, Input(0, 0, 0, 1), th)[11], 0.0);
  EXPECT_LT(dynamics(x, Input(0, 0, 1, 0), th)[11], 0.0);
  // Front-right rotor 2 rolls left (negative p) and pitches nose up (positive q).
  EXPECT_LT(dynamics(x, Input(0, 1, 0, 0), th)[9], 0.0);
  EXPECT_GT(dynamics(x, Input(0, 1, 0, 0), th)[10], 0.0);
}

TEST(Dynamics, JacobianOfRk4MatchesFiniteDifferences) {
  std::mt19937 rng(7);
  const Params th = nominalParams();
  for (int trial = 0; trial < 5; ++trial) {
    State x;
    Input u;
    randomPoint(rng, x, u);
    StateJacobian J;
    const State y = discreteStepJacobian(x, u, th, 0.1, J);
    EXPECT_LT((y - discreteStep(x, u, th, 0.1)).cwiseAbs().maxCoeff(), 1e-13);
    const Eigen::MatrixXd Jfd = stepJacobianByDifferences(x, u, th);
    EXPECT_LT((J - Jfd).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + J.cwiseAbs().maxCoeff()));
  }
}

TEST(Dynamics, JacobianOfContinuousModelMatchesFiniteDifferences) {
  std::mt19937 rng(11);
  State x;
  Input u;
  randomPoint(rng, x, u);
  const Params th = nominalParams();
  // f's Jacobian is the limit of the RK4 Jacobian: (∂F/∂x − I)/h → ∂f/∂x as h → 0.
  StateJacobian J;
  const double h = 1e-7;
  discreteStepJacobian(x, u, th, h, J);
  J.leftCols<kNx>() -= Eigen::Matrix<double, kNx, kNx>::Identity();
  J /= h;
  Eigen::VectorXd xu(kNx + kNu);
  xu << x, u;
  const Eigen::MatrixXd Jfd = numdiff::jacobian(
      [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
        return dynamics<double, double>(z.head<kNx>(), z.tail<kNu>(), th);
      },
      xu);
  EXPECT_LT((J - Jfd).cwiseAbs().maxCoeff(), 1e-3 * (1.0 + Jfd.cwiseAbs().maxCoeff()));
}

TEST(Dynamics, ParameterJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(3);
  State x;
  Input u;
  randomPoint(rng, x, u);
  Params th = nominalParams();
  th.segment<7>(kRotor1) << 0.9, 1.0, 0.8, 1.1, 3.0, -2.0, 0.5;  // conditions away from nominal
  StateJacobian Jxu;
  ParamJacobian Jth;
  discreteStepFullJacobian(x, u, th, 0.1, Jxu, Jth);
  StateJacobian J2;
  discreteStepJacobian(x, u, th, 0.1, J2);
  EXPECT_LT((Jxu - J2).cwiseAbs().maxCoeff(), 1e-12);
  // Relative steps: the inertias are ~1e-4.
  const Eigen::MatrixXd Jfd = numdiff::jacobian(
      [&](const Eigen::VectorXd& s) -> Eigen::VectorXd {
        return discreteStep<double, double>(x, u, th.cwiseProduct(Params(s)), 0.1);
      },
      Eigen::VectorXd::Ones(kNtheta));
  const Eigen::MatrixXd Jscaled = Jth * th.asDiagonal();
  EXPECT_LT((Jscaled - Jfd).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + Jfd.cwiseAbs().maxCoeff()));
}

TEST(Dynamics, LagrangianHessianMatchesFiniteDifferences) {
  std::mt19937 rng(5);
  const Params th = nominalParams();
  for (int trial = 0; trial < 3; ++trial) {
    State x;
    Input u;
    randomPoint(rng, x, u);
    State lambda;
    for (int i = 0; i < kNx; ++i) lambda[i] = std::uniform_real_distribution<>(-1, 1)(rng);
    NonlinearHessian H;
    const double v = discreteStepLagrangianHessian(x, u, th, 0.1, lambda, H);
    EXPECT_NEAR(v, lambda.dot(discreteStep(x, u, th, 0.1)), 1e-12);
    Eigen::VectorXd xu(kNx + kNu);
    xu << x, u;
    const Eigen::MatrixXd Hfd = numdiff::hessian(
        [&](const Eigen::VectorXd& z) {
          return lambda.dot(discreteStep<double, double>(z.head<kNx>(), z.tail<kNu>(), th, 0.1));
        },
        xu);
    // Rows and columns of positions and velocities are zero (they enter F linearly).
    Eigen::MatrixXd Hfull = Eigen::MatrixXd::Zero(kNx + kNu, kNx + kNu);
    for (int a = 0; a < kNonlinearVars; ++a)
      for (int b = 0; b < kNonlinearVars; ++b)
        Hfull(kNonlinearIndex[a], kNonlinearIndex[b]) = H(a, b);
    EXPECT_LT((Hfull - Hfd).cwiseAbs().maxCoeff(), 1e-5 * (1.0 + Hfd.cwiseAbs().maxCoeff()));
  }
}

// The one-pass derivatives (stage adjoints, model blocks) against the whole-step AD reference,
// at random points with large angles and rates and perturbed parameters.
TEST(Dynamics, OnePassDerivativesEqualTheWholeStepReference) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<> U(-1, 1);
  for (int trial = 0; trial < 20; ++trial) {
    State x;
    Input u;
    randomPoint(rng, x, u);
    x.segment<3>(3) *= 1.5;
    x.tail<3>() *= 3.0;
    Params th = nominalParams();
    for (int i = 0; i < kNphysical - 1; ++i) th[i] *= 1.0 + 0.3 * U(rng);
    for (int i = kRotor1; i <= kRotor4; ++i) th[i] = 0.8 + 0.2 * U(rng);  // weakened rotors
    for (int i = kWindN; i <= kWindD; ++i) th[i] = 5.0 * U(rng);          // and wind
    State lambda;
    for (int i = 0; i < kNx; ++i) lambda[i] = 10.0 * U(rng);
    StateJacobian J, Jref;
    NonlinearHessian H, Href;
    const State F = discreteStepDerivatives(x, u, th, 0.1, lambda, J, H);
    const State Fref = discreteStepJacobian(x, u, th, 0.1, Jref);
    discreteStepLagrangianHessian(x, u, th, 0.1, lambda, Href);
    // The value is the plain double step's, bit for bit; the AD value may differ in the last
    // bits.
    EXPECT_EQ(F, (discreteStep<double, double>(x, u, th, 0.1)));
    EXPECT_LT((F - Fref).cwiseAbs().maxCoeff(), 1e-14 * (1.0 + Fref.cwiseAbs().maxCoeff()));
    EXPECT_LT((J - Jref).cwiseAbs().maxCoeff(), 1e-13 * (1.0 + Jref.cwiseAbs().maxCoeff()));
    EXPECT_LT((H - Href).cwiseAbs().maxCoeff(), 1e-11 * (1.0 + Href.cwiseAbs().maxCoeff()))
        << "trial " << trial << "\n"
        << H - Href;
    EXPECT_LT((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + H.cwiseAbs().maxCoeff()));
    // And J against finite differences of the step itself (the hand-written model Jacobian).
    const Eigen::MatrixXd Jfd = stepJacobianByDifferences(x, u, th);
    EXPECT_LT((J - Jfd).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + Jfd.cwiseAbs().maxCoeff()));
  }
}

// The derivatives of kLanes stages at once (what the solvers evaluate): each lane equal to the
// one-stage pass on doubles up to the last bits of sin and cos; its value the Lanes step's bit
// for bit (the line search's trial points use that one); and each lane's results independent of
// the other lanes', bit for bit, so that stages may be grouped in any way (threads).
TEST(Dynamics, LanesDerivativesAreTheOneStagePassLaneByLane) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<> U(-1, 1);
  Params th = nominalParams();
  for (int i = 0; i < kNphysical - 1; ++i) th[i] *= 1.0 + 0.3 * U(rng);
  State xs[2 * kLanes], lambdas[2 * kLanes];
  Input us[2 * kLanes];
  for (int l = 0; l < 2 * kLanes; ++l) {
    randomPoint(rng, xs[l], us[l]);
    for (int i = 0; i < kNx; ++i) lambdas[l][i] = 10.0 * U(rng);
  }
  // Lane l of a batch holds point pick(l).
  auto batch = [&](auto pick, StateJacobianT<Lanes>& J, NonlinearHessianT<Lanes>& H) {
    StateT<Lanes> x, lambda;
    InputT<Lanes> u;
    for (int i = 0; i < kNx; ++i) {
      x[i] = Lanes([&](int l) { return xs[pick(l)][i]; });
      lambda[i] = Lanes([&](int l) { return lambdas[pick(l)][i]; });
    }
    for (int i = 0; i < kNu; ++i) u[i] = Lanes([&](int l) { return us[pick(l)][i]; });
    const StateT<Lanes> F = discreteStepDerivatives(x, u, th, 0.1, lambda, J, H);
    const StateT<Lanes> Fstep = discreteStep<Lanes, double>(x, u, th, 0.1);
    for (int i = 0; i < kNx; ++i)
      for (int l = 0; l < kLanes; ++l) EXPECT_EQ(F[i][l], Fstep[i][l]);
    return F;
  };
  StateJacobianT<Lanes> J, J2;
  NonlinearHessianT<Lanes> H, H2;
  const StateT<Lanes> F = batch([](int l) { return l; }, J, H);
  // The same points in the other order, beside other points.
  const StateT<Lanes> F2 = batch([](int l) { return l % 2 ? kLanes - 1 - l : kLanes + l; }, J2, H2);
  for (int l = 0; l < kLanes; ++l) {
    StateJacobian Js;
    NonlinearHessian Hs;
    const State Fs = discreteStepDerivatives(xs[l], us[l], th, 0.1, lambdas[l], Js, Hs);
    for (int i = 0; i < kNx; ++i)
      EXPECT_NEAR(F[i][l], Fs[i], 1e-15 * (1.0 + std::abs(Fs[i]))) << "lane " << l;
    for (int i = 0; i < Js.size(); ++i)
      EXPECT_NEAR(J.data()[i][l], Js.data()[i], 1e-14 * (1.0 + Js.cwiseAbs().maxCoeff()));
    for (int i = 0; i < Hs.size(); ++i)
      EXPECT_NEAR(H.data()[i][l], Hs.data()[i], 1e-12 * (1.0 + Hs.cwiseAbs().maxCoeff()));
    if (l % 2 == 1) continue;
    const int m = kLanes - 1 - l;  // where point l (even) is in the second batch (odd lanes)
    for (int i = 0; i < kNx; ++i) EXPECT_EQ(F[i][l], F2[i][m]);
    for (int i = 0; i < J.size(); ++i) EXPECT_EQ(J.data()[i][l], J2.data()[i][m]);
    for (int i = 0; i < H.size(); ++i) EXPECT_EQ(H.data()[i][l], H2.data()[i][m]);
  }
}

TEST(Dynamics, Rk4GlobalErrorShrinksSixteenfoldWhenStepHalves) {
  const Params th = nominalParams();
  State x0 = hoverState();
  x0.segment<3>(3) << 0.2, -0.1, 0.3;
  x0.tail<3>() << 0.5, -0.4, 0.2;
  const Input u(0.50, 0.44, 0.49, 0.46);
  auto f = [&th](const State& x, const Input& uu) { return dynamics(x, uu, th); };
  const double T = 1.0;
  const State ref = rk4Steps(f, x0, u, T, 4096);
  auto err = [&](int n) { return (rk4Steps(f, x0, u, T, n) - ref).norm(); };
  const double e1 = err(32), e2 = err(64), e3 = err(128);
  EXPECT_NEAR(e1 / e2, 16.0, 2.0);
  EXPECT_NEAR(e2 / e3, 16.0, 2.0);
}

}  // namespace
}  // namespace quadnav
