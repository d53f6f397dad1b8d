#include "quadnav/solvers/stage_qp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace quadnav {

namespace {
constexpr double kTau = 0.995;  // fraction to the boundary
}  // namespace

void StageQpSolver::RowPattern::find(const QpStage& s) {
  for (int r = 0; r < s.m; ++r) {
    count[r] = 0;
    for (int j = 0; j < kNw; ++j)
      if (s.C(r, j) != 0.0) cols[r][count[r]++] = j;
  }
}

namespace {
// Stage 0's state is set by dx0, not by the QP's variables; every other non-free entry is 0.
bool moves(const QpStage& s, int k, int i) { return s.free[i] || (k == 0 && i < kNx); }
bool onPosition(const StageQpSolver::RowPattern& nz, int r) {
  return nz.count[r] > 0 && nz.cols[r][nz.count[r] - 1] < 3;
}
// Position row r's value at s.dw; far when Δp must move more than `radius` to reach a bound.
double positionRow(const QpStage& s, int r) { return s.C.row(r).head<3>().dot(s.dw.head<3>()); }
bool farFromBounds(const QpStage& s, int r, double radius) {
  const double v = positionRow(s, r);
  return std::min(v - s.rl[r], s.ru[r] - v) > radius * s.C.row(r).head<3>().norm();
}
}  // namespace

// q.av = (a_jᵀv)_j.
template <class Ineq>
static void sideValues(const QpStage& s, Ineq& q, const StageVector& v) {
  for (int j = 0; j < q.nb; ++j) q.av[j] = v[q.var[j]];
  for (int r = 0; r < q.mg; ++r) {
    const int i = q.row[r];
    double d = 0.0;
    for (int c = 0; c < q.nz.count[i]; ++c) d += s.C(i, q.nz.cols[i][c]) * v[q.nz.cols[i][c]];
    q.av[q.nb + r] = d;
  }
  const auto Cp = q.Cp.topRows(q.mp).array();  // (as array expressions: no gemv call for m×3)
  q.av.segment(q.nb + q.mg, q.mp) = Cp.col(0) * v[0] + Cp.col(1) * v[1] + Cp.col(2) * v[2];
}

// v += Σ_j w_j a_j.
template <class Ineq>
static void addSides(const QpStage& s, const Ineq& q, const Eigen::ArrayXd& w, StageVector& v) {
  for (int j = 0; j < q.nb; ++j) v[q.var[j]] += w[j];
  for (int r = 0; r < q.mg; ++r) {
    const int i = q.row[r];
    for (int c = 0; c < q.nz.count[i]; ++c)
      v[q.nz.cols[i][c]] += w[q.nb + r] * s.C(i, q.nz.cols[i][c]);
  }
  const auto Cp = q.Cp.topRows(q.mp).array();
  const auto wp = w.segment(q.nb + q.mg, q.mp);
  for (int a = 0; a < 3; ++a) v[a] += (Cp.col(a) * wp).sum();
}

// The entries of H that addOuter() adds to, set back to the stage's H (all before any is added
// to, so that an entry two sides share comes out as if H had been copied whole).
template <class Ineq>
static void restoreOuter(const QpStage& s, const Ineq& q, StageMatrix& H) {
  for (int j = 0; j < q.nb; ++j) H(q.var[j], q.var[j]) = s.H(q.var[j], q.var[j]);
  for (int r = 0; r < q.mg; ++r) {
    const auto& c = q.nz.cols[q.row[r]];
    const int n = q.nz.count[q.row[r]];
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) H(c[a], c[b]) = s.H(c[a], c[b]);
  }
  if (q.mp > 0) H.topLeftCorner<3, 3>() = s.H.topLeftCorner<3, 3>();
}

// The rows and columns of the entries that are not variables cleared, 1 on their diagonal.
static void clearFixed(const QpStage& s, int k, StageMatrix& H) {
  for (int i = 0; i < kNw; ++i)
    if (!moves(s, k, i)) {
      H.row(i).setZero();
      H.col(i).setZero();
      H(i, i) = 1.0;
    }
}

