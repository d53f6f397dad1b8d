#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "quadnav/solvers/stage_qp.hpp"

namespace quadnav {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A random strictly convex QP of N intervals, feasible by construction (every bound and row
// holds with room at a random point w̄ that satisfies the dynamics from dx0): random Hessians,
// dynamics, bounds on the inputs and the slack and on one state, two rows per stage (one of
// them two-sided), a gradient large enough that some inequalities are active. Stage N's
// controls are not variables. `position_rows` more rows act on the position Δw[0..2] alone, as
// the box and obstacle rows do (the first two-sided, the others lower bounds).
std::vector<QpStage> randomQp(int N, std::uint64_t seed, int rows = 2,
                              const State& dx0 = State::Zero(), int position_rows = 0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(-0.1, 0.2);
  std::vector<QpStage> st(N + 1);
  std::vector<StageVector> bar(N + 1);
  for (int k = 0; k <= N; ++k) {
    bar[k] =
        StageVector::NullaryExpr([&](Eigen::Index i) { return i < kNx ? 0.1 * n(rng) : u(rng); });
    if (k == 0) bar[k].head<kNx>() = dx0;
    if (k == N) bar[k].tail<kNv>().setZero();
  }
  for (int k = 0; k <= N; ++k) {
    QpStage& s = st[k];
    StageMatrix L = StageMatrix::NullaryExpr([&](Eigen::Index, Eigen::Index) { return n(rng); });
    s.H = 0.1 * L * L.transpose() + 0.5 * StageMatrix::Identity();
    s.g = StageVector::NullaryExpr([&](Eigen::Index) { return 3.0 * n(rng); });
    s.J = DynamicsJacobian::NullaryExpr([&](Eigen::Index, Eigen::Index) { return 0.3 * n(rng); });
    s.J.leftCols<kNx>() += Eigen::Matrix<double, kNx, kNx>::Identity();
    if (k < N) s.b = bar[k + 1].head<kNx>() - s.J * bar[k];
    s.lo.setConstant(-kInf);
    s.hi.setConstant(kInf);
    for (int i = 0; i < kNw; ++i) s.free[i] = !(k == 0 && i < kNx) && !(k == N && i >= kNx);
    for (int i = kNx; i < kNw; ++i)
      if (s.free[i]) s.lo[i] = -0.2, s.hi[i] = 0.3;
    if (k > 0) s.lo[0] = bar[k][0] - 0.3;  // a state bound
    s.m = rows + position_rows;
    s.C = RowJacobian::Zero(s.m + 1, kNw);  // one row more than used, as the workspaces have
    s.rl.setConstant(s.m + 1, -kInf);
    s.ru.setConstant(s.m + 1, kInf);
    s.yl.setZero(s.m + 1);
    s.yu.setZero(s.m + 1);
    for (int r = 0; r < rows; ++r)
      for (int j : {0, 1, 2, kNx + r}) s.C(r, j) = n(rng);
    for (int r = rows; r < s.m; ++r)
      for (int j : {0, 1, 2}) s.C(r, j) = n(rng);
    const Eigen::VectorXd c = s.C * bar[k];
    if (rows > 0) s.rl[0] = c[0] - 0.1, s.ru[0] = c[0] + 0.1;
    if (rows > 1) s.rl[1] = c[1] - 0.05;
    for (int r = rows; r < s.m; ++r) s.rl[r] = c[r] - 0.02;
    if (position_rows > 0) s.ru[rows] = c[rows] + 0.02;
  }
  return st;
}

struct Kkt {
  double stationarity = 0, primal = 0, complementarity = 0, min_multiplier = 0, max_multiplier = 0;
};

// The KKT conditions of the QP, computed here independently of the solver's own residuals;
// with `elastic` > 0 those of its elastic mode: a row's violation e ≥ 0 (the least that makes
// it hold) enters its slack, and its multiplier's complement ρ − y pairs with e.
Kkt kkt(const std::vector<QpStage>& st, int N, const State& dx0, double elastic = 0.0) {
  Kkt e;
  auto pair = [&](double z, double slack) {
    e.complementarity = std::max(e.complementarity, std::abs(z * slack));
    e.min_multiplier = std::min(e.min_multiplier, z);
    e.max_multiplier = std::max(e.max_multiplier, z);
    e.primal = std::max(e.primal, -slack);
  };
  e.primal = (st[0].dw.head<kNx>() - dx0).cwiseAbs().maxCoeff();
  for (int k = 0; k <= N; ++k) {
    const QpStage& s = st[k];
    StageVector r = s.H * s.dw + s.g - s.zl + s.zu;
    r.head<kNx>() -= s.lambda;
    if (k < N) {
      r += s.J.transpose() * st[k + 1].lambda;
      e.primal =
          std::max(e.primal, (s.J * s.dw + s.b - st[k + 1].dw.head<kNx>()).cwiseAbs().maxCoeff());
    }
    const Eigen::VectorXd c = s.C.topRows(s.m) * s.dw;
    r += s.C.topRows(s.m).transpose() * (s.yu.head(s.m) - s.yl.head(s.m));
    for (int i = 0; i < kNw; ++i) {
      if (!s.free[i]) continue;
      e.stationarity = std::max(e.stationarity, std::abs(r[i]));
      if (std::isfinite(s.lo[i])) pair(s.zl[i], s.dw[i] - s.lo[i]);
      if (std::isfinite(s.hi[i])) pair(s.zu[i], s.hi[i] - s.dw[i]);
    }
    auto side = [&](double y, double slack) {
      const double e_side = elastic > 0.0 ? std::max(0.0, -slack) : 0.0;
      pair(y, slack + e_side);
      if (elastic > 0.0) pair(elastic - y, e_side);
    };
    for (int i = 0; i < s.m; ++i) {
      if (std::isfinite(s.rl[i])) side(s.yl[i], c[i] - s.rl[i]);
      if (std::isfinite(s.ru[i])) side(s.yu[i], s.ru[i] - c[i]);
    }
  }
  return e;
}

class StageQpRandom : public ::testing::TestWithParam<int> {};

// Solves randomQp(N, seed, 2, dx0, position_rows) and checks that the answer is a KKT point
// (a convex QP's KKT point is its solution: checking the conditions checks the answer).
std::vector<QpStage> solveToKktPoint(int N, std::uint64_t seed, int position_rows, Kkt& e,
                                     const QpOptions& o = {}, QpResult* result = nullptr) {
  const State dx0 = State::Constant(0.2);
  std::vector<QpStage> st = randomQp(N, seed, 2, dx0, position_rows);
  StageQpSolver solver;
  const QpResult r = solver.solve(st, N, dx0, o);
  if (result) *result = r;
  EXPECT_EQ(r.status, QpStatus::kSolved) << "seed " << seed << " after " << r.iterations;
  e = kkt(st, N, dx0);
  EXPECT_LT(e.stationarity, 1e-7) << "seed " << seed;
  EXPECT_LT(e.primal, 1e-7) << "seed " << seed;
  EXPECT_LT(e.complementarity, 1e-7) << "seed " << seed;
  EXPECT_GE(e.min_multiplier, 0.0) << "seed " << seed;
  return st;
}

TEST_P(StageQpRandom, SolutionSatisfiesTheKktConditionsWithActiveInequalities) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    Kkt e;
    solveToKktPoint(GetParam(), seed, 0, e);
    EXPECT_GT(e.max_multiplier, 1e-2) << "seed " << seed << ": no inequality is active";
  }
}

