#include "quadnav/solvers/riccati_recursion.hpp"

namespace quadnav {

// Products of these small fixed-size blocks are written with lazyProduct(): Eigen would send
// 12×12 products through its cache-blocked GEMM kernel, several times slower at these sizes.
int riccatiSolve(std::vector<RiccatiStage>& st, int N, const State& dx0, double delta) {
  using MatX = Eigen::Matrix<double, kNx, kNx>;
  using MatVX = Eigen::Matrix<double, kNv, kNx>;
  using MatV = Eigen::Matrix<double, kNv, kNv>;
  // Backward sweep: V_k(Δx) = ½ Δxᵀ P_k Δx + p_kᵀ Δx.
  RiccatiStage& last = st[N];
  last.P = last.H.topLeftCorner<kNx, kNx>().selfadjointView<Eigen::Lower>();
  last.P.diagonal().array() += delta;
  last.p = last.g.head<kNx>();
  for (int k = N - 1; k >= 0; --k) {
    RiccatiStage& s = st[k];
    const RiccatiStage& n = st[k + 1];
    const auto A = s.J.leftCols<kNx>();
    const auto B = s.J.rightCols<kNv>();
    const Eigen::Matrix<double, kNx, kNv> PB = n.P.lazyProduct(B);
    const MatX PA = n.P.lazyProduct(A);
    MatV Rb = s.H.bottomRightCorner<kNv, kNv>().selfadjointView<Eigen::Lower>();
    Rb.noalias() += B.transpose().lazyProduct(PB);
    Rb.diagonal().array() += delta;
    MatVX Sb = s.H.bottomLeftCorner<kNv, kNx>();
    Sb.noalias() += B.transpose().lazyProduct(PA);
    MatX Qb = s.H.topLeftCorner<kNx, kNx>().selfadjointView<Eigen::Lower>();
    Qb.noalias() += A.transpose().lazyProduct(PA);
    Qb.diagonal().array() += delta;
    const State v = n.P * s.b + n.p;
    s.llt.compute(Rb);
    if (s.llt.info() != Eigen::Success) return k;
    s.K = -s.llt.solve(Sb);
    s.d = -s.llt.solve(s.g.tail<kNv>() + B.transpose() * v);
    s.P = Qb;
    s.P.noalias() += Sb.transpose().lazyProduct(s.K);
    s.P = 0.5 * (s.P + s.P.transpose()).eval();
    s.p = s.g.head<kNx>() + A.transpose() * v + Sb.transpose() * s.d;
  }
  // Forward sweep.
  State dx = dx0;
  for (int k = 0; k < N; ++k) {
    RiccatiStage& s = st[k];
    s.dw.head<kNx>() = dx;
    s.dw.tail<kNv>() = s.K * dx + s.d;
    s.lambda = s.P * dx + s.p;
    dx = s.J * s.dw + s.b;
  }
  last.dw.head<kNx>() = dx;
  last.dw.tail<kNv>().setZero();
  last.lambda = last.P * dx + last.p;
  return -1;
}

}  // namespace quadnav