// H += Σ_j w_j a_j a_jᵀ.
template <class Ineq>
static void addOuter(const QpStage& s, const Ineq& q, const Eigen::ArrayXd& w, StageMatrix& H) {
  for (int j = 0; j < q.nb; ++j) H(q.var[j], q.var[j]) += w[j];
  for (int r = 0; r < q.mg; ++r) {
    const int i = q.row[r];
    const auto& c = q.nz.cols[i];
    for (int a = 0; a < q.nz.count[i]; ++a)
      for (int b = 0; b < q.nz.count[i]; ++b)
        H(c[a], c[b]) += w[q.nb + r] * s.C(i, c[a]) * s.C(i, c[b]);
  }
  const auto Cp = q.Cp.topRows(q.mp).array();
  const auto wp = w.segment(q.nb + q.mg, q.mp);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b <= a; ++b) {
      const double h = (Cp.col(a) * wp * Cp.col(b)).sum();
      H(a, b) += h;
      if (b != a) H(b, a) += h;
    }
}

// The stage's multipliers zl, zu, yl, yu from side multipliers (0 where a side is missing).
template <class Ineq>
static void scatterMultipliers(const Ineq& q, const Eigen::ArrayXd& zl, const Eigen::ArrayXd& zu,
                               QpStage& s) {
  s.zl.setZero();
  s.zu.setZero();
  s.yl.head(s.m).setZero();
  s.yu.head(s.m).setZero();
  for (int j = 0; j < q.nb; ++j) s.zl[q.var[j]] = zl[j], s.zu[q.var[j]] = zu[j];
  for (int r = 0; r < q.mg + q.mp; ++r)
    s.yl[q.row[r]] = zl[q.nb + r], s.yu[q.row[r]] = zu[q.nb + r];
}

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
  const int n = kNw + rows;
  if (static_cast<int>(in_.size()) < N + 1 || rows > rows_) {
    rows_ = std::max(rows, rows_);
    in_.resize(N + 1);
    kkt_.resize(N + 1);
    rd_.assign(N + 1, StageVector::Zero());  // (touched now: no page faults in a solve)
    hg_.assign(N + 1, StageVector::Zero());
    for (Ineq& q : in_) {
      for (Eigen::ArrayXd* v :
           {&q.lon, &q.uon, &q.el,   &q.eu,  &q.tl,  &q.zl,  &q.tu,  &q.zu,  &q.rpl, &q.rpu, &q.dtl,
            &q.dzl, &q.dtu, &q.dzu,  &q.atl, &q.azl, &q.atu, &q.azu, &q.il,  &q.iu,  &q.jl,  &q.ju,
            &q.av,  &q.w,   &q.soft, &q.sl,  &q.su,  &q.dsl, &q.dsu, &q.asl, &q.asu, &q.wl,  &q.wu})
        v->setZero(n);
      q.row.assign(rows_, 0);  // its capacity, touched
      q.row.clear();
      q.Cp.setZero(rows_, 3);
      q.nz.cols.resize(rows_);
      q.nz.count.resize(rows_);
      q.dropped.reserve(rows_);
      q.keep.assign(rows_, 0);
    }
  }
}