INSTANTIATE_TEST_SUITE_P(Horizons, StageQpRandom, ::testing::Values(1, 3, 12));

// Slacks and multipliers stepping each to their own boundary (QpOptions::split_step, RTI's)
// reach the same kind of answer: a KKT point with active inequalities, rows on the position too.
TEST_P(StageQpRandom, SplitStepsSolveTheQpToAKktPoint) {
  QpOptions split;
  split.split_step = true;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    Kkt e;
    solveToKktPoint(GetParam(), seed, 4, e, split);
    EXPECT_GT(e.max_multiplier, 1e-2) << "seed " << seed << ": no inequality is active";
  }
}

// A solve that goes on without Mehrotra's corrector once its residual stalls
// (QpOptions::stall_iterations) or grows (stall_growth), as RTI's do, still ends at a KKT point;
// the QPs where it did drop it are counted, so that the centred steps are what the test checks.
TEST_P(StageQpRandom, WithoutTheCorrectorAfterAStallTheQpIsStillSolved) {
  QpOptions stall, growth;
  stall.split_step = growth.split_step = true;
  stall.stall_iterations = 1;
  growth.stall_growth = 1.0;
  for (const QpOptions& o : {stall, growth}) {
    int dropped = 0;
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
      Kkt e;
      QpResult r;
      solveToKktPoint(GetParam(), seed, 4, e, o, &r);
      dropped += r.corrector_dropped;
    }
    EXPECT_GT(dropped, 0) << (o.stall_iterations > 0 ? "stall" : "growth");
  }
}

