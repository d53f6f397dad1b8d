#include "quadnav/solvers/stage_qp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace quadnav {

namespace {
constexpr double kTau = 0.995;  // fraction to the boundary
// Inequality i of a stage: lower bounds, upper bounds, lower rows, upper rows, as a_iᵀΔw ≥ e_i.
enum Kind { kLowerBound, kUpperBound, kLowerRow, kUpperRow };
Kind kind(int i, int m) {
  if (i < kNw) return kLowerBound;
  if (i < 2 * kNw) return kUpperBound;
  return i < 2 * kNw + m ? kLowerRow : kUpperRow;
}
}  // namespace

void StageQpSolver::RowPattern::find(const QpStage& s) {
  for (int r = 0; r < s.m; ++r) {
    count[r] = 0;
    for (int j = 0; j < kNw; ++j)
      if (s.C(r, j) != 0.0) cols[r][count[r]++] = j;
  }
}

namespace {
using RowPattern = StageQpSolver::RowPattern;
// Stage 0's state is set by dx0, not by the QP's variables; every other non-free entry is 0.
bool moves(const QpStage& s, int k, int i) { return s.free[i] || (k == 0 && i < kNx); }
bool active(const QpStage& s, int i) {
  const int m = s.m;
  switch (kind(i, m)) {
    case kLowerBound:
      return s.free[i] && std::isfinite(s.lo[i]);
    case kUpperBound:
      return s.free[i - kNw] && std::isfinite(s.hi[i - kNw]);
    case kLowerRow:
      return std::isfinite(s.rl[i - 2 * kNw]);
    default:
      return std::isfinite(s.ru[i - 2 * kNw - m]);
  }
}
// Row r of C over its non-zero columns only (box and obstacle rows touch the position, the
// thrust row the inputs and the slack).
double rowDot(const QpStage& s, const RowPattern& nz, int r, const StageVector& v) {
  double d = 0.0;
  for (int j = 0; j < nz.count[r]; ++j) d += s.C(r, nz.cols[r][j]) * v[nz.cols[r][j]];
  return d;
}
double aDot(const QpStage& s, const RowPattern& nz, int i, const StageVector& v) {
  switch (kind(i, s.m)) {
    case kLowerBound:
      return v[i];
    case kUpperBound:
      return -v[i - kNw];
    case kLowerRow:
      return rowDot(s, nz, i - 2 * kNw, v);
    default:
      return -rowDot(s, nz, i - 2 * kNw - s.m, v);
  }
}
double rhs(const QpStage& s, int i) {
  switch (kind(i, s.m)) {
    case kLowerBound:
      return s.lo[i];
    case kUpperBound:
      return -s.hi[i - kNw];
    case kLowerRow:
      return s.rl[i - 2 * kNw];
    default:
      return -s.ru[i - 2 * kNw - s.m];
  }
}
// The stage's multiplier of inequality i (zl, zu, yl or yu).
double& multiplier(QpStage& s, int i) {
  switch (kind(i, s.m)) {
    case kLowerBound:
      return s.zl[i];
    case kUpperBound:
      return s.zu[i - kNw];
    case kLowerRow:
      return s.yl[i - 2 * kNw];
    default:
      return s.yu[i - 2 * kNw - s.m];
  }
}
// v += c·a_i
void addA(const QpStage& s, const RowPattern& nz, int i, double c, StageVector& v) {
  const Kind kd = kind(i, s.m);
  if (kd == kLowerBound) {
    v[i] += c;
  } else if (kd == kUpperBound) {
    v[i - kNw] -= c;
  } else {
    const int r = kd == kLowerRow ? i - 2 * kNw : i - 2 * kNw - s.m;
    const double cc = kd == kLowerRow ? c : -c;
    for (int j = 0; j < nz.count[r]; ++j) v[nz.cols[r][j]] += cc * s.C(r, nz.cols[r][j]);
  }
}
// H += σ a_i a_iᵀ
void addOuter(const QpStage& s, const RowPattern& nz, int i, double sigma, StageMatrix& H) {
  const Kind kd = kind(i, s.m);
  if (kd == kLowerBound) {
    H(i, i) += sigma;
  } else if (kd == kUpperBound) {
    H(i - kNw, i - kNw) += sigma;
  } else {
    const int r = kd == kLowerRow ? i - 2 * kNw : i - 2 * kNw - s.m;
    const auto& c = nz.cols[r];
    for (int a = 0; a < nz.count[r]; ++a)
      for (int b = 0; b < nz.count[r]; ++b) H(c[a], c[b]) += sigma * s.C(r, c[a]) * s.C(r, c[b]);
  }
}
}  // namespace