void StageQpSolver::start(std::vector<QpStage>& st, int N, const State& dx0, const QpOptions& o) {
  for (int k = 0; k <= N; ++k) {
    QpStage& s = st[k];
    Ineq& q = in_[k];
    q.nz.find(s);
    // The sides, and their data gathered in the order bounds, general rows, position rows.
    q.nb = 0;
    for (int i = 0; i < kNw; ++i) {
      if (!s.free[i] || !(std::isfinite(s.lo[i]) || std::isfinite(s.hi[i]))) continue;
      const int j = q.nb++;
      q.var[j] = i;
      q.lon[j] = std::isfinite(s.lo[i]), q.el[j] = q.lon[j] != 0.0 ? s.lo[i] : 0.0;
      q.uon[j] = std::isfinite(s.hi[i]), q.eu[j] = q.uon[j] != 0.0 ? s.hi[i] : 0.0;
      q.zl[j] = s.zl[i], q.zu[j] = s.zu[i];
    }
    s.dw.setZero();
    if (k == 0) s.dw.head<kNx>() = dx0;
    q.row.clear();
    q.dropped.clear();
    for (const bool position : {false, true}) {
      for (int r = 0; r < s.m; ++r) {
        if (!(std::isfinite(s.rl[r]) || std::isfinite(s.ru[r])) || onPosition(q.nz, r) != position)
          continue;
        if (position && o.screen_radius > 0.0 && !q.keep[r] && farFromBounds(s, r, o.screen_radius))
          q.dropped.push_back(r);
        else
          q.row.push_back(r);
      }
      if (!position) q.mg = static_cast<int>(q.row.size());
    }
    q.mp = static_cast<int>(q.row.size()) - q.mg;
    for (int r = 0; r < q.mg + q.mp; ++r) {
      const int i = q.row[r], j = q.nb + r;
      q.lon[j] = std::isfinite(s.rl[i]), q.el[j] = q.lon[j] != 0.0 ? s.rl[i] : 0.0;
      q.uon[j] = std::isfinite(s.ru[i]), q.eu[j] = q.uon[j] != 0.0 ? s.ru[i] : 0.0;
      q.zl[j] = s.yl[i], q.zu[j] = s.yu[i];
      if (r >= q.mg) q.Cp.row(r - q.mg) = s.C.row(i).head<3>();
    }
    const int n = q.size();
    q.n_sides = static_cast<int>(q.lon.head(n).sum() + q.uon.head(n).sum());
    // The same for every iteration of the solve: J, and the condensed Hessian's base (H with
    // the entries that are not variables cleared; condenseHessian() redoes only what it adds to).
    if (k < N) kkt_[k].J = s.J;
    kkt_[k].H = s.H;
    clearFixed(s, k, kkt_[k].H);
    if (!o.warm) s.lambda.setZero();
    sideValues(s, q, s.dw);
    const double floor = o.warm ? o.warm_floor : 1.0;
    auto lon = q.lon.head(n), uon = q.uon.head(n);
    q.tl.head(n) = lon * (q.av.head(n) - q.el.head(n)).max(floor) + (1.0 - lon);
    q.tu.head(n) = uon * (q.eu.head(n) - q.av.head(n)).max(floor) + (1.0 - uon);
    if (o.warm) {
      q.zl.head(n) = lon * q.zl.head(n).max(o.warm_product / q.tl.head(n));
      q.zu.head(n) = uon * q.zu.head(n).max(o.warm_product / q.tu.head(n));
    } else {
      q.zl.head(n) = lon;
      q.zu.head(n) = uon;
    }
    for (Eigen::ArrayXd* v :
         {&q.rpl, &q.rpu, &q.dtl, &q.dzl, &q.dtu, &q.dzu, &q.atl, &q.azl, &q.atu, &q.azu})
      v->head(n).setZero();
    q.n_soft = 0;
    if (rho_ > 0.0) {
      // Elastic: the rows' sides (not the bounds') get s = 1, their multipliers start inside
      // (0, ρ).
      q.soft.head(n).setZero();
      q.soft.segment(q.nb, n - q.nb).setOnes();
      q.sl.head(n) = q.soft.head(n) * lon;
      q.su.head(n) = q.soft.head(n) * uon;
      q.n_soft = static_cast<int>(q.sl.head(n).sum() + q.su.head(n).sum());
      const double z0 = std::min(1.0, 0.5 * rho_);
      q.zl.head(n) = lon * z0;
      q.zu.head(n) = uon * z0;
      for (Eigen::ArrayXd* v : {&q.dsl, &q.dsu, &q.asl, &q.asu}) v->head(n).setZero();
    }
  }
}