// Rows on the position alone (the box and the obstacles) go through the solver's dense m×3
// block, the others through their sparsity pattern: both, mixed in one stage, solve the QP.
TEST_P(StageQpRandom, RowsOnThePositionAloneSolveAsAnyRow) {
  double position_multiplier = 0.0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    Kkt e;
    const std::vector<QpStage> st = solveToKktPoint(GetParam(), seed, 4, e);
    for (const QpStage& s : st)
      position_multiplier = std::max(
          {position_multiplier, s.yl.segment(2, 4).maxCoeff(), s.yu.segment(2, 4).maxCoeff()});
  }
  EXPECT_GT(position_multiplier, 1e-2) << "no row on the position is active";
}

// The solver keeps its workspaces (the condensed Hessian's base and the rows left out among
// them) from one solve to the next: a second, different QP gets the answer a fresh solver
// gives, bit for bit.
TEST_P(StageQpRandom, AReusedSolverAnswersAsAFreshOne) {
  const int N = GetParam();
  const State dx0 = State::Constant(0.2);
  std::vector<QpStage> first = randomQp(N, 21, 2, dx0, 3), second = randomQp(N, 22, 2, dx0, 3);
  std::vector<QpStage> again = second;
  StageQpSolver reused, fresh;
  QpOptions o;
  o.screen_radius = 0.05;  // rows left out in the first solve alone
  const QpResult f = reused.solve(first, N, dx0, o);
  ASSERT_EQ(f.status, QpStatus::kSolved);
  EXPECT_GT(f.screened, 0);
  o.screen_radius = 0.0;
  const QpResult a = reused.solve(second, N, dx0, o);
  const QpResult b = fresh.solve(again, N, dx0, o);
  ASSERT_EQ(a.status, QpStatus::kSolved);
  EXPECT_EQ(a.iterations, b.iterations);
  for (int k = 0; k <= N; ++k) {
    EXPECT_EQ(second[k].dw, again[k].dw) << k;
    EXPECT_EQ(second[k].lambda, again[k].lambda) << k;
  }
}

// The elastic mode of a QP whose rows can all hold, with a weight above its multipliers (an
// exact penalty): the QP's own answer, no row violated.
TEST_P(StageQpRandom, TheElasticModeOfAFeasibleQpGivesItsAnswer) {
  const int N = GetParam();
  const State dx0 = State::Constant(0.2);
  QpOptions elastic;
  elastic.elastic_weight = 1e4;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    std::vector<QpStage> hard = randomQp(N, seed, 2, dx0, 4), soft = hard;
    StageQpSolver a, b;
    ASSERT_EQ(a.solve(hard, N, dx0, QpOptions{}).status, QpStatus::kSolved) << seed;
    const QpResult r = b.solve(soft, N, dx0, elastic);
    ASSERT_EQ(r.status, QpStatus::kSolved) << seed;
    EXPECT_LT(r.elastic_violation, 1e-7) << seed;
    // (Both to t·z ≤ 1e-8: a side at its bound with a multiplier near 0 is placed to ~1e-5.)
    for (int k = 0; k <= N; ++k) EXPECT_LT((hard[k].dw - soft[k].dw).norm(), 1e-5) << seed;
    const Kkt e = kkt(soft, N, dx0);
    EXPECT_LT(e.stationarity, 1e-7) << seed;
    EXPECT_LT(e.primal, 1e-7) << seed;
    EXPECT_GT(e.max_multiplier, 1e-2) << seed;
  }
}

