#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "quadnav/course/course_reader.hpp"
#include "quadnav/numdiff/finite_differences.hpp"
#include "quadnav/ocp/multiple_shooting_problem.hpp"
#include "quadnav/planning/initial_guess.hpp"
#include "quadnav/solvers/nlp.hpp"

namespace quadnav {
namespace {

// An awkward small problem: rotated box, one flyable and one tall obstacle, active thrust limit,
// a terminal reference.
Course smallCourse() {
  Course c = loadCourse(std::string(QUADNAV_SOURCE_DIR) + "/courses/rotated.json");
  c.vehicle.limits.total_thrust_max = 2.2;
  c.timing.target_time = 0.3;
  c.timing.hold_time = 0.2;
  return c;
}

struct Fixture {
  Course course = smallCourse();
  MultipleShootingProblem problem{course, OcpOptions{}};
  Eigen::VectorXd z;
  Eigen::VectorXd lambda;
  explicit Fixture(int N) {
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    State x0 = course.start.state();
    x0.segment<3>(3) << 0.1, -0.2, 0.3;
    problem.configure(N, 0.0, x0, course.vehicle.params);
    const Eigen::Vector3d reference(1.0, -2.0, -1.5);  // the receding horizon's terminal cost
    problem.setTerminalReference(&reference);
    const NlpDimensions d = problem.dimensions();
    z.resize(d.variables);
    for (int i = 0; i < d.variables; ++i) z[i] = 0.3 * U(rng);
    // Positions near the obstacles (at the top of a flyable one), inputs near hover.
    const int M = static_cast<int>(course.obstacles.size());
    for (int k = 0; k <= N; ++k) {
      const int o = MultipleShootingProblem::kStage * k;
      const EllipticCylinder& ob = course.obstacles[k % M];
      const bool flyable = course.canFlyOver(ob);
      z.segment<3>(o) << ob.center[0] + 0.3 * U(rng), ob.center[1] + 0.3 * U(rng),
          (flyable ? ob.top_z : -2.0) + 0.2 * U(rng);
      if (k < N)
        for (int i = 0; i < kNu; ++i) z[o + kNx + i] = 0.5 + 0.1 * U(rng);
    }
    lambda.resize(d.constraints);
    for (int i = 0; i < d.constraints; ++i) lambda[i] = U(rng);
  }
  Eigen::VectorXd g(const Eigen::VectorXd& zz) const {
    Eigen::VectorXd out(problem.dimensions().constraints);
    problem.constraints(zz.data(), out.data());
    return out;
  }
};

Eigen::MatrixXd denseFrom(int rows, int cols, const std::vector<int>& r, const std::vector<int>& c,
                          const std::vector<double>& v) {
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(rows, cols);
  for (std::size_t e = 0; e < v.size(); ++e) M(r[e], c[e]) += v[e];
  return M;
}

class ProblemDerivatives : public ::testing::TestWithParam<int> {};

TEST_P(ProblemDerivatives, JacobianMatchesDenseFiniteDifferences) {
  const Fixture f(GetParam());
  const NlpDimensions d = f.problem.dimensions();
  std::vector<int> r(d.jacobian_nonzeros), c(d.jacobian_nonzeros);
  std::vector<double> v(d.jacobian_nonzeros, std::nan(""));
  f.problem.jacobianStructure(r.data(), c.data());
  f.problem.jacobianValues(f.z.data(), v.data());
  for (double x : v) ASSERT_TRUE(std::isfinite(x));  // every entry written
  const Eigen::MatrixXd J = denseFrom(d.constraints, d.variables, r, c, v);
  const Eigen::MatrixXd Jfd =
      numdiff::jacobian([&](const Eigen::VectorXd& zz) { return f.g(zz); }, f.z);
  EXPECT_LT((J - Jfd).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + Jfd.cwiseAbs().maxCoeff()));
}

TEST_P(ProblemDerivatives, GradientMatchesFiniteDifferences) {
  const Fixture f(GetParam());
  const int n = f.problem.dimensions().variables;
  Eigen::VectorXd grad = Eigen::VectorXd::Constant(n, std::nan(""));
  f.problem.gradient(f.z.data(), grad.data());
  ASSERT_TRUE(grad.allFinite()) << "an entry was not written";  // maxCoeff would skip a NaN
  const Eigen::MatrixXd gfd = numdiff::jacobian(
      [&](const Eigen::VectorXd& zz) {
        return Eigen::VectorXd::Constant(1, f.problem.objective(zz.data()));
      },
      f.z);
  EXPECT_LT((grad.transpose() - gfd).cwiseAbs().maxCoeff(),
            1e-5 * (1.0 + gfd.cwiseAbs().maxCoeff()));
}

TEST_P(ProblemDerivatives, LagrangianHessianMatchesFiniteDifferences) {
  const Fixture f(GetParam());
  const NlpDimensions d = f.problem.dimensions();
  const double sigma = 0.7;
  std::vector<int> r(d.hessian_nonzeros), c(d.hessian_nonzeros);
  std::vector<double> v(d.hessian_nonzeros, std::nan(""));
  f.problem.hessianStructure(r.data(), c.data());
  for (int e = 0; e < d.hessian_nonzeros; ++e) ASSERT_GE(r[e], c[e]);  // lower triangle
  f.problem.hessianValues(f.z.data(), sigma, f.lambda.data(), v.data());
  for (double x : v) ASSERT_TRUE(std::isfinite(x));
  Eigen::MatrixXd H = denseFrom(d.variables, d.variables, r, c, v);
  H = H.selfadjointView<Eigen::Lower>();
  // Reference: finite differences of the exact gradient of the Lagrangian.
  std::vector<int> jr(d.jacobian_nonzeros), jc(d.jacobian_nonzeros);
  f.problem.jacobianStructure(jr.data(), jc.data());
  auto gradL = [&](const Eigen::VectorXd& zz) -> Eigen::VectorXd {
    Eigen::VectorXd gf(d.variables);
    f.problem.gradient(zz.data(), gf.data());
    std::vector<double> jv(d.jacobian_nonzeros);
    f.problem.jacobianValues(zz.data(), jv.data());
    Eigen::VectorXd out = sigma * gf;
    for (int e = 0; e < d.jacobian_nonzeros; ++e) out[jc[e]] += f.lambda[jr[e]] * jv[e];
    return out;
  };
  const Eigen::MatrixXd Hfd = numdiff::jacobian(gradL, f.z, 1e-6);
  EXPECT_LT((H - Hfd).cwiseAbs().maxCoeff(), 1e-5 * (1.0 + Hfd.cwiseAbs().maxCoeff()));
}

INSTANTIATE_TEST_SUITE_P(Horizons, ProblemDerivatives, ::testing::Values(1, 2, 5));

// The stage problem's dynamics by batches of stages (the solvers' evaluations): any batch size
// gives each stage the same values, bit for bit (lanes past n are padding); J is the AD
// Jacobian's, H adds the Lagrangian term's Hessian to what it holds, and the values equal the
// batched dynamics() of the trial points, bit for bit.
TEST(StageOcp, BatchesOfAnySizeGiveEachStageTheSameDerivatives) {
  const Fixture f(kLanes);
  const StageOcp& ocp = f.problem.stages();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  StageVector w[kLanes];
  State lambda[kLanes];
  for (int l = 0; l < kLanes; ++l) {
    w[l] = f.z.segment<kNw>(MultipleShootingProblem::kStage * l);
    w[l][kSlack] = 0.0;
    for (int i = 0; i < kNx; ++i) lambda[l][i] = U(rng);
  }
  struct Out {
    State F, Fv;
    DynamicsJacobian J;
    StageMatrix H;
  };
  auto run = [&](int first, int n, Out* out) {
    const StageVector* wp[kLanes];
    const State* lp[kLanes];
    State *Fp[kLanes], *Fv[kLanes];
    DynamicsJacobian* Jp[kLanes];
    StageMatrix* Hp[kLanes];
    for (int l = 0; l < n; ++l) {
      Out& o = out[first + l];
      o.H = StageMatrix::Identity();
      wp[l] = &w[first + l], lp[l] = &lambda[first + l];
      Fp[l] = &o.F, Fv[l] = &o.Fv, Jp[l] = &o.J, Hp[l] = &o.H;
    }
    ocp.dynamicsDerivatives(n, wp, lp, Fp, Jp, Hp);
    ocp.dynamics(n, wp, Fv);
  };
  Out all[kLanes], pieces[kLanes];
  run(0, kLanes, all);
  const int a = (kLanes - 1) / 2;  // pieces [0, a), [a, a + 1), [a + 1, kLanes), not empty
  if (a > 0) run(0, a, pieces);
  run(a, 1, pieces);
  if (a + 1 < kLanes) run(a + 1, kLanes - a - 1, pieces);
  for (int l = 0; l < kLanes; ++l) {
    EXPECT_EQ(all[l].F, pieces[l].F) << l;
    EXPECT_EQ(all[l].J, pieces[l].J) << l;
    EXPECT_EQ(all[l].H, pieces[l].H) << l;
    EXPECT_EQ(all[l].F, all[l].Fv) << l;
    DynamicsJacobian Jad;
    const State Fad = ocp.dynamicsJacobian(w[l], Jad);
    StageMatrix Had = StageMatrix::Identity();
    ocp.addDynamicsHessian(w[l], lambda[l], Had);
    EXPECT_LT((all[l].F - Fad).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((all[l].J - Jad).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_LT((all[l].H - Had).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_GT((all[l].H - StageMatrix::Identity()).cwiseAbs().maxCoeff(), 1e-6);
  }
}

TEST(MultipleShootingProblem, LayoutBoundsAndPacking) {
  Fixture f(5);
  const NlpDimensions d = f.problem.dimensions();
  EXPECT_EQ(d.variables, 17 * 5 + 12);
  EXPECT_EQ(d.constraints, 5 * (16 + 3));
  std::vector<double> zl(d.variables), zu(d.variables), gl(d.constraints), gu(d.constraints);
  f.problem.bounds(zl.data(), zu.data(), gl.data(), gu.data());
  // x_0 fixed to the initial state.
  for (int i = 0; i < kNx; ++i) EXPECT_EQ(zl[i], zu[i]);
  // The terminal window (T_t − 5 T_s = −0.2 s: every node) bounds every position.
  const double half = 0.8 * f.course.target.tolerance;
  EXPECT_NEAR(zu[17 * 3 + 0] - zl[17 * 3 + 0], 2 * half, 1e-12);
  // The active thrust limit: slacks free above 0.
  EXPECT_EQ(zl[16], 0.0);
  EXPECT_GT(zu[16], 1e10);
  const Trajectory tr = f.problem.unpack(f.z);
  const Eigen::VectorXd z2 = f.problem.pack(tr);
  for (int k = 0; k < 5; ++k) {
    const int o = 17 * k;
    if (k > 0) {
      EXPECT_EQ(z2.segment<kNx>(o), f.z.segment<kNx>(o));
    }
    EXPECT_EQ(z2.segment<kNu>(o + kNx), f.z.segment<kNu>(o + kNx));
    EXPECT_DOUBLE_EQ(z2[o + 16], std::max(0.0, tr.u[k].sum() - 2.2));  // slack = excess
  }
  for (int k = 0; k <= 5; ++k) EXPECT_EQ(tr.x[k], f.z.segment<kNx>(17 * k));
}

// The terminal window binds from node terminal_first_node on (2 by default; node 1 is the
// measured state carried one sample): here every node is in the window (T_t − 5 T_s < 0).
TEST(MultipleShootingProblem, TheTerminalWindowBindsFromItsFirstNode) {
  const Course c = smallCourse();
  const double half = 0.8 * c.target.tolerance;
  auto widths = [&](int first_node) {
    OcpOptions o;
    o.terminal_first_node = first_node;
    MultipleShootingProblem p(c, o);
    p.configure(5, 0.0, c.start.state(), c.vehicle.params);
    const NlpDimensions d = p.dimensions();
    std::vector<double> zl(d.variables), zu(d.variables), gl(d.constraints), gu(d.constraints);
    p.bounds(zl.data(), zu.data(), gl.data(), gu.data());
    std::vector<double> w;  // the px bound's width at nodes 1..5
    for (int k = 1; k <= 5; ++k) w.push_back(zu[17 * k] - zl[17 * k]);
    return w;
  };
  const std::vector<double> from2 = widths(OcpOptions{}.terminal_first_node), from1 = widths(1);
  EXPECT_EQ(OcpOptions{}.terminal_first_node, 2);
  EXPECT_GT(from2[0], 1e19);  // node 1: free
  EXPECT_NEAR(from1[0], 2 * half, 1e-12);
  for (int k = 2; k <= 5; ++k) {
    EXPECT_NEAR(from2[k - 1], 2 * half, 1e-12) << k;
    EXPECT_NEAR(from1[k - 1], 2 * half, 1e-12) << k;
  }
}

// The largest bound or constraint violation, against its definition; with kept scratch storage
// the same value, and a smaller problem after a larger one reuses that storage.
TEST(MaxViolation, IsTheLargestViolationAndReusesItsScratch) {
  ViolationScratch scratch;
  const double* kept = nullptr;
  for (const int N : {5, 3}) {
    Fixture f(N);
    const NlpDimensions d = f.problem.dimensions();
    std::vector<double> zl(d.variables), zu(d.variables), gl(d.constraints), gu(d.constraints);
    f.problem.bounds(zl.data(), zu.data(), gl.data(), gu.data());
    const Eigen::VectorXd g = f.g(f.z);
    double expected = 0.0;
    for (int i = 0; i < d.variables; ++i)
      expected = std::max({expected, zl[i] - f.z[i], f.z[i] - zu[i]});
    for (int i = 0; i < d.constraints; ++i)
      expected = std::max({expected, gl[i] - g[i], g[i] - gu[i]});
    ASSERT_GT(expected, 0.0);  // the fixture's random point violates something
    EXPECT_EQ(maxViolation(f.problem, f.z), expected);
    EXPECT_EQ(maxViolation(f.problem, f.z, scratch), expected);
    if (kept) {
      EXPECT_EQ(scratch.g.data(), kept);  // N = 3 after N = 5: no new allocation
    }
    kept = scratch.g.data();
  }
}

TEST(MultipleShootingProblem, ShiftMovesStagesForward) {
  Fixture f(5);
  PrimalDual prev;
  prev.z = f.z;
  prev.lambda = f.lambda;
  prev.lower_multipliers = Eigen::VectorXd::Ones(f.z.size());
  prev.upper_multipliers = Eigen::VectorXd::Constant(f.z.size(), 2.0);
  MultipleShootingProblem next(f.course, OcpOptions{});
  const State x1 = f.z.segment<kNx>(17);
  next.configure(4, 0.1, x1, f.course.vehicle.params);
  const PrimalDual s = next.shift(prev, 5);
  ASSERT_EQ(s.z.size(), 17 * 4 + 12);
  EXPECT_EQ(s.z.segment(17, 17 * 3), prev.z.segment(34, 17 * 3));
  EXPECT_EQ(s.z.tail<kNx>(), prev.z.tail<kNx>());
  EXPECT_EQ(s.lambda.head(19), prev.lambda.segment(19, 19));
  // Not shrinking: the last stage is repeated, ending where the old horizon ended.
  MultipleShootingProblem same(f.course, OcpOptions{});
  same.configure(5, 0.1, x1, f.course.vehicle.params);
  const PrimalDual r = same.shift(prev, 5);
  EXPECT_EQ(r.z.size(), prev.z.size());
  EXPECT_EQ(r.z.segment<kNx>(17 * 4), prev.z.tail<kNx>());
}

}  // namespace
}  // namespace quadnav