double StageQpSolver::residuals(const std::vector<QpStage>& st, int N, const State& dx0,
                                double& mu) {
  double worst = (st[0].dw.head<kNx>() - dx0).cwiseAbs().maxCoeff();
  double gap = 0.0, worst_pair = 0.0;
  int n_sides = 0;
  for (int k = 0; k <= N; ++k) {
    const QpStage& s = st[k];
    Ineq& q = in_[k];
    StageVector& rd = rd_[k];
    hg_[k].noalias() = s.H.lazyProduct(s.dw);
    hg_[k] += s.g;
    rd = hg_[k];
    rd.head<kNx>() -= s.lambda;
    if (k < N) {
      rd.noalias() += s.J.transpose().lazyProduct(st[k + 1].lambda);
      // The dynamics residual, also the right-hand side b of the next Newton system.
      State& defect = kkt_[k].b;
      defect.noalias() = s.J.lazyProduct(s.dw);
      defect += s.b - st[k + 1].dw.head<kNx>();
      worst = std::max(worst, defect.cwiseAbs().maxCoeff());
    }
    const int n = q.size();
    if (n > 0) {
      sideValues(s, q, s.dw);
      q.rpl.head(n) = q.lon.head(n) * (q.av.head(n) - q.el.head(n) - q.tl.head(n));
      q.rpu.head(n) = q.uon.head(n) * (q.eu.head(n) - q.av.head(n) - q.tu.head(n));
      if (rho_ > 0.0) {
        q.rpl.head(n) += q.sl.head(n);
        q.rpu.head(n) += q.su.head(n);
        // The elastic variables' pairs s·(ρ − z) (s = 0 where there is none).
        const auto el = q.sl.head(n) * (rho_ - q.zl.head(n)),
                   eu = q.su.head(n) * (rho_ - q.zu.head(n));
        gap += el.sum() + eu.sum();
        worst_pair = std::max({worst_pair, el.maxCoeff(), eu.maxCoeff()});
      }
      q.w.head(n) = q.zu.head(n) - q.zl.head(n);
      addSides(s, q, q.w, rd);
      worst = std::max({worst, q.rpl.head(n).abs().maxCoeff(), q.rpu.head(n).abs().maxCoeff()});
      const auto pl = q.tl.head(n) * q.zl.head(n), pu = q.tu.head(n) * q.zu.head(n);
      gap += pl.sum() + pu.sum();
      worst_pair = std::max({worst_pair, pl.maxCoeff(), pu.maxCoeff()});
    }
    n_sides += q.n_soft;
    n_sides += q.n_sides;
    for (int i = 0; i < kNw; ++i)
      if (s.free[i]) worst = std::max(worst, std::abs(rd[i]));
  }
  mu = n_sides > 0 ? gap / n_sides : 0.0;
  compl_ = worst_pair;
  return worst;
}

// The Newton system condensed onto Δw: H̃ = H + Σ (z/t) a aᵀ, once per iteration, on the entries
// the sides touch (not a copy of H: that copy was 30 % of this function); its base and J are
// set once per solve by start(), its b by residuals(). The predictor's and the corrector's
// solves share its factorisation.
void StageQpSolver::condenseHessian(const std::vector<QpStage>& st, int N) {
  for (int k = 0; k <= N; ++k) {
    const QpStage& s = st[k];
    Ineq& q = in_[k];
    RiccatiStage& r = kkt_[k];
    const int n = q.size();
    q.il.head(n) = q.tl.head(n).inverse();
    q.iu.head(n) = q.tu.head(n).inverse();
    q.jl.head(n) = q.lon.head(n) / (q.zl.head(n) + (1.0 - q.lon.head(n)));
    q.ju.head(n) = q.uon.head(n) / (q.zu.head(n) + (1.0 - q.uon.head(n)));
    if (rho_ > 0.0) {
      // A side's compliance t/z + s/(ρ − z): its weight in H̃ is the inverse (0 where missing).
      const auto lon = q.lon.head(n), uon = q.uon.head(n);
      const auto dl = q.tl.head(n) * q.jl.head(n) + q.sl.head(n) / (rho_ - q.zl.head(n));
      const auto du = q.tu.head(n) * q.ju.head(n) + q.su.head(n) / (rho_ - q.zu.head(n));
      q.wl.head(n) = lon / (dl + (1.0 - lon));
      q.wu.head(n) = uon / (du + (1.0 - uon));
      q.w.head(n) = q.wl.head(n) + q.wu.head(n);
    } else {
      q.w.head(n) = q.zl.head(n) * q.il.head(n) + q.zu.head(n) * q.iu.head(n);
    }
    restoreOuter(s, q, r.H);
    addOuter(s, q, q.w, r.H);
    clearFixed(s, k, r.H);
  }
}

