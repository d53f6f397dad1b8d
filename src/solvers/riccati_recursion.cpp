#include "quadnav/solvers/riccati_recursion.hpp"

#include <algorithm>
#include <cmath>

namespace quadnav {

namespace {
using MatV = Eigen::Matrix<double, kNv, kNv>;
using MatX = Eigen::Matrix<double, kNx, kNx>;
using MatXV = Eigen::Matrix<double, kNx, kNv>;
using VecV = Eigen::Matrix<double, kNv, 1>;

// R̄ = L Lᵀ, written out for the 5×5 block (Eigen's LLT runs its loops at run-time sizes) with
// the reciprocals of L's diagonal kept, so that every solve with L multiplies instead of
// dividing; false when a pivot is not positive (the test Eigen's LLT applies).
bool cholesky(const MatV& R, MatV& L, VecV& inv) {
  for (int j = 0; j < kNv; ++j) {
    double x = R(j, j);
    for (int c = 0; c < j; ++c) x -= L(j, c) * L(j, c);
    if (x <= 0.0) return false;
    L(j, j) = std::sqrt(x);
    inv[j] = 1.0 / L(j, j);
    for (int i = j + 1; i < kNv; ++i) {
      double y = R(i, j);
      for (int c = 0; c < j; ++c) y -= L(i, c) * L(j, c);
      L(i, j) = y * inv[j];
    }
  }
  return true;
}

// X ← X L⁻ᵀ and X ← X L⁻¹ with the factor of s, by columns (a column of a 12-row X is one SIMD
// expression; with one row, X is a vector's transpose).
template <int R>
void timesLinvT(const RiccatiStage& s, Eigen::Matrix<double, R, kNv>& X) {
  for (int i = 0; i < kNv; ++i) {
    for (int j = 0; j < i; ++j) X.col(i) -= s.L(i, j) * X.col(j);
    X.col(i) *= s.L_inv[i];
  }
}
template <int R>
void timesLinv(const RiccatiStage& s, Eigen::Matrix<double, R, kNv>& X) {
  for (int i = kNv - 1; i >= 0; --i) {
    for (int j = i + 1; j < kNv; ++j) X.col(i) -= s.L(j, i) * X.col(j);
    X.col(i) *= s.L_inv[i];
  }
}

// R̄⁻¹ r with R̄ = L Lᵀ: rᵀ L⁻ᵀ L⁻¹.
VecV cholSolve(const RiccatiStage& s, const VecV& r) {
  Eigen::Matrix<double, 1, kNv> x = r.transpose();
  timesLinvT(s, x);
  timesLinv(s, x);
  return x.transpose();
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
  s.dw.tail<kNv>() = s.Kt.transpose().lazyProduct(dx) + s.d;
  return s.J.lazyProduct(s.dw) + s.b;
}

void forwardSweep(std::vector<RiccatiStage>& st, int N, const State& dx0) {
  State dx = dx0;
  for (int k = 0; k <= N; ++k) dx = forwardStage(st, N, k, dx);
}

// Products of these small fixed-size blocks are written with lazyProduct(): Eigen would send
// 12×12 products through its cache-blocked GEMM kernel, several times slower at these sizes, and
// matrix–vector products through its general GEMV kernel (measured: 3–6 % of an RTI flight).
// Each product has n_x = 12 rows in column-major storage (Aᵀ as a copy, S̄ and K transposed), so
// that Eigen runs it on whole SIMD packets; products with 5 rows, or with the rows of a transposed
// view, ran on scalars (docs/benchmarks.md).
// The backward step at stage k, V_k(Δx) = ½ Δxᵀ P_k Δx + p_kᵀ Δx from V_{k+1} (k = N: the
// terminal cost); false when R̄_k is not positive definite.
bool backwardStage(std::vector<RiccatiStage>& st, int N, int k, double delta) {
  RiccatiStage& s = st[k];
  if (k == N) {
    s.P = s.H.topLeftCorner<kNx, kNx>().selfadjointView<Eigen::Lower>();
    s.P.diagonal().array() += delta;
    s.p = s.g.head<kNx>();
    return true;
  }
  const RiccatiStage& n = st[k + 1];
  const auto B = s.J.rightCols<kNv>();
  const MatX At = s.J.leftCols<kNx>().transpose();
  const Eigen::Matrix<double, kNx, kNw> PJ = n.P.lazyProduct(s.J);
  const auto PA = PJ.leftCols<kNx>();
  const auto PB = PJ.rightCols<kNv>();
  // R̄ = R + BᵀPB + δI (its lower triangle, by dot products), S̄ᵀ = Sᵀ + AᵀPB, Q̄ = Q + AᵀPA + δI.
  MatV Rb;
  for (int j = 0; j < kNv; ++j)
    for (int i = j; i < kNv; ++i)
      Rb(i, j) = Rb(j, i) = s.H(kNx + i, kNx + j) + B.col(i).dot(PB.col(j));
  Rb.diagonal().array() += delta;
  MatXV St = s.H.bottomLeftCorner<kNv, kNx>().transpose();
  St.noalias() += At.lazyProduct(PB);
  MatX Qb = s.H.topLeftCorner<kNx, kNx>().selfadjointView<Eigen::Lower>();
  Qb.noalias() += At.lazyProduct(PA);
  Qb.diagonal().array() += delta;
  const State v = n.P.lazyProduct(s.b) + n.p;
  if (!cholesky(Rb, s.L, s.L_inv)) return false;
  // With R̄ = L Lᵀ and Y = L⁻¹ S̄: K = −L⁻ᵀ Y and P = Q̄ − Yᵀ Y, on Yᵀ and Kᵀ.
  MatXV Yt = St;
  timesLinvT(s, Yt);
  s.Kt = Yt;
  timesLinv(s, s.Kt);
  s.Kt = -s.Kt;
  s.d = -cholSolve(s, s.g.tail<kNv>() + B.transpose().lazyProduct(v));
  // P mirrored from its lower triangle: exactly symmetric.
  s.P.noalias() = Qb - Yt.lazyProduct(Yt.transpose());
  for (int j = 1; j < kNx; ++j)
    for (int i = 0; i < j; ++i) s.P(i, j) = s.P(j, i);
  s.p = s.g.head<kNx>() + At.lazyProduct(v) + St.lazyProduct(s.d);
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

int riccatiFactorise(std::vector<RiccatiStage>& st, int N, double delta, StagePool* pool) {
  int bad = -1;
  alongStages(pool, N + 1, true, [&](int begin, int end) {
    for (int k = end - 1; k >= begin && bad < 0; --k)
      if (!backwardStage(st, N, k, delta)) bad = k;
  });
  return bad;
}

int riccatiSolve(std::vector<RiccatiStage>& st, int N, const State& dx0, double delta,
                 StagePool* pool) {
  const int bad = riccatiFactorise(st, N, delta, pool);
  if (bad >= 0) return bad;
  State dx = dx0;
  alongStages(pool, N + 1, false, [&](int begin, int end) {
    for (int k = begin; k < end; ++k) dx = forwardStage(st, N, k, dx);
  });
  return -1;
}

void riccatiSensitivity(const std::vector<RiccatiStage>& st, int N, int first, int n,
                        const State& dx, std::vector<RiccatiStep>& out) {
  State d = dx;
  for (int j = 0; j < n; ++j) {
    const RiccatiStage& s = st[first + j];
    RiccatiStep& o = out[j];
    o.dw.head<kNx>() = d;
    o.lambda = s.P.lazyProduct(d);
    if (first + j == N) {
      o.dw.tail<kNv>().setZero();
      return;
    }
    o.dw.tail<kNv>() = s.Kt.transpose().lazyProduct(d);
    d = s.J.lazyProduct(o.dw);
  }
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
    const VecV rv = s.g.tail<kNv>() + B.transpose().lazyProduct(v);
    s.d = -cholSolve(s, rv);
    s.p = s.g.head<kNx>() + A.transpose().lazyProduct(v) + s.Kt.lazyProduct(rv);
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
    r.Kt = s.Kt;
    r.L = s.L;
    r.L_inv = s.L_inv;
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
