#pragma once
// A random stage-wise equality-constrained QP for the Riccati recursion: its tests compare it
// with a dense KKT solve, bench_ocp times it (BM_RiccatiRecursion).
#include <Eigen/Dense>
#include <random>
#include <vector>

#include "quadnav/solvers/riccati_recursion.hpp"

namespace quadnav::test_problems {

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

}  // namespace quadnav::test_problems