// Its gradient q = H Δw + g + Σ a [(z/t) r_p + (Δt_a Δz_a − σμ)/t] (H Δw + g as residuals()
// left it; the Δt_a Δz_a term only for the corrector). An upper side's a is −a_j.
void StageQpSolver::condenseGradient(const std::vector<QpStage>& st, int N, double sigma_mu,
                                     bool corrector) {
  for (int k = 0; k <= N; ++k) {
    const QpStage& s = st[k];
    Ineq& q = in_[k];
    RiccatiStage& r = kkt_[k];
    r.g = hg_[k];
    const int n = q.size();
    const auto il = q.il.head(n), iu = q.iu.head(n);
    if (rho_ > 0.0) {
      elasticTerms(q, n, sigma_mu, corrector);
      q.w.head(n) = q.lon.head(n) * -(q.zl.head(n) + q.wl.head(n) * q.dsl.head(n)) +
                    q.uon.head(n) * (q.zu.head(n) + q.wu.head(n) * q.dsu.head(n));
    } else if (corrector)
      q.w.head(n) = q.lon.head(n) * il *
                        (q.zl.head(n) * q.rpl.head(n) - sigma_mu + q.atl.head(n) * q.azl.head(n)) -
                    q.uon.head(n) * iu *
                        (q.zu.head(n) * q.rpu.head(n) - sigma_mu + q.atu.head(n) * q.azu.head(n));
    else
      q.w.head(n) = q.lon.head(n) * il * (q.zl.head(n) * q.rpl.head(n) - sigma_mu) -
                    q.uon.head(n) * iu * (q.zu.head(n) * q.rpu.head(n) - sigma_mu);
    addSides(s, q, q.w, r.g);
    for (int i = 0; i < kNw; ++i)
      if (!moves(s, k, i)) r.g[i] = 0.0;
  }
}

// Δt = ±aᵀΔw + r_p and Δz = −(t z + corr − σμ)/t − (z/t) Δt: the affine step into
// (at, az), the corrected one (corr = Δt_a Δz_a, or 0 without the corrector) into (dt, dz).
void StageQpSolver::recover(const std::vector<QpStage>& st, int N, bool affine, double sigma_mu,
                            bool corrector) {
  for (int k = 0; k <= N; ++k) {
    Ineq& q = in_[k];
    const int n = q.size();
    if (n == 0) continue;
    sideValues(st[k], q, kkt_[k].dw);
    if (rho_ > 0.0) {
      recoverElastic(q, n, affine, sigma_mu, corrector);
      continue;
    }
    const auto lon = q.lon.head(n), uon = q.uon.head(n), av = q.av.head(n);
    const auto il = q.il.head(n), zl = q.zl.head(n), iu = q.iu.head(n), zu = q.zu.head(n);
    auto dtl = (affine ? q.atl : q.dtl).head(n), dtu = (affine ? q.atu : q.dtu).head(n);
    dtl = lon * (av + q.rpl.head(n));
    dtu = uon * (q.rpu.head(n) - av);
    if (affine) {
      q.azl.head(n) = -zl - zl * il * dtl;
      q.azu.head(n) = -zu - zu * iu * dtu;
    } else if (corrector) {
      q.dzl.head(n) = lon * il * (sigma_mu - q.atl.head(n) * q.azl.head(n)) - zl - zl * il * dtl;
      q.dzu.head(n) = uon * iu * (sigma_mu - q.atu.head(n) * q.azu.head(n)) - zu - zu * iu * dtu;
    } else {
      q.dzl.head(n) = lon * il * sigma_mu - zl - zl * il * dtl;
      q.dzu.head(n) = uon * iu * sigma_mu - zu - zu * iu * dtu;
    }
  }
}

// The largest α keeping t + αΔt ≥ 0, and the largest keeping z + αΔz ≥ 0 (either may exceed 1):
// 1 / max(−Δt/t) and 1 / max(−Δz/z), with the inverses condenseHessian() formed (1/z = 0 where a
// side is missing).
std::pair<double, double> StageQpSolver::maxSteps(int N, bool affine) const {
  double rt = 0.0, rz = 0.0;
  for (int k = 0; k <= N; ++k) {
    const Ineq& q = in_[k];
    const int n = q.size();
    if (n == 0) continue;
    const Eigen::ArrayXd &dtl = affine ? q.atl : q.dtl, &dzl = affine ? q.azl : q.dzl;
    const Eigen::ArrayXd &dtu = affine ? q.atu : q.dtu, &dzu = affine ? q.azu : q.dzu;
    rt = std::max(
        {rt, (-dtl.head(n) * q.il.head(n)).maxCoeff(), (-dtu.head(n) * q.iu.head(n)).maxCoeff()});
    rz = std::max(
        {rz, (-dzl.head(n) * q.jl.head(n)).maxCoeff(), (-dzu.head(n) * q.ju.head(n)).maxCoeff()});
    if (rho_ > 0.0) {
      // s + αΔs ≥ 0, and y = ρ − z: z + αΔz ≤ ρ (both 0 where there is no elastic variable).
      const Eigen::ArrayXd &dsl = affine ? q.asl : q.dsl, &dsu = affine ? q.asu : q.dsu;
      const auto sl = q.sl.head(n), su = q.su.head(n);
      rt = std::max({rt, (-dsl.head(n) / (sl + (sl == 0.0).cast<double>())).maxCoeff(),
                     (-dsu.head(n) / (su + (su == 0.0).cast<double>())).maxCoeff()});
      rz = std::max({rz, (q.soft.head(n) * dzl.head(n) / (rho_ - q.zl.head(n))).maxCoeff(),
                     (q.soft.head(n) * dzu.head(n) / (rho_ - q.zu.head(n))).maxCoeff()});
    }
  }
  auto step = [](double r) { return r > 0.0 ? 1.0 / r : std::numeric_limits<double>::infinity(); };
  return {step(rt), step(rz)};
}

