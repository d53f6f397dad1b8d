#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "quadnav/solvers/riccati_recursion.hpp"
#include "tests/random_riccati_qp.hpp"

namespace quadnav {
namespace {

using test_problems::RandomQp;

class RiccatiAgainstDense : public ::testing::TestWithParam<int> {};

TEST_P(RiccatiAgainstDense, StepAndMultipliersEqualTheDenseKktSolve) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    RandomQp qp(GetParam(), seed, 0.5);
    const double delta = seed == 3 ? 1e-3 : 0.0;
    ASSERT_EQ(riccatiSolve(qp.st, qp.N, qp.dx0, delta), -1);
    Eigen::MatrixXd K;
    Eigen::VectorXd rhs;
    int n, m;
    qp.dense(delta, K, rhs, n, m);
    const Eigen::VectorXd sol = K.fullPivLu().solve(rhs);
    double scale = 1.0 + sol.cwiseAbs().maxCoeff();
    for (int k = 0; k <= qp.N; ++k) {
      const int len = k < qp.N ? kNw : kNx;
      EXPECT_LT((qp.st[k].dw.head(len) - sol.segment(kNw * k, len)).cwiseAbs().maxCoeff(),
                1e-9 * scale)
          << "stage " << k;
      EXPECT_LT((qp.st[k].lambda - sol.segment<kNx>(n + kNx * k)).cwiseAbs().maxCoeff(),
                1e-9 * scale)
          << "stage " << k;
    }
  }
}

TEST_P(RiccatiAgainstDense, ResolveAndRefineReproduceTheSolve) {
  RandomQp qp(GetParam(), 11, 0.5);
  ASSERT_EQ(riccatiSolve(qp.st, qp.N, qp.dx0, 0.0), -1);
  std::vector<RiccatiStage> first = qp.st, scratch(qp.N + 1);
  riccatiResolve(qp.st, qp.N, qp.dx0);  // same data, stored factorisation
  for (int k = 0; k <= qp.N; ++k)
    EXPECT_LT((qp.st[k].dw - first[k].dw).cwiseAbs().maxCoeff(), 1e-10) << k;
  // Perturb the solution; one refinement step brings it back.
  for (int k = 0; k <= qp.N; ++k) qp.st[k].dw.head<kNx>().array() += 1e-3;
  qp.st[qp.N].dw.tail<kNv>().setZero();
  const double residual = riccatiRefine(qp.st, scratch, qp.N, qp.dx0, 0.0);
  EXPECT_GT(residual, 1e-6);
  for (int k = 0; k <= qp.N; ++k)
    EXPECT_LT((qp.st[k].dw - first[k].dw).cwiseAbs().maxCoeff(), 1e-9) << k;
}

// riccatiFactorise leaves the factors riccatiSolve leaves, bit for bit, and resolving with them
// gives the solve's step.
TEST_P(RiccatiAgainstDense, FactoriseLeavesTheSolvesFactors) {
  RandomQp solved(GetParam(), 12, 0.5), factorised = solved;
  ASSERT_EQ(riccatiSolve(solved.st, solved.N, solved.dx0, 1e-3), -1);
  ASSERT_EQ(riccatiFactorise(factorised.st, factorised.N, 1e-3), -1);
  for (int k = 0; k <= solved.N; ++k) {
    EXPECT_EQ(factorised.st[k].P, solved.st[k].P) << k;
    EXPECT_EQ(factorised.st[k].Kt, solved.st[k].Kt) << k;
    EXPECT_EQ(factorised.st[k].L, solved.st[k].L) << k;
  }
  riccatiResolve(factorised.st, factorised.N, factorised.dx0);
  for (int k = 0; k <= solved.N; ++k)
    EXPECT_LT((factorised.st[k].dw - solved.st[k].dw).cwiseAbs().maxCoeff(), 1e-10) << k;
}

INSTANTIATE_TEST_SUITE_P(Horizons, RiccatiAgainstDense, ::testing::Values(1, 2, 7));

// The Cholesky of some R̄_k fails exactly when the dense KKT matrix lacks the inertia
// (n positive, m negative eigenvalues) an interior point needs.
TEST(RiccatiRecursion, CholeskyFailsExactlyWhenTheDenseInertiaIsWrong) {
  int good = 0, bad = 0;
  for (unsigned seed = 1; seed <= 120; ++seed) {
    const int N = 1 + seed % 4;
    const double shifts[] = {0.5, -0.1, -0.3, -0.6, -1.0, -2.0};
    RandomQp qp(N, seed, shifts[seed % 6]);
    const bool riccati_ok = riccatiSolve(qp.st, qp.N, qp.dx0, 0.0) == -1;
    Eigen::MatrixXd K;
    Eigen::VectorXd rhs;
    int n, m;
    qp.dense(0.0, K, rhs, n, m);
    // The KKT matrix here is [H −Gᵀ; G 0]; [H Gᵀ; G 0] is similar in inertia to it.
    Eigen::MatrixXd Ks = K;
    Ks.topRightCorner(n, m) *= -1.0;
    const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Ks).eigenvalues();
    const int pos = static_cast<int>((ev.array() > 1e-10).count());
    const int neg = static_cast<int>((ev.array() < -1e-10).count());
    const bool dense_ok = pos == n && neg == m;
    EXPECT_EQ(riccati_ok, dense_ok) << "seed " << seed;
    (dense_ok ? good : bad)++;
  }
  EXPECT_GT(good, 10);  // both cases were exercised
  EXPECT_GT(bad, 10);
}

TEST(RiccatiRecursion, RegularisationRestoresTheInertia) {
  RandomQp qp(5, 3, -3.0);
  ASSERT_GE(riccatiSolve(qp.st, qp.N, qp.dx0, 0.0), 0);
  EXPECT_EQ(riccatiSolve(qp.st, qp.N, qp.dx0, 10.0), -1);
}

}  // namespace
}  // namespace quadnav
