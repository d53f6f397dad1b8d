#include "riccati_iterate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "quadnav/solvers/log_sum.hpp"

namespace quadnav::riccati {

namespace {
constexpr double kKappaSigma = 1e10;
// Variables that are not the solver's (x_0's are pinned by Δx_0 = dx0; stage N's controls,
// fixed ones) do not move: their rows of the KKT stage are the identity's (the Hessian's only
// with kWithHessian), with zero gradient.
template <bool kWithHessian>
void pinNonFree(const Stage& s, int k, RiccatiStage& q) {
  for (int i = 0; i < kNw; ++i)
    if (!s.free[i] && !(k == 0 && i < kNx)) {
      if (kWithHessian) {
        q.H.row(i).setZero();
        q.H.col(i).setZero();
        q.H(i, i) = 1.0;
      }
      q.g[i] = 0.0;
    }
}
double safeguard(double z, double dist, double mu) {
  return std::max(std::min(z, kKappaSigma * mu / dist), mu / (kKappaSigma * dist));
}

// Whether n contiguous values are all finite: x·0 is 0 for a finite x and NaN otherwise, and
// Eigen sums in packets. (Eigen's allFinite() tests one element at a time, and on the row-major
// Jacobian of the rows visits it column by column: with it, the checks of a stage's 17×17
// Hessian, 12×17 Jacobian and rows were most of evaluate()'s own time.)
bool allFinite(const double* v, Eigen::Index n) {
  return (Eigen::Map<const Eigen::ArrayXd>(v, n) * 0.0).sum() == 0.0;
}

// The slacks of the one-sided rows that their values c satisfy by more than the slack says,
// moved to c: farther from the bound, so that |c − s| and the barrier term both fall. (Without
// it, the second-order terms of thousands of inactive obstacle rows — each ~1e-3 — summed in
// θ's ℓ1 norm and made the line search refuse steps that a single row would not.)
void resetSlacks(const Stage& s, const Eigen::VectorXd& c, Eigen::VectorXd& slack) {
  for (int i = 0; i < s.m; ++i) {
    if (s.row_lo[i] && !s.row_hi[i] && c[i] > slack[i]) slack[i] = c[i];
    if (s.row_hi[i] && !s.row_lo[i] && c[i] < slack[i]) slack[i] = c[i];
  }
}
}  // namespace

void Iterate::reserve(int N, int rows) {
  if (rows != rows_) st_.clear();
  rows_ = rows;
  if (static_cast<int>(st_.size()) < N + 1) {
    const std::size_t old = st_.size();
    st_.resize(N + 1);
    for (std::size_t k = old; k < st_.size(); ++k) {
      Stage& s = st_[k];
      for (Eigen::VectorXd* v : {&s.c, &s.rl, &s.ru, &s.s, &s.y, &s.vl, &s.vu, &s.ds, &s.dy, &s.dvl,
                                 &s.dvu, &s.s_t, &s.c_t, &s.soc_r})
        v->setZero(rows);
      s.row_lo.assign(rows, 0);
      s.row_hi.assign(rows, 0);
      s.C.setZero(rows, kNw);
      for (std::vector<int>* v : {&s.kept, &s.left}) v->reserve(rows);
      s.left_distance.reserve(rows);
    }
  }
  // result()'s violation check, touched here for the largest horizon: a step that first needs
  // fresh heap pages pays 10-15 µs for each (measured: 32-52 of them in RTI's first step).
  const std::size_t n = static_cast<std::size_t>(kNw) * N + kNx;
  const std::size_t m = static_cast<std::size_t>(kNx + rows) * (N + 1);  // ≥ the NLP's rows
  for (std::vector<double>* v : {&violation_.zl, &violation_.zu})
    if (v->size() < n) v->resize(n);
  for (std::vector<double>* v : {&violation_.gl, &violation_.gu, &violation_.g})
    if (v->size() < m) v->resize(m);
  N_ = N;
}

bool Iterate::evaluate(const StageOcp& ocp, HessianApproximation hessian) {
  const int N = N_;
  const bool exact = hessian == HessianApproximation::kExact;
  // By groups of kLanes stages: the exact dynamics derivatives of a group in one SIMD pass.
  eachGroup([&](int k0, int k1) {
    for (int k = k0; k < k1; ++k) {
      Stage& s = st_[k];
      ocp.costDerivatives(k, s.w, s.grad, s.hdiag);
      s.Hl.setZero();
      s.Hl.diagonal() = s.hdiag;
    }
    if (exact && k0 < N) {
      const int n = std::min(k1, N) - k0;
      const StageVector* w[kLanes];
      const State* lambda[kLanes];
      State* F[kLanes];
      DynamicsJacobian* J[kLanes];
      StageMatrix* H[kLanes];
      for (int l = 0; l < n; ++l) {
        Stage& s = st_[k0 + l];
        w[l] = &s.w, lambda[l] = &st_[k0 + l + 1].lambda, F[l] = &s.F, J[l] = &s.J, H[l] = &s.Hl;
      }
      ocp.dynamicsDerivatives(n, w, lambda, F, J, H);
    }
    for (int k = k0; k < k1; ++k) {
      Stage& s = st_[k];
      bool finite = true;
      if (k < N) {
        if (!exact) s.F = ocp.dynamicsJacobian(s.w, s.J);
        finite = allFinite(s.F.data(), kNx) && allFinite(s.J.data(), s.J.size());
      }
      if (s.m > 0) {
        const int n = static_cast<int>(s.kept.size());
        if (exact) {
          Eigen::Matrix3d Hp;
          ocp.rowJacobian(k, s.w, s.c.data(), s.C, s.kept.data(), n, s.y.data(), &Hp);
          s.Hl.topLeftCorner<3, 3>() += Hp;
        } else {
          ocp.rowJacobian(k, s.w, s.c.data(), s.C, s.kept.data(), n);
        }
        finite = finite && allFinite(s.c.data(), s.m) && allFinite(s.C.data(), s.m * kNw);
        if (reset_ && finite) resetSlacks(s, s.c, s.s);
      }
      s.finite = finite && allFinite(s.grad.data(), kNw) && allFinite(s.Hl.data(), s.Hl.size());
    }
  });
  bool finite = true;
  for (int k = 0; k <= N; ++k) finite = finite && st_[k].finite;
  return finite;
}

Errors Iterate::errors(double mu) const {
  const int N = N_;
  eachStage([&](int k) {
    const Stage& s = st_[k];
    // (Locals, stored at the end: a reference into the stage would be re-read at every step.)
    Errors e;
    double mult_sum = 0.0, bound_sum = 0.0;
    int mult_n = 0, bound_n = 0;
    auto pair = [&](double z, double d) {
      e.compl0 = std::max(e.compl0, z * d);
      e.complMu = std::max(e.complMu, std::abs(z * d - mu));
      bound_sum += z;
      ++bound_n;
    };
    StageVector r = s.grad - s.zl + s.zu;
    r.head<kNx>() -= s.lambda;
    if (k < N) {
      r.noalias() += s.J.transpose().lazyProduct(st_[k + 1].lambda);
      e.primal = (s.F - st_[k + 1].w.head<kNx>()).cwiseAbs().maxCoeff();
    }
    if (s.m > 0) r.noalias() += s.C.topRows(s.m).transpose() * s.y.head(s.m);
    for (int i = 0; i < kNw; ++i) {
      if (s.free[i]) e.dual = std::max(e.dual, std::abs(r[i]));
      if (s.has_lo[i]) pair(s.zl[i], s.w[i] - s.lo[i]);
      if (s.has_hi[i]) pair(s.zu[i], s.hi[i] - s.w[i]);
    }
    for (int i = 0; i < s.m; ++i) {
      e.primal = std::max(e.primal, std::abs(s.c[i] - s.s[i]));
      e.dual = std::max(e.dual, std::abs(-s.y[i] - s.vl[i] + s.vu[i]));
      if (s.row_lo[i]) pair(s.vl[i], s.s[i] - s.rl[i]);
      if (s.row_hi[i]) pair(s.vu[i], s.ru[i] - s.s[i]);
      mult_sum += std::abs(s.y[i]);
      ++mult_n;
    }
    mult_sum += s.lambda.lpNorm<1>();
    mult_n += kNx;
    s.part.errors = e;
    s.part.sum[0] = mult_sum;
    s.part.sum[1] = bound_sum;
    s.part.count[0] = mult_n;
    s.part.count[1] = bound_n;
  });
  Errors e;
  double mult_sum = 0.0, bound_sum = 0.0;
  int mult_n = 0, bound_n = 0;
  for (int k = 0; k <= N; ++k) {
    const Stage::Part& p = st_[k].part;
    e.primal = std::max(e.primal, p.errors.primal);
    e.dual = std::max(e.dual, p.errors.dual);
    e.compl0 = std::max(e.compl0, p.errors.compl0);
    e.complMu = std::max(e.complMu, p.errors.complMu);
    mult_sum += p.sum[0];
    bound_sum += p.sum[1];
    mult_n += p.count[0];
    bound_n += p.count[1];
  }
  // IPOPT's scaling of the overall error (s_max = 100).
  constexpr double s_max = 100.0;
  const double sd = std::max(s_max, (mult_sum + bound_sum) / std::max(1, mult_n + bound_n)) / s_max;
  const double sc = std::max(s_max, bound_sum / std::max(1, bound_n)) / s_max;
  e.scaled0 = std::max({e.dual / sd, e.primal, e.compl0 / sc});
  e.scaledMu = std::max({e.dual / sd, e.primal, e.complMu / sc});
  return e;
}

bool Iterate::leastSquaresMultipliers(std::vector<RiccatiStage>& kkt, double max_abs) {
  // IPOPT's system [I Jᵀ; J 0] with the rows as equalities c(w) − s = 0 of the slacks' metric
  // I too: min ‖∇_w L‖² + ‖∇_s L‖² over λ and y. With Δs = C Δw eliminated it is the stages' QP
  // with H = I + CᵀC and g = ∇f − z_l + z_u + Cᵀ(v_u − v_l), and y = C Δw + v_u − v_l.
  const int N = N_;
  eachStage([&](int k) {
    const Stage& s = st_[k];
    RiccatiStage& q = kkt[k];
    q.H.setIdentity();
    q.g = s.grad - s.zl + s.zu;
    for (int i = 0; i < s.m; ++i) {  // (row by row: fixed-size products, no temporaries)
      q.H.noalias() += s.C.row(i).transpose() * s.C.row(i);
      q.g.noalias() += (s.vu[i] - s.vl[i]) * s.C.row(i).transpose();
    }
    pinNonFree<true>(s, k, q);
    if (k < N) {
      q.J = s.J;
      q.b.setZero();
    }
  });
  riccatiSolve(kkt, N, State::Zero(), 0.0, pool_);  // (R̄ = I + … + BᵀPB: positive definite)
  auto rowMultiplier = [&](const Stage& s, int k, int i) {
    return s.C.row(i).dot(kkt[k].dw) + s.vu[i] - s.vl[i];
  };
  eachStage([&](int k) {
    const Stage& s = st_[k];
    double a = k >= 1 ? kkt[k].lambda.cwiseAbs().maxCoeff() : 0.0;
    for (int i = 0; i < s.m; ++i) a = std::max(a, std::abs(rowMultiplier(s, k, i)));
    s.part.sum[0] = kkt[k].dw.allFinite() && kkt[k].lambda.allFinite()
                        ? a
                        : std::numeric_limits<double>::infinity();
  });
  double largest = 0.0;
  for (int k = 0; k <= N; ++k) largest = std::max(largest, st_[k].part.sum[0]);
  if (!(largest <= max_abs)) return false;
  eachStage([&](int k) {
    Stage& s = st_[k];
    if (k >= 1) s.lambda = kkt[k].lambda;
    for (int i = 0; i < s.m; ++i) s.y[i] = rowMultiplier(s, k, i);
  });
  return true;
}

template <bool kWithHessian>
void Iterate::condenseImpl(double mu, std::vector<RiccatiStage>& kkt) const {
  const int N = N_;
  eachStage([&](int k) {
    const Stage& s = st_[k];
    RiccatiStage& q = kkt[k];
    if (kWithHessian) q.H = s.Hl;
    q.g = s.grad;
    for (int i = 0; i < kNw; ++i) {
      if (s.has_lo[i]) {
        const double d = s.w[i] - s.lo[i];
        if (kWithHessian) q.H(i, i) += s.zl[i] / d;
        q.g[i] -= mu / d;
      }
      if (s.has_hi[i]) {
        const double d = s.hi[i] - s.w[i];
        if (kWithHessian) q.H(i, i) += s.zu[i] / d;
        q.g[i] += mu / d;
      }
    }
    Eigen::Matrix3d Hp = Eigen::Matrix3d::Zero();
    for (int i = 0; i < s.m; ++i) {
      double sigma = 0.0, rhs = 0.0;
      if (s.row_lo[i]) {
        const double d = s.s[i] - s.rl[i];
        sigma += s.vl[i] / d;
        rhs -= mu / d;
      }
      if (s.row_hi[i]) {
        const double d = s.ru[i] - s.s[i];
        sigma += s.vu[i] / d;
        rhs += mu / d;
      }
      rhs += sigma * (soc_ ? s.soc_r[i] : s.c[i] - s.s[i]);
      if (sigma == 0.0 && rhs == 0.0) continue;
      if (i >= s.pos_rows) {  // a position row: its Jacobian is zero past w[0..2]
        const Eigen::Vector3d Ci = s.C.row(i).head<3>().transpose();
        if (kWithHessian) Hp.noalias() += sigma * Ci * Ci.transpose();
        q.g.head<3>() += rhs * Ci;
        continue;
      }
      const auto Ci = s.C.row(i);
      if (kWithHessian) q.H.noalias() += sigma * Ci.transpose() * Ci;
      q.g.noalias() += rhs * Ci.transpose();
    }
    if (kWithHessian) q.H.topLeftCorner<3, 3>() += Hp;
    pinNonFree<kWithHessian>(s, k, q);
    if (kWithHessian && k < N) {
      q.J = s.J;
      q.b = s.F - st_[k + 1].w.head<kNx>();
    }
  });
}

void Iterate::condense(double mu, std::vector<RiccatiStage>& kkt) const {
  condenseImpl<true>(mu, kkt);
}

void Iterate::condenseGradient(double mu, std::vector<RiccatiStage>& kkt) const {
  condenseImpl<false>(mu, kkt);
}

void Iterate::recoverStep(double mu, const std::vector<RiccatiStage>& kkt) {
  eachStage([&](int k) {
    Stage& s = st_[k];
    const StageVector& dw = kkt[k].dw;
    s.dlambda = kkt[k].lambda - s.lambda;
    for (int i = 0; i < kNw; ++i) {
      s.dzl[i] = s.has_lo[i]
                     ? mu / (s.w[i] - s.lo[i]) - s.zl[i] - s.zl[i] / (s.w[i] - s.lo[i]) * dw[i]
                     : 0.0;
      s.dzu[i] = s.has_hi[i]
                     ? mu / (s.hi[i] - s.w[i]) - s.zu[i] + s.zu[i] / (s.hi[i] - s.w[i]) * dw[i]
                     : 0.0;
    }
    for (int i = 0; i < s.m; ++i) {
      // (c − s) first: near the solution it is a few ulps of c, and σ = v/(s − bound) is huge.
      const double ds = (soc_ ? s.soc_r[i] : s.c[i] - s.s[i]) + s.C.row(i).dot(dw);
      s.ds[i] = ds;
      double ynew = 0.0;
      s.dvl[i] = s.dvu[i] = 0.0;
      if (s.row_lo[i]) {
        const double d = s.s[i] - s.rl[i];
        s.dvl[i] = mu / d - s.vl[i] - s.vl[i] / d * ds;
        ynew -= s.vl[i] + s.dvl[i];
      }
      if (s.row_hi[i]) {
        const double d = s.ru[i] - s.s[i];
        s.dvu[i] = mu / d - s.vu[i] + s.vu[i] / d * ds;
        ynew += s.vu[i] + s.dvu[i];
      }
      // ∇_s L = 0 of the linearisation: y⁺ = v_u⁺ − v_l⁺.
      s.dy[i] = ynew - s.y[i];
    }
  });
}

double Iterate::maxPrimalStep(double tau, const std::vector<RiccatiStage>& kkt) const {
  eachStage([&](int k) {
    const Stage& s = st_[k];
    double a = 1.0;
    auto limit = [&](double dist, double step) {
      if (step < 0.0) a = std::min(a, -tau * dist / step);
    };
    const StageVector& dw = kkt[k].dw;
    for (int i = 0; i < kNw; ++i) {
      if (s.has_lo[i]) limit(s.w[i] - s.lo[i], dw[i]);
      if (s.has_hi[i]) limit(s.hi[i] - s.w[i], -dw[i]);
    }
    for (int i = 0; i < s.m; ++i) {
      if (s.row_lo[i]) limit(s.s[i] - s.rl[i], s.ds[i]);
      if (s.row_hi[i]) limit(s.ru[i] - s.s[i], -s.ds[i]);
    }
    s.part.sum[0] = a;
  });
  double a = 1.0;
  for (int k = 0; k <= N_; ++k) a = std::min(a, st_[k].part.sum[0]);
  return a;
}

double Iterate::meanComplementarity(double alpha_pr, double alpha_du,
                                    const std::vector<RiccatiStage>& kkt) const {
  eachStage([&](int k) {
    const Stage& s = st_[k];
    const StageVector& dw = kkt[k].dw;
    double sum = 0.0;
    int n = 0;
    auto add = [&](double dist, double z) {
      sum += dist * z;
      ++n;
    };
    for (int i = 0; i < kNw; ++i) {
      if (s.has_lo[i]) add(s.w[i] - s.lo[i] + alpha_pr * dw[i], s.zl[i] + alpha_du * s.dzl[i]);
      if (s.has_hi[i]) add(s.hi[i] - s.w[i] - alpha_pr * dw[i], s.zu[i] + alpha_du * s.dzu[i]);
    }
    for (int i = 0; i < s.m; ++i) {
      if (s.row_lo[i]) add(s.s[i] - s.rl[i] + alpha_pr * s.ds[i], s.vl[i] + alpha_du * s.dvl[i]);
      if (s.row_hi[i]) add(s.ru[i] - s.s[i] - alpha_pr * s.ds[i], s.vu[i] + alpha_du * s.dvu[i]);
    }
    s.part.sum[0] = sum;
    s.part.count[0] = n;
  });
  double sum = 0.0;
  int n = 0;
  for (int k = 0; k <= N_; ++k) {
    sum += st_[k].part.sum[0];
    n += st_[k].part.count[0];
  }
  return n > 0 ? sum / n : 0.0;
}

double Iterate::maxDualStep(double tau) const {
  eachStage([&](int k) {
    const Stage& s = st_[k];
    double a = 1.0;
    auto limit = [&](double z, double dz) {
      if (dz < 0.0) a = std::min(a, -tau * z / dz);
    };
    for (int i = 0; i < kNw; ++i) {
      if (s.has_lo[i]) limit(s.zl[i], s.dzl[i]);
      if (s.has_hi[i]) limit(s.zu[i], s.dzu[i]);
    }
    for (int i = 0; i < s.m; ++i) {
      if (s.row_lo[i]) limit(s.vl[i], s.dvl[i]);
      if (s.row_hi[i]) limit(s.vu[i], s.dvu[i]);
    }
    s.part.sum[0] = a;
  });
  double a = 1.0;
  for (int k = 0; k <= N_; ++k) a = std::min(a, st_[k].part.sum[0]);
  return a;
}

namespace {
// −μ Σ log of the distances of w and s to their bounds, by one log() per stage (LogSum: one
// call per bound was 4 % of a solve).
double barrierTerm(const Stage& s, const StageVector& w, const Eigen::VectorXd& sl, double mu) {
  LogSum sum;
  for (int i = 0; i < kNw; ++i) {
    if (s.has_lo[i]) sum.add(w[i] - s.lo[i]);
    if (s.has_hi[i]) sum.add(s.hi[i] - w[i]);
  }
  for (int i = 0; i < s.m; ++i) {
    if (s.row_lo[i]) sum.add(sl[i] - s.rl[i]);
    if (s.row_hi[i]) sum.add(s.ru[i] - sl[i]);
  }
  return -mu * sum.value();
}
}  // namespace

bool Iterate::trial(const StageOcp& ocp, double alpha, double mu,
                    const std::vector<RiccatiStage>& kkt, double& theta, double& phi) {
  const int N = N_;
  eachStage([&](int k) {
    Stage& s = st_[k];
    s.w_t = s.w + alpha * kkt[k].dw;
    for (int i = 0; i < kNw; ++i)
      if (s.fixed[i]) s.w_t[i] = s.w[i];
    s.s_t.head(s.m) = s.s.head(s.m) + alpha * s.ds.head(s.m);
  });
  // Each stage's terms, then their sums in stage order (the same for any thread count); the
  // dynamics by groups of stages (as evaluate() has them), then each stage's defect.
  eachGroup([&](int k0, int k1) {
    if (k0 < N) trialDynamics(ocp, k0, std::min(k1, N));
    for (int k = k0; k < k1; ++k) {
      Stage& s = st_[k];
      if (s.m > 0) {
        ocp.rowValues(k, s.w_t, s.c_t.data(), s.kept.data(), static_cast<int>(s.kept.size()));
        if (reset_ && allFinite(s.c_t.data(), s.m)) resetSlacks(s, s.c_t, s.s_t);
        s.part.sum[2] = (s.c_t.head(s.m) - s.s_t.head(s.m)).lpNorm<1>();
      }
      s.part.sum[0] = ocp.cost(k, s.w_t) + barrierTerm(s, s.w_t, s.s_t, mu);
      if (k < N) {
        s.defect_t -= st_[k + 1].w_t.head<kNx>();
        s.part.sum[1] = s.defect_t.lpNorm<1>();
      }
    }
  });
  sumMeasures(theta, phi);
  return std::isfinite(theta) && std::isfinite(phi);
}

void Iterate::trialDynamics(const StageOcp& ocp, int k0, int k1) {
  const StageVector* w[kLanes];
  State* F[kLanes];
  for (int k = k0; k < k1; ++k) w[k - k0] = &st_[k].w_t, F[k - k0] = &st_[k].defect_t;
  ocp.dynamics(k1 - k0, w, F);
}

void Iterate::correct(double alpha, bool first, std::vector<RiccatiStage>& kkt) {
  const int N = N_;
  eachStage([&](int k) {
    Stage& s = st_[k];
    if (k < N) {
      s.soc_b = (first ? State(s.F - st_[k + 1].w.head<kNx>()) : s.soc_b) * alpha + s.defect_t;
      kkt[k].b = s.soc_b;
    }
    for (int i = 0; i < s.m; ++i)
      s.soc_r[i] = alpha * (first ? s.c[i] - s.s[i] : s.soc_r[i]) + (s.c_t[i] - s.s_t[i]);
  });
  soc_ = true;
}

void Iterate::sumMeasures(double& theta, double& phi) const {
  theta = 0.0;
  phi = 0.0;
  for (int k = 0; k <= N_; ++k) {
    const Stage& s = st_[k];
    phi += s.part.sum[0];
    if (k < N_) theta += s.part.sum[1];
    if (s.m > 0) theta += s.part.sum[2];
  }
}

void Iterate::measures(double mu, double& theta, double& phi) const {
  const int N = N_;
  eachStage([&](int k) {
    const Stage& s = st_[k];
    s.part.sum[0] = barrierTerm(s, s.w, s.s, mu);
    if (k < N) s.part.sum[1] = (s.F - st_[k + 1].w.head<kNx>()).lpNorm<1>();
    if (s.m > 0) s.part.sum[2] = (s.c.head(s.m) - s.s.head(s.m)).lpNorm<1>();
  });
  sumMeasures(theta, phi);
}

double Iterate::objective(const StageOcp& ocp) const {
  eachStage([&](int k) { st_[k].part.sum[0] = ocp.cost(k, st_[k].w); });
  double f = 0.0;
  for (int k = 0; k <= N_; ++k) f += st_[k].part.sum[0];
  return f;
}

double Iterate::barrierSlope(double mu, const std::vector<RiccatiStage>& kkt) const {
  eachStage([&](int k) {
    const Stage& s = st_[k];
    const StageVector& dw = kkt[k].dw;
    double d = 0.0;
    for (int i = 0; i < kNw; ++i) {
      if (!s.free[i]) continue;
      d += s.grad[i] * dw[i];
      if (s.has_lo[i]) d -= mu * dw[i] / (s.w[i] - s.lo[i]);
      if (s.has_hi[i]) d += mu * dw[i] / (s.hi[i] - s.w[i]);
    }
    for (int i = 0; i < s.m; ++i) {
      if (s.row_lo[i]) d -= mu * s.ds[i] / (s.s[i] - s.rl[i]);
      if (s.row_hi[i]) d += mu * s.ds[i] / (s.ru[i] - s.s[i]);
    }
    s.part.sum[0] = d;
  });
  double d = 0.0;
  for (int k = 0; k <= N_; ++k) d += st_[k].part.sum[0];
  return d;
}

void Iterate::accept(double alpha, double alpha_z, double mu,
                     const std::vector<RiccatiStage>& kkt) {
  eachStage([&](int k) {
    Stage& s = st_[k];
    for (int i = 0; i < kNw; ++i)
      if (s.free[i]) s.w[i] += alpha * kkt[k].dw[i];
    s.lambda += alpha * s.dlambda;
    for (int i = 0; i < s.m; ++i) {
      s.s[i] += alpha * s.ds[i];
      s.y[i] += alpha * s.dy[i];
      if (s.row_lo[i]) s.vl[i] = safeguard(s.vl[i] + alpha_z * s.dvl[i], s.s[i] - s.rl[i], mu);
      if (s.row_hi[i]) s.vu[i] = safeguard(s.vu[i] + alpha_z * s.dvu[i], s.ru[i] - s.s[i], mu);
    }
    for (int i = 0; i < kNw; ++i) {
      if (s.has_lo[i]) s.zl[i] = safeguard(s.zl[i] + alpha_z * s.dzl[i], s.w[i] - s.lo[i], mu);
      if (s.has_hi[i]) s.zu[i] = safeguard(s.zu[i] + alpha_z * s.dzu[i], s.hi[i] - s.w[i], mu);
    }
  });
}

double Iterate::relativeStepSize(const std::vector<RiccatiStage>& kkt) const {
  eachStage([&](int k) {
    const Stage& s = st_[k];
    double r = 0.0;
    for (int i = 0; i < kNw; ++i)
      if (s.free[i]) r = std::max(r, std::abs(kkt[k].dw[i]) / (1.0 + std::abs(s.w[i])));
    s.part.sum[0] = r;
  });
  double r = 0.0;
  for (int k = 0; k <= N_; ++k) r = std::max(r, st_[k].part.sum[0]);
  return r;
}

}  // namespace quadnav::riccati