// A row that asks for an input beyond its bound (stage 2's first input ≥ 0.5, bounded by 0.3):
// no solution; in elastic mode the input at its bound, the row violated by the 0.2 left, its
// multiplier at the weight, and the elastic problem's KKT conditions hold.
TEST(StageQp, AnElasticQpViolatesItsRowsByNoMoreThanItMust) {
  const int N = 4;
  std::vector<QpStage> st = randomQp(N, 6);
  st[2].C.row(1).setZero();
  st[2].C(1, kNx) = 1.0;
  st[2].rl[1] = 0.5;
  std::vector<QpStage> soft = st;
  StageQpSolver solver;
  QpOptions o;
  o.max_iterations = 200;
  EXPECT_NE(solver.solve(st, N, State::Zero(), o).status, QpStatus::kSolved);
  o.elastic_weight = 1e3;
  const QpResult r = solver.solve(soft, N, State::Zero(), o);
  ASSERT_EQ(r.status, QpStatus::kSolved) << r.iterations;
  EXPECT_NEAR(soft[2].dw[kNx], 0.3, 1e-6);
  EXPECT_NEAR(r.elastic_violation, 0.2, 1e-6);
  EXPECT_NEAR(soft[2].yl[1], 1e3, 1e-3);
  const Kkt e = kkt(soft, N, State::Zero(), o.elastic_weight);
  EXPECT_LT(e.stationarity, 1e-7);
  EXPECT_LT(e.primal, 1e-7);
  EXPECT_LT(e.complementarity, 1e-6);
  EXPECT_GE(e.min_multiplier, 0.0);
  o.warm = true;
  EXPECT_THROW(solver.solve(soft, N, State::Zero(), o), std::invalid_argument);
}

TEST(StageQp, WithoutInequalitiesItIsTheRiccatiSolve) {
  const int N = 6;
  std::vector<QpStage> st = randomQp(N, 3, 0);
  std::vector<RiccatiStage> ric(N + 1);
  for (int k = 0; k <= N; ++k) {
    QpStage& s = st[k];
    s.lo.setConstant(-kInf);
    s.hi.setConstant(kInf);
    ric[k].H = s.H;
    ric[k].g = s.g;
    ric[k].J = s.J;
    ric[k].b = s.b;
  }
  for (int i = kNx; i < kNw; ++i) {  // stage N's controls are no variables: identity rows
    ric[N].H.row(i).setZero();
    ric[N].H.col(i).setZero();
    ric[N].H(i, i) = 1.0;
    ric[N].g[i] = 0.0;
  }
  const State dx0 = State::Constant(-0.1);
  ASSERT_LT(riccatiSolve(ric, N, dx0, 0.0), 0);
  StageQpSolver solver;
  ASSERT_EQ(solver.solve(st, N, dx0, QpOptions{}).status, QpStatus::kSolved);
  for (int k = 0; k <= N; ++k) {
    EXPECT_LT((st[k].dw - ric[k].dw).cwiseAbs().maxCoeff(), 1e-9) << "stage " << k;
    EXPECT_LT((st[k].lambda - ric[k].lambda).cwiseAbs().maxCoeff(), 1e-9) << "stage " << k;
  }
}

