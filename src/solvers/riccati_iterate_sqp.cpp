#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "riccati_iterate.hpp"

// The SQP's view of the Riccati interior point's iterate (sqp_solver.cpp): its QP, its step,
// and the (θ, f) of its filter.
namespace quadnav::riccati {

void Iterate::clipSlacks() {
  for (int k = 0; k <= N_; ++k) {
    Stage& s = st_[k];
    for (int i = 0; i < s.m; ++i) {
      s.s[i] = s.c[i];
      if (s.row_lo[i]) s.s[i] = std::max(s.s[i], s.rl[i]);
      if (s.row_hi[i]) s.s[i] = std::min(s.s[i], s.ru[i]);
    }
  }
}

void Iterate::buildQp(std::vector<QpStage>& qp, bool project, double position_damping) const {
  constexpr double inf = std::numeric_limits<double>::infinity();
  constexpr double kEigenFloor = 1e-8;
  for (int k = 0; k <= N_; ++k) {
    const Stage& s = st_[k];
    QpStage& q = qp[k];
    q.H = s.Hl.selfadjointView<Eigen::Lower>();
    if (project) {
      // Eigenvalues below the floor are raised to it (acados' "project" regularisation).
      Eigen::SelfAdjointEigenSolver<StageMatrix> eig(q.H);
      if (eig.eigenvalues().minCoeff() < kEigenFloor)
        q.H = eig.eigenvectors() * eig.eigenvalues().cwiseMax(kEigenFloor).asDiagonal() *
              eig.eigenvectors().transpose();
    }
    q.H.topLeftCorner<3, 3>().diagonal().array() += position_damping;
    q.g = s.grad;
    if (k < N_) {
      q.J = s.J;
      q.b = s.F - st_[k + 1].w.head<kNx>();
    }
    for (int i = 0; i < kNw; ++i) {
      q.free[i] = s.free[i];
      q.lo[i] = s.has_lo[i] ? s.lo[i] - s.w[i] : -inf;
      q.hi[i] = s.has_hi[i] ? s.hi[i] - s.w[i] : inf;
    }
    q.m = s.m;
    if (q.C.rows() != s.C.rows()) {  // sized once, for the most rows a stage has
      q.C.setZero(s.C.rows(), kNw);
      for (Eigen::VectorXd* v : {&q.rl, &q.ru, &q.yl, &q.yu}) v->setZero(s.C.rows());
    }
    q.C.topRows(s.m) = s.C.topRows(s.m);
    for (int i = 0; i < s.m; ++i) {
      q.rl[i] = s.row_lo[i] ? s.rl[i] - s.c[i] : -inf;
      q.ru[i] = s.row_hi[i] ? s.ru[i] - s.c[i] : inf;
    }
    q.lambda = s.lambda;
    q.zl = s.zl;
    q.zu = s.zu;
    q.yl.head(s.m) = s.vl.head(s.m);
    q.yu.head(s.m) = s.vu.head(s.m);
  }
}

void Iterate::applyQpStep(double alpha, const std::vector<QpStage>& qp) {
  for (int k = 0; k <= N_; ++k) {
    Stage& s = st_[k];
    const QpStage& q = qp[k];
    for (int i = 0; i < kNw; ++i) {
      if (!s.free[i] && !(k == 0 && i < kNx)) continue;
      s.w[i] += alpha * q.dw[i];
      if (s.has_lo[i]) s.w[i] = std::max(s.w[i], s.lo[i]);
      if (s.has_hi[i]) s.w[i] = std::min(s.w[i], s.hi[i]);
    }
    s.lambda += alpha * (q.lambda - s.lambda);
    s.zl += alpha * (q.zl - s.zl);
    s.zu += alpha * (q.zu - s.zu);
    for (int i = 0; i < s.m; ++i) {
      s.vl[i] += alpha * (q.yl[i] - s.vl[i]);
      s.vu[i] += alpha * (q.yu[i] - s.vu[i]);
      s.y[i] = s.vu[i] - s.vl[i];
    }
  }
}

namespace {
double rowViolation(const Stage& s, const Eigen::VectorXd& c) {
  double v = 0.0;
  for (int i = 0; i < s.m; ++i) {
    if (s.row_lo[i]) v += std::max(0.0, s.rl[i] - c[i]);
    if (s.row_hi[i]) v += std::max(0.0, c[i] - s.ru[i]);
  }
  return v;
}
}  // namespace

bool Iterate::merit(const StageOcp& ocp, double alpha, const std::vector<QpStage>& qp,
                    double& theta, double& f) {
  theta = 0.0;
  f = 0.0;
  if (alpha == 0.0) {
    for (int k = 0; k <= N_; ++k) {
      const Stage& s = st_[k];
      f += ocp.cost(k, s.w);
      if (k < N_) theta += (s.F - st_[k + 1].w.head<kNx>()).lpNorm<1>();
      theta += rowViolation(s, s.c);
    }
    return std::isfinite(theta) && std::isfinite(f);
  }
  for (int k = 0; k <= N_; ++k) {
    Stage& s = st_[k];
    s.w_t = s.w;
    for (int i = 0; i < kNw; ++i) {
      if (!s.free[i] && !(k == 0 && i < kNx)) continue;
      s.w_t[i] += alpha * qp[k].dw[i];
      if (s.has_lo[i]) s.w_t[i] = std::max(s.w_t[i], s.lo[i]);
      if (s.has_hi[i]) s.w_t[i] = std::min(s.w_t[i], s.hi[i]);
    }
  }
  for (int k0 = 0; k0 < N_; k0 += kLanes) trialDynamics(ocp, k0, std::min(k0 + kLanes, N_));
  for (int k = 0; k <= N_; ++k) {
    Stage& s = st_[k];
    f += ocp.cost(k, s.w_t);
    if (k < N_) {
      s.defect_t -= st_[k + 1].w_t.head<kNx>();
      theta += s.defect_t.lpNorm<1>();
    }
    if (s.m > 0) {
      ocp.rowValues(k, s.w_t, s.c_t.data(), s.kept.data(), static_cast<int>(s.kept.size()));
      theta += rowViolation(s, s.c_t);
    }
  }
  return std::isfinite(theta) && std::isfinite(f);
}

double Iterate::costSlope(const std::vector<QpStage>& qp) const {
  double d = 0.0;
  for (int k = 0; k <= N_; ++k)
    for (int i = 0; i < kNw; ++i)
      if (st_[k].free[i]) d += st_[k].grad[i] * qp[k].dw[i];
  return d;
}

}  // namespace quadnav::riccati