std::string toString(QpStatus s) {
  switch (s) {
    case QpStatus::kSolved:
      return "solved";
    case QpStatus::kIterationCap:
      return "iteration_cap";
    default:
      return "failure";
  }
}

void StageQpSolver::reserve(int N, int rows) {
  const int n = 2 * kNw + 2 * rows;
  if (static_cast<int>(in_.size()) < N + 1 || rows > rows_) {
    rows_ = std::max(rows, rows_);
    in_.resize(N + 1);
    kkt_.resize(N + 1);
    rd_.resize(N + 1);
    hg_.resize(N + 1);
    for (Ineq& q : in_) {
      for (Eigen::VectorXd* v : {&q.t, &q.z, &q.dt, &q.dz, &q.dt_aff, &q.dz_aff, &q.e, &q.rp})
        v->setZero(n);
      q.act.reserve(n);
      q.nz.cols.resize(rows_);
      q.nz.count.resize(rows_);
    }
  }
}

void StageQpSolver::start(std::vector<QpStage>& st, int N, const State& dx0, const QpOptions& o) {
  for (int k = 0; k <= N; ++k) {
    QpStage& s = st[k];
    Ineq& q = in_[k];
    q.nz.find(s);
    q.act.clear();
    for (int i = 0; i < count(s); ++i)
      if (active(s, i)) q.act.push_back(i);
    s.dw.setZero();
    if (k == 0) s.dw.head<kNx>() = dx0;
    if (!o.warm) s.lambda.setZero();
    for (const int i : q.act) {
      q.e[i] = rhs(s, i);
      const double r = aDot(s, q.nz, i, s.dw) - q.e[i];
      q.t[i] = o.warm ? std::max(r, o.warm_floor) : std::max(r, 1.0);
      q.z[i] = o.warm ? std::max(multiplier(s, i), o.warm_floor) : 1.0;
    }
  }
}

double StageQpSolver::residuals(const std::vector<QpStage>& st, int N, const State& dx0,
                                double& mu) {
  double worst = (st[0].dw.head<kNx>() - dx0).cwiseAbs().maxCoeff();
  double gap = 0.0, worst_pair = 0.0;
  int n_active = 0;
  for (int k = 0; k <= N; ++k) {
    const QpStage& s = st[k];
    Ineq& q = in_[k];
    StageVector& rd = rd_[k];
    hg_[k].noalias() = s.H * s.dw;
    hg_[k] += s.g;
    rd = hg_[k];
    rd.head<kNx>() -= s.lambda;
    if (k < N) {
      rd.noalias() += s.J.transpose() * st[k + 1].lambda;
      worst = std::max(worst, (s.J * s.dw + s.b - st[k + 1].dw.head<kNx>()).cwiseAbs().maxCoeff());
    }
    for (const int i : q.act) {
      addA(s, q.nz, i, -q.z[i], rd);
      q.rp[i] = aDot(s, q.nz, i, s.dw) - q.e[i] - q.t[i];
      worst = std::max(worst, std::abs(q.rp[i]));
      gap += q.t[i] * q.z[i];
      worst_pair = std::max(worst_pair, q.t[i] * q.z[i]);
    }
    n_active += static_cast<int>(q.act.size());
    for (int i = 0; i < kNw; ++i)
      if (s.free[i]) worst = std::max(worst, std::abs(rd[i]));
  }
  mu = n_active > 0 ? gap / n_active : 0.0;
  compl_ = worst_pair;
  return worst;
}

