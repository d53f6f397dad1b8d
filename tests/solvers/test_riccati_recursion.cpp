#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "quadnav/solvers/riccati_recursion.hpp"

namespace quadnav {
namespace {

// A random stage-wise QP: H_k symmetric (positive definite plus `shift`·I, so a negative shift
// makes it indefinite), random dynamics, gradients and defects.
struct RandomQp {
  int N;
  std::vector<RiccatiStage> st;
  State dx0;
  RandomQp(int n, unsigned seed, double shift) : N(n), st(n + 1) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> G(0.0, 1.0);
    auto mat = [&](auto& M) {
      for (int i = 0; i < M.rows(); ++i)
        for (int j = 0; j < M.cols(); ++j) M(i, j) = G(rng);
    };
    for (int k = 0; k <= N; ++k) {
      StageMatrix L;
      mat(L);
      st[k].H = 0.2 * L * L.transpose() + shift * StageMatrix::Identity();
      mat(st[k].g);
      mat(st[k].J);
      st[k].J *= 0.5;
      st[k].J.leftCols<kNx>() += Eigen::Matrix<double, kNx, kNx>::Identity();
      mat(st[k].b);
    }
    mat(dx0);
  }
  // Dense KKT of the same QP: variables [x_0 v_0 … x_{N−1} v_{N−1} x_N], equality rows
  // x_0 = dx0 and x_{k+1} − A_k x_k − B_k v_k = b_k; L = ½zᵀHz + gᵀz − λᵀ(Gz − e).
  void dense(double delta, Eigen::MatrixXd& K, Eigen::VectorXd& rhs, int& n, int& m) const {
    n = kNw * N + kNx;
    m = kNx * (N + 1);
    K.setZero(n + m, n + m);
    rhs.setZero(n + m);
    for (int k = 0; k <= N; ++k) {
      const int o = kNw * k, len = k < N ? kNw : kNx;
      const StageMatrix H = st[k].H;
      K.block(o, o, len, len) = H.topLeftCorner(len, len);
      K.block(o, o, len, len).diagonal().array() += delta;
      rhs.segment(o, len) = -st[k].g.head(len);
    }
    Eigen::MatrixXd Gm = Eigen::MatrixXd::Zero(m, n);
    Eigen::VectorXd e(m);
    Gm.block(0, 0, kNx, kNx).setIdentity();
    e.head<kNx>() = dx0;
    for (int k = 0; k < N; ++k) {
      const int r = kNx * (k + 1);
      Gm.block(r, kNw * (k + 1), kNx, kNx).setIdentity();
      Gm.block(r, kNw * k, kNx, kNw) = -st[k].J;
      e.segment<kNx>(r) = st[k].b;
    }
    K.topRightCorner(n, m) = -Gm.transpose();
    K.bottomLeftCorner(m, n) = Gm;
    rhs.tail(m) = e;
  }
};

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
