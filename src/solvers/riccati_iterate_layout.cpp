#include <algorithm>
#include <cmath>
#include <limits>

#include "riccati_iterate.hpp"

// The iterate from and to the flat layout of MultipleShootingProblem (the PrimalDual that
// warm starts and results travel in, IPOPT's multiplier signs).
namespace quadnav::riccati {

namespace {
constexpr double kBig = 1e19;  // a flat-layout bound this large is none
bool bounded(double b) { return std::isfinite(b) && std::abs(b) < kBig; }
// IPOPT's push of a starting value inside [lo, hi] (bound_push = bound_frac = push).
double pushInside(double v, double lo, double hi, bool hl, bool hh, double push) {
  const double pl = hh && hl ? std::min(push * std::max(1.0, std::abs(lo)), push * (hi - lo))
                             : push * std::max(1.0, std::abs(lo));
  const double pu = hh && hl ? std::min(push * std::max(1.0, std::abs(hi)), push * (hi - lo))
                             : push * std::max(1.0, std::abs(hi));
  if (hl) v = std::max(v, lo + pl);
  if (hh) v = std::min(v, hi - pu);
  return v;
}
}  // namespace

void Iterate::initialise(const StageOcp& ocp, const PrimalDual& start, bool warm, double push,
                         double mu, bool start_x0) {
  const int N = N_;
  const int M = static_cast<int>(ocp.obstacleConstraints().size());
  const int flat_rows = kNx + 1 + StageOcp::kBoxRows + M;  // per block of the flat layout
  const bool duals = warm && start.hasDuals();
  for (int k = 0; k <= N; ++k) {
    Stage& s = st_[k];
    const int n = k < N ? kNw : kNx;
    s.w.setZero();
    s.w.head(n) = start.z.segment(kNw * k, n);
    if (k == 0 && !start_x0) s.w.head<kNx>() = ocp.initialState();
    ocp.bounds(k, s.lo, s.hi);
    for (int i = 0; i < kNw; ++i) {
      s.free[i] = i < n && !(k == 0 && i < kNx);
      s.has_lo[i] = s.free[i] && bounded(s.lo[i]);
      s.has_hi[i] = s.free[i] && bounded(s.hi[i]);
      s.fixed[i] = s.has_lo[i] && s.has_hi[i] && s.lo[i] == s.hi[i];
      if (s.fixed[i]) {
        s.w[i] = s.lo[i];
        s.has_lo[i] = s.has_hi[i] = s.free[i] = false;
      } else {
        s.w[i] = pushInside(s.w[i], s.lo[i], s.hi[i], s.has_lo[i], s.has_hi[i], push);
      }
    }
    s.m = ocp.rows(k);
    s.pos_rows = k >= 1 ? ocp.positionRowOffset(k) : s.m;
    s.obstacle_row = ocp.obstacleRowOffset(k);
    s.p0 = s.w.head<3>();
    s.kept.clear();
    s.left.clear();
    s.left_distance.clear();
    ocp.rowBounds(k, s.rl.data(), s.ru.data());
    const int n_obstacles = s.m - s.obstacle_row;
    if (screen_ > 0.0 && n_obstacles > 0) {
      // Every row at the start, then the near ones moved up over the far (in place: kept rows
      // only move up).
      ocp.rowJacobian(k, s.w, s.c.data(), s.C);
      for (int j = 0; j < n_obstacles; ++j) {
        const int r = s.obstacle_row + j;
        const double gradient = s.C.row(r).head<3>().norm();
        const double excess = s.c[r] - s.rl[r];
        if (excess > screen_ * gradient) {  // (NaN: kept)
          s.left.push_back(j);
          s.left_distance.push_back(excess / gradient);
          continue;
        }
        const int to = s.obstacle_row + static_cast<int>(s.kept.size());
        s.rl[to] = s.rl[r];
        s.ru[to] = s.ru[r];
        s.c[to] = s.c[r];
        s.kept.push_back(j);
      }
      s.m = s.obstacle_row + static_cast<int>(s.kept.size());
    } else {
      for (int j = 0; j < n_obstacles; ++j) s.kept.push_back(j);
      ocp.rowValues(k, s.w, s.c.data());
    }
    for (int i = 0; i < s.m; ++i) {
      s.row_lo[i] = bounded(s.rl[i]);
      s.row_hi[i] = bounded(s.ru[i]);
      s.s[i] = pushInside(s.c[i], s.rl[i], s.ru[i], s.row_lo[i], s.row_hi[i], push);
    }
    // Multipliers: the start's (flat layout, IPOPT's signs) or centred on μ.
    s.lambda.setZero();
    s.y.head(s.m).setZero();
    if (duals) {
      if (k >= 1) s.lambda = -start.lambda.segment<kNx>(flat_rows * (k - 1));
      if (k < N) s.y[0] = start.lambda[flat_rows * k + kNx];
      if (k >= 1) {
        const int off = ocp.positionRowOffset(k);
        const int block = flat_rows * (k - 1) + kNx + 1;
        for (int j = 0; j < StageOcp::kBoxRows; ++j) s.y[off + j] = start.lambda[block + j];
        for (std::size_t i = 0; i < s.kept.size(); ++i)
          s.y[s.obstacle_row + i] = start.lambda[block + StageOcp::kBoxRows + s.kept[i]];
      }
    }
    for (int i = 0; i < kNw; ++i) {
      const double dl = s.w[i] - s.lo[i], du = s.hi[i] - s.w[i];
      s.zl[i] = !s.has_lo[i] ? 0.0
                : duals      ? std::max(start.lower_multipliers[kNw * k + i], push)
                             : mu / dl;
      s.zu[i] = !s.has_hi[i] ? 0.0
                : duals      ? std::max(start.upper_multipliers[kNw * k + i], push)
                             : mu / du;
    }
    for (int i = 0; i < s.m; ++i) {
      // With rows left out, a row the start has no multiplier for (left out of the solve it
      // comes from) starts centred.
      const bool from_start = duals && !(screen_ > 0.0 && i >= s.obstacle_row && s.y[i] == 0.0);
      s.vl[i] = !s.row_lo[i] ? 0.0 : from_start ? std::max(-s.y[i], push) : mu / (s.s[i] - s.rl[i]);
      s.vu[i] = !s.row_hi[i] ? 0.0 : from_start ? std::max(s.y[i], push) : mu / (s.ru[i] - s.s[i]);
      if (duals && !from_start) s.y[i] = s.vu[i] - s.vl[i];
    }
  }
}

void Iterate::slacksFromRows(const StageOcp& ocp, int k, double push) {
  Stage& s = st_[k];
  ocp.rowValues(k, s.w, s.c.data(), s.kept.data(), static_cast<int>(s.kept.size()));
  for (int i = 0; i < s.m; ++i)
    s.s[i] = pushInside(s.c[i], s.rl[i], s.ru[i], s.row_lo[i], s.row_hi[i], push);
}

void Iterate::restartCold(const StageOcp& ocp, double mu, double push) {
  for (int k = 0; k <= N_; ++k) {
    Stage& s = st_[k];
    for (int i = 0; i < kNw; ++i)
      if (s.free[i]) s.w[i] = pushInside(s.w[i], s.lo[i], s.hi[i], s.has_lo[i], s.has_hi[i], push);
    slacksFromRows(ocp, k, push);
    s.lambda.setZero();
    s.y.head(s.m).setZero();
    for (int i = 0; i < kNw; ++i) {
      s.zl[i] = s.has_lo[i] ? mu / (s.w[i] - s.lo[i]) : 0.0;
      s.zu[i] = s.has_hi[i] ? mu / (s.hi[i] - s.w[i]) : 0.0;
    }
    for (int i = 0; i < s.m; ++i) {
      s.vl[i] = s.row_lo[i] ? mu / (s.s[i] - s.rl[i]) : 0.0;
      s.vu[i] = s.row_hi[i] ? mu / (s.ru[i] - s.s[i]) : 0.0;
    }
  }
}

double Iterate::predict(const StageOcp& ocp, const std::vector<RiccatiStep>& step, int n,
                        double push) {
  // One α for the whole step (clipping each variable at its bound instead, the direction lost,
  // took more iterations: docs/benchmarks.md).
  double alpha = 1.0;
  for (int k = 0; k < n; ++k) {
    const Stage& s = st_[k];
    for (int i = 0; i < kNw; ++i) {
      const double d = step[k].dw[i];
      if (s.has_lo[i] && d < 0.0) alpha = std::min(alpha, -0.99 * (s.w[i] - s.lo[i]) / d);
      if (s.has_hi[i] && d > 0.0) alpha = std::min(alpha, 0.99 * (s.hi[i] - s.w[i]) / d);
    }
  }
  for (int k = 0; k < n; ++k) {
    Stage& s = st_[k];
    for (int i = 0; i < kNw; ++i)
      if (s.free[i]) s.w[i] += alpha * step[k].dw[i];
    if (k >= 1) s.lambda += alpha * step[k].lambda;
    slacksFromRows(ocp, k, push);
  }
  return alpha;
}

int Iterate::admitRows(const StageOcp& ocp, double alpha, const std::vector<RiccatiStage>& kkt,
                       double mu, double push, double margin) {
  if (screen_ <= 0.0) return 0;
  int admitted = 0;
  for (int k = 1; k <= N_; ++k) {
    Stage& s = st_[k];
    if (s.left.empty()) continue;
    // The segment from p to p + αΔp stays in the ball about p0 through its farther end.
    const Eigen::Vector3d p = s.w.head<3>();
    const double reach =
        std::max((p - s.p0).norm(),
                 alpha == 0.0 ? 0.0 : (p + alpha * kkt[k].dw.head<3>() - s.p0).norm()) +
        margin * screen_;
    for (std::size_t a = 0; a < s.left.size();) {
      if (s.left_distance[a] > reach) {
        ++a;
        continue;
      }
      const ObstacleConstraint& o = ocp.obstacleConstraints()[s.left[a]];
      const ObstacleEvaluation e = o.evaluate(p);
      const int i = s.m++;
      s.kept.push_back(s.left[a]);
      s.left[a] = s.left.back();
      s.left.pop_back();
      s.left_distance[a] = s.left_distance.back();
      s.left_distance.pop_back();
      s.rl[i] = o.lowerBound();
      s.ru[i] = StageOcp::infinity();
      s.row_lo[i] = 1;
      s.row_hi[i] = 0;
      s.c[i] = e.value;
      s.C.row(i).setZero();
      s.C.row(i).head<3>() = e.gradient.transpose();
      s.s[i] = pushInside(e.value, s.rl[i], s.ru[i], true, false, push);
      s.vl[i] = mu / (s.s[i] - s.rl[i]);
      s.vu[i] = 0.0;
      s.y[i] = -s.vl[i];
      ++admitted;
    }
  }
  return admitted;
}

int Iterate::rowsLeftOut() const {
  int n = 0;
  for (int k = 0; k <= N_; ++k) n += static_cast<int>(st_[k].left.size());
  return n;
}

PrimalDual Iterate::flat(const StageOcp& ocp) const {
  const int N = N_;
  const int M = static_cast<int>(ocp.obstacleConstraints().size());
  const int flat_rows = kNx + 1 + StageOcp::kBoxRows + M;
  PrimalDual out;
  const int n = kNw * N + kNx;
  out.z.resize(n);
  out.lower_multipliers.setZero(n);
  out.upper_multipliers.setZero(n);
  out.lambda.setZero(flat_rows * N);  // (rows left out: multiplier 0)
  for (int k = 0; k <= N; ++k) {
    const Stage& s = st_[k];
    const int len = k < N ? kNw : kNx;
    out.z.segment(kNw * k, len) = s.w.head(len);
    out.lower_multipliers.segment(kNw * k, len) = s.zl.head(len);
    out.upper_multipliers.segment(kNw * k, len) = s.zu.head(len);
    if (k < N) {
      out.lambda.segment<kNx>(flat_rows * k) = -st_[k + 1].lambda;
      out.lambda[flat_rows * k + kNx] = s.y[0];
    }
    if (k >= 1) {
      const int off = ocp.positionRowOffset(k);
      const int block = flat_rows * (k - 1) + kNx + 1;
      for (int j = 0; j < StageOcp::kBoxRows; ++j) out.lambda[block + j] = s.y[off + j];
      for (std::size_t i = 0; i < s.kept.size(); ++i)
        out.lambda[block + StageOcp::kBoxRows + s.kept[i]] = s.y[s.obstacle_row + i];
    }
  }
  return out;
}

SolveResult Iterate::result(const MultipleShootingProblem& problem, SolveStatus status,
                            const char* word, int iterations) const {
  SolveResult out;
  out.status = status;
  out.solver_status = word;
  out.iterations = iterations;
  out.solution = flat(problem.stages());
  out.objective = objective(problem.stages());
  const bool finite = out.solution.z.allFinite();
  if (!finite) out.status = SolveStatus::kFailure;
  out.max_constraint_violation = finite ? maxViolation(problem, out.solution.z, violation_)
                                        : std::numeric_limits<double>::infinity();
  return out;
}

}  // namespace quadnav::riccati
