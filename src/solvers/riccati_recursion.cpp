#include "quadnav/solvers/riccati_recursion.hpp"

#include <algorithm>

namespace quadnav {

namespace {
using MatV = Eigen::Matrix<double, kNv, kNv>;

// X ← L⁻¹ X and X ← L⁻ᵀ X for the Cholesky factor L of R̄_k, written out: Eigen's solve() sends
// a matrix right-hand side through its blocked TRSM kernel, slow at these sizes.
template <int C>
void forwardSubstitute(const MatV& L, Eigen::Matrix<double, kNv, C>& X) {
  for (int i = 0; i < kNv; ++i) {
    for (int j = 0; j < i; ++j) X.row(i) -= L(i, j) * X.row(j);
    X.row(i) /= L(i, i);
  }
}
template <int C>
void backSubstituteTransposed(const MatV& L, Eigen::Matrix<double, kNv, C>& X) {
  for (int i = kNv - 1; i >= 0; --i) {
    for (int j = i + 1; j < kNv; ++j) X.row(i) -= L(j, i) * X.row(j);
    X.row(i) /= L(i, i);
  }
}
// R̄⁻¹ r with R̄ = L Lᵀ.
Eigen::Matrix<double, kNv, 1> cholSolve(const MatV& L, Eigen::Matrix<double, kNv, 1> r) {
  forwardSubstitute(L, r);
  backSubstituteTransposed(L, r);
  return r;
}

// Δv_k = K_k Δx_k + d_k, Δx_{k+1} = A_k Δx_k + B_k Δv_k + b_k, λ_k = P_k Δx_k + p_k at stage k
// from dx = Δx_k; returns Δx_{k+1} (stage N: its own Δx).
State forwardStage(std::vector<RiccatiStage>& st, int N, int k, const State& dx) {
  RiccatiStage& s = st[k];
  s.dw.head<kNx>() = dx;
  s.lambda = s.P.lazyProduct(dx) + s.p;
  if (k == N) {
    s.dw.tail<kNv>().setZero();
    return dx;
  }
  s.dw.tail<kNv>() = s.K.lazyProduct(dx) + s.d;
  return s.J.lazyProduct(s.dw) + s.b;
}

void forwardSweep(std::vector<RiccatiStage>& st, int N, const State& dx0) {
  State dx = dx0;
  for (int k = 0; k <= N; ++k) dx = forwardStage(st, N, k, dx);
}

// Products of these small fixed-size blocks are written with lazyProduct(): Eigen would send
// 12×12 products through its cache-blocked GEMM kernel, several times slower at these sizes, and
// matrix–vector products through its general GEMV kernel (measured: 3–6 % of an RTI flight).
// The backward step at stage k, V_k(Δx) = ½ Δxᵀ P_k Δx + p_kᵀ Δx from V_{k+1} (k = N: the
// terminal cost); false when R̄_k is not positive definite.
bool backwardStage(std::vector<RiccatiStage>& st, int N, int k, double delta) {
  using MatX = Eigen::Matrix<double, kNx, kNx>;
  using MatVX = Eigen::Matrix<double, kNv, kNx>;
  RiccatiStage& s = st[k];
  if (k == N) {
    s.P = s.H.topLeftCorner<kNx, kNx>().selfadjointView<Eigen::Lower>();
    s.P.diagonal().array() += delta;
    s.p = s.g.head<kNx>();
    return true;
  }
  const RiccatiStage& n = st[k + 1];
  const auto A = s.J.leftCols<kNx>();
  const auto B = s.J.rightCols<kNv>();
  const Eigen::Matrix<double, kNx, kNw> PJ = n.P.lazyProduct(s.J);
  const auto PA = PJ.leftCols<kNx>();
  const auto PB = PJ.rightCols<kNv>();
  MatV Rb = s.H.bottomRightCorner<kNv, kNv>().selfadjointView<Eigen::Lower>();
  Rb.noalias() += B.transpose().lazyProduct(PB);
  Rb.diagonal().array() += delta;
  MatVX Sb = s.H.bottomLeftCorner<kNv, kNx>();
  Sb.noalias() += B.transpose().lazyProduct(PA);
  // Q̄ and P are symmetric: their lower triangles are formed, P's mirrored at the end.
  MatX Qb = s.H.topLeftCorner<kNx, kNx>();
  Qb.triangularView<Eigen::Lower>() += A.transpose().lazyProduct(PA);
  Qb.diagonal().array() += delta;
  const State v = n.P.lazyProduct(s.b) + n.p;
  s.llt.compute(Rb);
  if (s.llt.info() != Eigen::Success) return false;
  // With R̄ = L Lᵀ and Y = L⁻¹ S̄: K = −L⁻ᵀ Y and P = Q̄ − Yᵀ Y.
  const MatV L = s.llt.matrixL();
  MatVX Y = Sb;
  forwardSubstitute(L, Y);
  s.K = Y;
  backSubstituteTransposed(L, s.K);
  s.K = -s.K;
  s.d = -cholSolve(L, s.g.tail<kNv>() + B.transpose().lazyProduct(v));
  s.P.triangularView<Eigen::Lower>() = Qb - Y.transpose().lazyProduct(Y);
  for (int j = 1; j < kNx; ++j)
    for (int i = 0; i < j; ++i) s.P(i, j) = s.P(j, i);
  s.p = s.g.head<kNx>() + A.transpose().lazyProduct(v) + Sb.transpose().lazyProduct(s.d);
  return true;
}

// f(begin, end) over the stages [0, n): on the pool's threads in turn, or at once without one.
template <class F>
void alongStages(StagePool* pool, int n, bool backward, F&& f) {
  if (pool)
    pool->relay(n, backward, f);
  else
    f(0, n);
}
}  // namespace

int riccatiSolve(std::vector<RiccatiStage>& st, int N, const State& dx0, double delta,
                 StagePool* pool) {
  int bad = -1;
  alongStages(pool, N + 1, true, [&](int begin, int end) {
    for (int k = end - 1; k >= begin && bad < 0; --k)
      if (!backwardStage(st, N, k, delta)) bad = k;
  });
  if (bad >= 0) return bad;
  State dx = dx0;
  alongStages(pool, N + 1, false, [&](int begin, int end) {
    for (int k = begin; k < end; ++k) dx = forwardStage(st, N, k, dx);
  });
  return -1;
}

void riccatiResolve(std::vector<RiccatiStage>& st, int N, const State& dx0) {
  // p_k = q_k + A_kᵀ v + K_kᵀ (r_k + B_kᵀ v), since S̄_k = −R̄_k K_k.
  RiccatiStage& last = st[N];
  last.p = last.g.head<kNx>();
  for (int k = N - 1; k >= 0; --k) {
    RiccatiStage& s = st[k];
    const RiccatiStage& n = st[k + 1];
    const auto A = s.J.leftCols<kNx>();
    const auto B = s.J.rightCols<kNv>();
    const State v = n.P.lazyProduct(s.b) + n.p;
    const Eigen::Matrix<double, kNv, 1> rv = s.g.tail<kNv>() + B.transpose().lazyProduct(v);
    s.d = -cholSolve(s.llt.matrixL(), rv);
    s.p = s.g.head<kNx>() + A.transpose().lazyProduct(v) + s.K.transpose().lazyProduct(rv);
  }
  forwardSweep(st, N, dx0);
}

double riccatiRefine(std::vector<RiccatiStage>& st, std::vector<RiccatiStage>& scratch, int N,
                     const State& dx0, double delta) {
  // Residual of  (H_k + δI) Δw_k + g_k + [A_kᵀ λ_{k+1}; B_kᵀ λ_{k+1}] − [λ_k; 0] = 0,
  // Δx_{k+1} − A_k Δx_k − B_k Δv_k − b_k = 0,  Δx_0 − dx0 = 0.
  double worst = 0.0;
  for (int k = 0; k <= N; ++k) {
    const RiccatiStage& s = st[k];
    RiccatiStage& r = scratch[k];
    const StageMatrix Hs = s.H.selfadjointView<Eigen::Lower>();
    r.g = Hs * s.dw + delta * s.dw + s.g;
    r.g.head<kNx>() -= s.lambda;
    if (k < N) {
      r.g.noalias() += s.J.transpose() * st[k + 1].lambda;
      r.b = s.J * s.dw + s.b - st[k + 1].dw.head<kNx>();
      r.J = s.J;
      worst = std::max(worst, r.b.cwiseAbs().maxCoeff());
    } else {
      r.g.tail<kNv>().setZero();
    }
    worst = std::max(worst, r.g.cwiseAbs().maxCoeff());
    r.P = s.P;
    r.K = s.K;
    r.llt = s.llt;
  }
  // The correction solves the same system for the residual: by linearity dw + s(r) is exact.
  riccatiResolve(scratch, N, dx0 - st[0].dw.head<kNx>());
  for (int k = 0; k <= N; ++k) {
    st[k].dw += scratch[k].dw;
    st[k].lambda += scratch[k].lambda;
  }
  return worst;
}

}  // namespace quadnav