// The Newton system condensed onto Δw: H̃ = H + Σ (z/t) a aᵀ (with J and b), once per
// iteration; the predictor's and the corrector's solves share its factorisation.
void StageQpSolver::condenseHessian(const std::vector<QpStage>& st, int N) {
  for (int k = 0; k <= N; ++k) {
    const QpStage& s = st[k];
    const Ineq& q = in_[k];
    RiccatiStage& r = kkt_[k];
    r.H = s.H;
    for (const int i : q.act) addOuter(s, q.nz, i, q.z[i] / q.t[i], r.H);
    for (int i = 0; i < kNw; ++i)
      if (!moves(s, k, i)) {
        r.H.row(i).setZero();
        r.H.col(i).setZero();
        r.H(i, i) = 1.0;
      }
    if (k < N) {
      r.J = s.J;
      r.b.noalias() = s.J * s.dw;
      r.b += s.b - st[k + 1].dw.head<kNx>();
    }
  }
}

// Its gradient q = H Δw + g + Σ a [(z/t) r_p + (Δt_a Δz_a − σμ)/t] (H Δw + g as residuals()
// left it; the Δt_a Δz_a term only for the corrector).
void StageQpSolver::condenseGradient(const std::vector<QpStage>& st, int N, double sigma_mu,
                                     bool corrector) {
  for (int k = 0; k <= N; ++k) {
    const QpStage& s = st[k];
    const Ineq& q = in_[k];
    RiccatiStage& r = kkt_[k];
    r.g = hg_[k];
    for (const int i : q.act) {
      double c = q.z[i] / q.t[i] * q.rp[i] - sigma_mu / q.t[i];
      if (corrector) c += q.dt_aff[i] * q.dz_aff[i] / q.t[i];
      addA(s, q.nz, i, c, r.g);
    }
    for (int i = 0; i < kNw; ++i)
      if (!moves(s, k, i)) r.g[i] = 0.0;
  }
}

// Δt = aᵀΔw + r_p and Δz = −(t z + corr − σμ)/t − (z/t) Δt: the affine step into
// (dt_aff, dz_aff), the corrected one (corr = Δt_a Δz_a) into (dt, dz).
void StageQpSolver::recover(const std::vector<QpStage>& st, int N, bool affine, double sigma_mu) {
  for (int k = 0; k <= N; ++k) {
    const QpStage& s = st[k];
    Ineq& q = in_[k];
    for (const int i : q.act) {
      const double dt = aDot(s, q.nz, i, kkt_[k].dw) + q.rp[i];
      if (affine) {
        q.dt_aff[i] = dt;
        q.dz_aff[i] = q.z[i] * (-1.0 - dt / q.t[i]);
      } else {
        q.dt[i] = dt;
        q.dz[i] = -(q.t[i] * q.z[i] + q.dt_aff[i] * q.dz_aff[i] - sigma_mu) / q.t[i] -
                  q.z[i] / q.t[i] * dt;
      }
    }
  }
}

// The largest α keeping t + αΔt ≥ 0 and z + αΔz ≥ 0 (may exceed 1).
double StageQpSolver::maxStep(int N, bool affine) const {
  double a = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= N; ++k) {
    const Ineq& q = in_[k];
    for (const int i : q.act) {
      const double dt = affine ? q.dt_aff[i] : q.dt[i];
      const double dz = affine ? q.dz_aff[i] : q.dz[i];
      if (dt < 0.0) a = std::min(a, -q.t[i] / dt);
      if (dz < 0.0) a = std::min(a, -q.z[i] / dz);
    }
  }
  return a;
}