bool StageQpSolver::iterate(std::vector<QpStage>& st, int N, const State& dx0, const QpOptions& o,
                            QpResult& out) {
  // Starting point: Δw = 0 but for stage 0's state; slacks and multipliers inside their
  // orthant (at 1 cold; the stages' multipliers, raised to a floor, warm).
  start(st, N, dx0, o);
  double delta = 0.0;
  const int done = out.iterations;
  // Mehrotra's corrector has no convergence guarantee; QpOptions::stall_iterations and
  // stall_growth say when the rest of a solve goes on without it (σ as before, no second-order
  // term).
  double lowest = std::numeric_limits<double>::infinity();
  int since_lowest = 0;
  bool corrector = true;
  for (int iter = 0;; ++iter) {
    double mu = 0.0;
    out.residual = std::max(residuals(st, N, dx0, mu), compl_);
    out.iterations = done + iter;
    if (out.residual < lowest) {
      lowest = out.residual;
      since_lowest = 0;
    } else if ((++since_lowest == o.stall_iterations ||
                (o.stall_growth > 0.0 && out.residual > o.stall_growth * lowest)) &&
               corrector) {
      corrector = false;
      ++out.corrector_dropped;
    }
    // Non-finite data, or iterates running off (an infeasible QP drives them to infinity).
    if (!std::isfinite(out.residual) || !std::isfinite(mu) || out.residual > 1e20) {
      out.status = QpStatus::kFailure;
      break;
    }
    if (out.residual <= o.tol) {
      out.status = QpStatus::kSolved;
      break;
    }
    if (out.iterations >= o.max_iterations) {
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
        return false;
      }
    }
    out.last_regularised = delta > 0.0;
    recover(st, N, true, 0.0);
    // Mehrotra's centring σ = (μ_aff/μ)³, and the corrector on the same factorisation.
    const auto [aff_t, aff_z] = maxSteps(N, true);
    const double a_aff = std::min({1.0, aff_t, aff_z});
    double gap = 0.0;
    int n = 0;
    for (int k = 0; k <= N; ++k) {
      const Ineq& q = in_[k];
      const int m = q.size();
      gap += ((q.tl.head(m) + a_aff * q.atl.head(m)) * (q.zl.head(m) + a_aff * q.azl.head(m)) +
              (q.tu.head(m) + a_aff * q.atu.head(m)) * (q.zu.head(m) + a_aff * q.azu.head(m)))
                 .sum();
      if (rho_ > 0.0)
        gap +=
            ((q.sl.head(m) + a_aff * q.asl.head(m)) *
                 (rho_ - q.zl.head(m) - a_aff * q.azl.head(m)) +
             (q.su.head(m) + a_aff * q.asu.head(m)) * (rho_ - q.zu.head(m) - a_aff * q.azu.head(m)))
                .sum();
      n += q.n_sides + q.n_soft;
    }
    // The centring target never drops below a tenth of the tolerance: complementarity far
    // below it buys nothing and makes z/t, hence the condensed system, ill-conditioned.
    const double sigma = mu > 0.0 ? std::min(1.0, std::pow(gap / n / mu, 3.0)) : 0.0;
    const double sigma_mu = std::max(sigma * mu, 0.1 * o.tol);
    condenseGradient(st, N, sigma_mu, corrector);
    riccatiResolve(kkt_, N, State::Zero());
    recover(st, N, false, sigma_mu, corrector);
    // With `split_step`, the primal (Δw, t) and dual (λ, z) steps of their own lengths to the
    // boundary: with one length for both, two rows of an obstacle at neighbouring stages could
    // pass their multiplier back and forth in RTI's QPs, each step cut by the other's side,
    // until the iteration cap (3 of 400 flights on random courses; docs/ocp.md).
    const auto [step_t, step_z] = maxSteps(N, false);
    const double joint = std::min(step_t, step_z);
    const double alpha = std::min(1.0, kTau * (o.split_step ? step_t : joint));
    const double alpha_d = std::min(1.0, kTau * (o.split_step ? step_z : joint));
    for (int k = 0; k <= N; ++k) {
      QpStage& s = st[k];
      Ineq& q = in_[k];
      for (int i = 0; i < kNw; ++i)
        if (moves(s, k, i)) s.dw[i] += alpha * kkt_[k].dw[i];
      s.lambda += alpha_d * (kkt_[k].lambda - s.lambda);
      const int m = q.size();
      q.tl.head(m) += alpha * q.dtl.head(m);
      q.zl.head(m) += alpha_d * q.dzl.head(m);
      q.tu.head(m) += alpha * q.dtu.head(m);
      q.zu.head(m) += alpha_d * q.dzu.head(m);
      if (rho_ > 0.0) {
        q.sl.head(m) += alpha * q.dsl.head(m);
        q.su.head(m) += alpha * q.dsu.head(m);
      }
    }
  }
  return true;
}