// The tangential predictor: for a small move of x_0 the solution's first-order change equals
// the re-solved QP's up to second-order terms (the active set does not change).
TEST(StageQp, SensitivityPredictsTheSolutionForANearbyInitialState) {
  const int N = 8;
  std::vector<QpStage> base = randomQp(N, 5);
  StageQpSolver solver;
  QpOptions o;
  o.tol = 1e-9;
  std::vector<QpStage> predicted = base;
  const QpResult r0 = solver.solve(predicted, N, State::Zero(), o);
  ASSERT_EQ(r0.status, QpStatus::kSolved) << r0.iterations << " " << r0.residual;
  const std::vector<QpStage> at_zero = predicted;
  ASSERT_TRUE(solver.factoriseAtSolution(predicted, N));
  const State dx0 = State::LinSpaced(-1e-3, 1e-3);
  solver.sensitivity(predicted, N, dx0);
  std::vector<QpStage> exact = base;
  ASSERT_EQ(solver.solve(exact, N, dx0, o).status, QpStatus::kSolved);
  double change = 0.0, error = 0.0;
  for (int k = 0; k <= N; ++k) {
    change = std::max(change, (exact[k].dw - at_zero[k].dw).cwiseAbs().maxCoeff());
    error = std::max(error, (exact[k].dw - predicted[k].dw).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(change, 1e-5);
  EXPECT_LT(error, 1e-2 * change);
}

// The QP of the next SQP iteration, as RTI builds it: linearised at w + Δw, so its solution
// moves to Δw = 0 (bounds, rows, gradient and defects shifted), with the same multipliers.
void recentre(std::vector<QpStage>& st, int N) {
  for (int k = 0; k <= N; ++k) {
    QpStage& s = st[k];
    const Eigen::VectorXd c = s.C.topRows(s.m) * s.dw;
    s.lo -= s.dw;
    s.hi -= s.dw;
    s.rl.head(s.m) -= c;
    s.ru.head(s.m) -= c;
    s.g += s.H * s.dw;
    if (k < N) s.b += s.J * s.dw - st[k + 1].dw.head<kNx>();
  }
}

// randomQp with 6 position rows of which 3 lie 5 (in units of the row) below their bound.
std::vector<QpStage> qpWithFarRows(int N, std::uint64_t seed, const State& dx0) {
  std::vector<QpStage> st = randomQp(N, seed, 2, dx0, 6);
  for (QpStage& s : st)
    for (int r = 5; r < 8; ++r) s.rl[r] -= 5.0 * s.C.row(r).head<3>().norm();
  return st;
}

// Rows left out as far from their bounds: the answer is still a KKT point of the whole QP
// (kkt() reads every row, and a left-out row's multipliers are 0), and the same point as
// with every row kept.
TEST_P(StageQpRandom, RowsLeftOutAsFarGiveTheWholeQpsAnswer) {
  const int N = GetParam();
  const State dx0 = State::Constant(0.2);
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    std::vector<QpStage> all = qpWithFarRows(N, seed, dx0), screened = all;
    QpOptions o;
    StageQpSolver a, b;
    ASSERT_EQ(a.solve(all, N, dx0, o).status, QpStatus::kSolved);
    o.screen_radius = 1.0;
    const QpResult r = b.solve(screened, N, dx0, o);
    ASSERT_EQ(r.status, QpStatus::kSolved) << "seed " << seed;
    EXPECT_GE(r.screened, 3 * N) << "seed " << seed;
    const Kkt e = kkt(screened, N, dx0);
    EXPECT_LT(e.stationarity, 1e-7) << "seed " << seed;
    EXPECT_LT(e.primal, 1e-7) << "seed " << seed;
    EXPECT_LT(e.complementarity, 1e-7) << "seed " << seed;
    EXPECT_GE(e.min_multiplier, 0.0) << "seed " << seed;
    for (int k = 0; k <= N; ++k)
      EXPECT_LT((all[k].dw - screened[k].dw).cwiseAbs().maxCoeff(), 1e-6) << "seed " << seed;
  }
}

// A row that looks far at the start but that the answer without it violates: it is put back,
// and the QP solved again to the answer with every row kept.
TEST(StageQp, ALeftOutRowTheAnswerViolatesIsPutBack) {
  const int N = 6;
  const State dx0 = State::Constant(0.2);
  std::vector<QpStage> st = randomQp(N, 3, 2, dx0, 1);
  StageQpSolver free_solver;
  ASSERT_EQ(free_solver.solve(st, N, dx0, QpOptions{}).status, QpStatus::kSolved);
  // On stage 3: c = −Δp/|Δp| ≥ −|Δp|/2 cuts the answer off; at the start (Δp = 0) it is
  // |Δp|/2 from its bound, more than the radius |Δp|/4 (and a fresh solver has no last step).
  const Eigen::Vector3d dp = st[3].dw.head<3>();
  ASSERT_GT(dp.norm(), 1e-3);
  for (QpStage& s : st) {
    s.dw.setZero();
    s.lambda.setZero();
  }
  QpStage& s = st[3];
  const int r = s.m++;
  s.C.row(r).setZero();
  s.C.row(r).head<3>() = -dp.transpose() / dp.norm();
  s.rl[r] = -0.5 * dp.norm();
  std::vector<QpStage> kept = st;
  QpOptions o;
  StageQpSolver a, b;
  ASSERT_EQ(a.solve(kept, N, dx0, o).status, QpStatus::kSolved);
  o.screen_radius = 0.25 * dp.norm();
  const QpResult q = b.solve(st, N, dx0, o);
  ASSERT_EQ(q.status, QpStatus::kSolved);
  EXPECT_EQ(q.resolves, 1);
  EXPECT_GT(st[3].yl[r], 1e-3) << "the row put back is active";
  EXPECT_LT(kkt(st, N, dx0).primal, 1e-7);
  for (int k = 0; k <= N; ++k) EXPECT_LT((kept[k].dw - st[k].dw).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(StageQp, WarmStartFromTheLastMultipliersTakesFewerIterations) {
  const int N = 12;
  std::vector<QpStage> st = randomQp(N, 7);
  StageQpSolver solver;
  const QpResult cold = solver.solve(st, N, State::Zero(), QpOptions{});
  ASSERT_EQ(cold.status, QpStatus::kSolved);
  recentre(st, N);
  for (QpStage& s : st) s.b.array() += 1e-3;  // the next step's QP is a little different
  std::vector<QpStage> again = st;
  QpOptions warm;
  warm.warm = true;
  const QpResult w = solver.solve(st, N, State::Zero(), warm);
  ASSERT_EQ(w.status, QpStatus::kSolved);
  EXPECT_LT(kkt(st, N, State::Zero()).stationarity, 1e-7);
  const QpResult c = solver.solve(again, N, State::Zero(), QpOptions{});
  EXPECT_LT(w.iterations, c.iterations);
}

TEST(StageQp, NonFiniteDataIsAFailureNotAnAnswer) {
  const int N = 3;
  std::vector<QpStage> st = randomQp(N, 2);
  st[2].g[kNx] = std::nan("");
  StageQpSolver solver;
  EXPECT_EQ(solver.solve(st, N, State::Zero(), QpOptions{}).status, QpStatus::kFailure);
}

TEST(StageQp, AnInfeasibleQpEndsWithoutASolution) {
  const int N = 4;
  std::vector<QpStage> st = randomQp(N, 6);
  st[2].lo[kNx] = 0.4;  // above its upper bound 0.3
  StageQpSolver solver;
  QpOptions o;
  o.max_iterations = 200;
  EXPECT_NE(solver.solve(st, N, State::Zero(), o).status, QpStatus::kSolved);
}

TEST(StageQp, AnIterationCapIsReportedAsSuch) {
  const int N = 5;
  std::vector<QpStage> st = randomQp(N, 4);
  StageQpSolver solver;
  QpOptions o;
  o.max_iterations = 2;
  const QpResult r = solver.solve(st, N, State::Zero(), o);
  EXPECT_EQ(r.status, QpStatus::kIterationCap);
  EXPECT_EQ(r.iterations, 2);
  EXPECT_GT(r.residual, o.tol);
}

}  // namespace
}  // namespace quadnav