QpResult StageQpSolver::solve(std::vector<QpStage>& st, int N, const State& dx0,
                              const QpOptions& o) {
  QpResult out;
  reserve(N, static_cast<int>(st[0].C.rows()));
  // Starting point: Δw = 0 but for stage 0's state; slacks and multipliers inside their
  // orthant (at 1 cold; the stages' multipliers, raised to a floor, warm).
  start(st, N, dx0, o);
  double delta = 0.0;
  for (int iter = 0;; ++iter) {
    double mu = 0.0;
    out.residual = std::max(residuals(st, N, dx0, mu), compl_);
    out.iterations = iter;
    // Non-finite data, or iterates running off (an infeasible QP drives them to infinity).
    if (!std::isfinite(out.residual) || !std::isfinite(mu) || out.residual > 1e20) {
      out.status = QpStatus::kFailure;
      break;
    }
    if (out.residual <= o.tol) {
      out.status = QpStatus::kSolved;
      break;
    }
    if (iter >= o.max_iterations) {
      out.status = QpStatus::kIterationCap;
      break;
    }
    // Predictor (affine scaling): factorise, with a regularisation when a stage's reduced
    // Hessian is not positive definite (the QP is then not strictly convex there).
    condenseHessian(st, N);
    condenseGradient(st, N, 0.0, false);
    delta = delta < 1e-9 ? 0.0 : delta / 10.0;
    while (riccatiSolve(kkt_, N, State::Zero(), delta) >= 0) {
      delta = delta == 0.0 ? 1e-8 : delta * 10.0;
      ++out.regularisations;
      if (delta > 1e4) {
        out.status = QpStatus::kFailure;
        return out;
      }
    }
    out.last_regularised = delta > 0.0;
    recover(st, N, true, 0.0);
    // Mehrotra's centring σ = (μ_aff/μ)³, and the corrector on the same factorisation.
    const double a_aff = std::min(1.0, maxStep(N, true));
    double gap = 0.0;
    int n = 0;
    for (int k = 0; k <= N; ++k) {
      const Ineq& q = in_[k];
      for (const int i : q.act)
        gap += (q.t[i] + a_aff * q.dt_aff[i]) * (q.z[i] + a_aff * q.dz_aff[i]);
      n += static_cast<int>(q.act.size());
    }
    // The centring target never drops below a tenth of the tolerance: complementarity far
    // below it buys nothing and makes z/t, hence the condensed system, ill-conditioned.
    const double sigma = mu > 0.0 ? std::min(1.0, std::pow(gap / n / mu, 3.0)) : 0.0;
    const double sigma_mu = std::max(sigma * mu, 0.1 * o.tol);
    condenseGradient(st, N, sigma_mu, true);
    riccatiResolve(kkt_, N, State::Zero());
    recover(st, N, false, sigma_mu);
    const double alpha = std::min(1.0, kTau * maxStep(N, false));
    for (int k = 0; k <= N; ++k) {
      QpStage& s = st[k];
      Ineq& q = in_[k];
      for (int i = 0; i < kNw; ++i)
        if (moves(s, k, i)) s.dw[i] += alpha * kkt_[k].dw[i];
      s.lambda += alpha * (kkt_[k].lambda - s.lambda);
      for (const int i : q.act) {
        q.t[i] += alpha * q.dt[i];
        q.z[i] += alpha * q.dz[i];
      }
    }
  }
  // Multipliers out, by kind.
  for (int k = 0; k <= N; ++k) {
    QpStage& s = st[k];
    const Ineq& q = in_[k];
    s.zl.setZero();
    s.zu.setZero();
    s.yl.head(s.m).setZero();
    s.yu.head(s.m).setZero();
    for (const int i : q.act) multiplier(s, i) = q.z[i];
  }
  return out;
}

bool StageQpSolver::factoriseAtSolution(const std::vector<QpStage>& st, int N) {
  double mu = 0.0;
  residuals(st, N, st[0].dw.head<kNx>(), mu);
  condenseHessian(st, N);
  condenseGradient(st, N, 0.0, false);
  return riccatiSolve(kkt_, N, State::Zero(), 0.0) < 0;
}

void StageQpSolver::sensitivity(std::vector<QpStage>& st, int N, const State& dx0) {
  for (int k = 0; k <= N; ++k) {
    kkt_[k].g.setZero();
    kkt_[k].b.setZero();
  }
  riccatiResolve(kkt_, N, dx0);
  for (int k = 0; k <= N; ++k) {
    QpStage& s = st[k];
    const Ineq& q = in_[k];
    const StageVector& d = kkt_[k].dw;
    for (int i = 0; i < kNw; ++i)
      if (moves(s, k, i)) s.dw[i] += d[i];
    s.lambda += kkt_[k].lambda;
    for (const int i : q.act) {
      const double dz = -q.z[i] / q.t[i] * aDot(s, q.nz, i, d);
      double& m = multiplier(s, i);
      m = std::max(0.0, m + dz);
    }
  }
}

}  // namespace quadnav