bool StageQpSolver::violatesDropped(const std::vector<QpStage>& st, int N, double tol) {
  bool any = false;
  for (int k = 0; k <= N; ++k) {
    Ineq& q = in_[k];
    for (int r : q.dropped) {
      const double v = positionRow(st[k], r);
      if (v < st[k].rl[r] - tol || v > st[k].ru[r] + tol) q.keep[r] = 1, any = true;
    }
  }
  return any;
}

QpResult StageQpSolver::solve(std::vector<QpStage>& st, int N, const State& dx0,
                              const QpOptions& o) {
  QpResult out;
  reserve(N, static_cast<int>(st[0].C.rows()));
  if (o.elastic_weight > 0.0 && o.warm)
    throw std::invalid_argument("StageQpSolver: the elastic mode solves cold QPs only");
  rho_ = o.elastic_weight;
  for (int k = 0; k <= N; ++k) std::fill(in_[k].keep.begin(), in_[k].keep.end(), 0);
  for (;;) {
    if (!iterate(st, N, dx0, o, out)) return out;
    out.screened = 0;
    for (int k = 0; k <= N; ++k) out.screened += static_cast<int>(in_[k].dropped.size());
    if (out.status != QpStatus::kSolved || !violatesDropped(st, N, o.tol)) break;
    ++out.resolves;
  }
  for (int k = 0; k <= N; ++k) {
    scatterMultipliers(in_[k], in_[k].zl, in_[k].zu, st[k]);
    if (rho_ > 0.0) {
      const int n = in_[k].size();
      out.elastic_violation += in_[k].sl.head(n).sum() + in_[k].su.head(n).sum();
    }
  }
  return out;
}

// The factors depend on the condensed Hessian alone: no residuals, gradient or step.
bool StageQpSolver::factoriseAtSolution(const std::vector<QpStage>& st, int N) {
  condenseHessian(st, N);
  return riccatiFactorise(kkt_, N, 0.0) < 0;
}

void StageQpSolver::sensitivity(std::vector<QpStage>& st, int N, const State& dx0) {
  for (int k = 0; k <= N; ++k) {
    kkt_[k].g.setZero();
    kkt_[k].b.setZero();
  }
  riccatiResolve(kkt_, N, dx0);
  for (int k = 0; k <= N; ++k) {
    QpStage& s = st[k];
    Ineq& q = in_[k];
    const StageVector& d = kkt_[k].dw;
    for (int i = 0; i < kNw; ++i)
      if (moves(s, k, i)) s.dw[i] += d[i];
    s.lambda += kkt_[k].lambda;
    const int n = q.size();
    sideValues(s, q, d);
    q.dzl.head(n) = (q.zl.head(n) - q.zl.head(n) / q.tl.head(n) * q.av.head(n)).max(0.0);
    q.dzu.head(n) = (q.zu.head(n) + q.zu.head(n) / q.tu.head(n) * q.av.head(n)).max(0.0);
    scatterMultipliers(q, q.dzl, q.dzu, s);
  }
}

}  // namespace quadnav
