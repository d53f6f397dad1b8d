#include "quadnav/ocp/multiple_shooting_problem.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "quadnav/model/discrete_model.hpp"

namespace quadnav {

namespace {
constexpr double kInf = 1e20;  // "no bound" for a flat NLP solver
double finite(double b) { return std::isinf(b) ? (b > 0 ? kInf : -kInf) : b; }
constexpr int kStage = MultipleShootingProblem::kStage;
constexpr int kU = kNx;        // offset of u in a stage
constexpr int kS = kNx + kNu;  // offset of the slack
constexpr int kRates = 9;      // offset of p, q, r in x
constexpr int kTriangle = kNonlinearVars * (kNonlinearVars + 1) / 2;
}  // namespace

MultipleShootingProblem::MultipleShootingProblem(const Course& course, const OcpOptions& options)
    : stages_(course, options), total_thrust_max_(course.vehicle.limits.total_thrust_max) {
  const int rows = stages_.rowCapacity();
  scratch_.row_lower.resize(rows);
  scratch_.row_upper.resize(rows);
  scratch_.values.resize(rows);
  scratch_.multipliers.resize(rows);
  scratch_.jacobian.setZero(rows, kNw);
}

void MultipleShootingProblem::configure(int N, double t0, const State& x0, const Params& theta) {
  stages_.configure(N, t0, x0, theta);
}

// Non-zeros of block k: the dynamics' [A B] and −I on x_{k+1}, the thrust row (4 thrusts and
// the slack), the 3 box rows on p_{k+1} (3 entries each) and one row per obstacle (3 entries).
int MultipleShootingProblem::jacobianPerStage() const {
  constexpr int kThrustRow = kNu + 1, kBoxRows = StageOcp::kBoxRows * 3;
  return kNx * (kNx + kNu) + kNx + kThrustRow + kBoxRows +
         3 * static_cast<int>(obstacleConstraints().size());
}
int MultipleShootingProblem::hessianPerStage() const {
  return kTriangle + (obstacleConstraints().empty() ? 0 : 6);
}

NlpDimensions MultipleShootingProblem::dimensions() const {
  NlpDimensions d;
  const int N = horizon();
  d.variables = kStage * N + kNx;
  d.constraints = rowsPerStage() * N;
  d.jacobian_nonzeros = jacobianPerStage() * N;
  d.hessian_nonzeros = hessianPerStage() * N + 6;  // + x_N's rates and positions
  return d;
}

void MultipleShootingProblem::bounds(double* zl, double* zu, double* gl, double* gu) const {
  const int N = horizon();
  StageVector lo, hi;
  for (int k = 0; k <= N; ++k) {
    stages_.bounds(k, lo, hi);
    const int n = k < N ? kStage : kNx;
    for (int i = 0; i < n; ++i)
      zl[kStage * k + i] = finite(lo[i]), zu[kStage * k + i] = finite(hi[i]);
  }
  // x_0 is fixed by equal bounds (IPOPT removes it).
  for (int i = 0; i < kNx; ++i) zl[i] = zu[i] = stages_.initialState()[i];
  std::vector<double>& rl = scratch_.row_lower;
  std::vector<double>& ru = scratch_.row_upper;
  for (int k = 0; k < N; ++k) {
    const int r = rowsPerStage() * k;
    for (int i = 0; i < kNx; ++i) gl[r + i] = gu[r + i] = 0.0;
    // Stage k's thrust row, then stage k+1's position rows.
    stages_.rowBounds(k, rl.data(), ru.data());
    gl[r + kNx] = finite(rl[0]), gu[r + kNx] = finite(ru[0]);
    stages_.rowBounds(k + 1, rl.data(), ru.data());
    const int off = stages_.positionRowOffset(k + 1);
    for (int j = 0; j < rowsPerStage() - kNx - 1; ++j)
      gl[r + kNx + 1 + j] = finite(rl[off + j]), gu[r + kNx + 1 + j] = finite(ru[off + j]);
  }
}

void MultipleShootingProblem::jacobianStructure(int* rows, int* cols) const {
  const int M = static_cast<int>(obstacleConstraints().size()), N = horizon();
  int e = 0;
  for (int k = 0; k < N; ++k) {
    const int r = rowsPerStage() * k, c = kStage * k, cn = kStage * (k + 1);
    for (int i = 0; i < kNx; ++i) {
      for (int j = 0; j < kNx + kNu; ++j) rows[e] = r + i, cols[e++] = c + j;  // −∂F/∂(x,u)
      rows[e] = r + i, cols[e++] = cn + i;                                     // +I on x_{k+1}
    }
    for (int i = 0; i < kNu; ++i) rows[e] = r + kNx, cols[e++] = c + kU + i;
    rows[e] = r + kNx, cols[e++] = c + kS;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) rows[e] = r + kNx + 1 + a, cols[e++] = cn + b;
    for (int j = 0; j < M; ++j)
      for (int b = 0; b < 3; ++b) rows[e] = r + kNx + 4 + j, cols[e++] = cn + b;
  }
}

void MultipleShootingProblem::hessianStructure(int* rows, int* cols) const {
  const int N = horizon();
  int e = 0;
  for (int k = 0; k < N; ++k) {
    const int c = kStage * k, cn = kStage * (k + 1);
    for (int a = 0; a < kNonlinearVars; ++a)
      for (int b = 0; b <= a; ++b)
        rows[e] = c + kNonlinearIndex[a], cols[e++] = c + kNonlinearIndex[b];
    if (!obstacleConstraints().empty())
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b <= a; ++b) rows[e] = cn + a, cols[e++] = cn + b;
  }
  for (int i = 0; i < 3; ++i) rows[e] = cols[e] = kStage * N + kRates + i, ++e;
  for (int i = 0; i < 3; ++i) rows[e] = cols[e] = kStage * N + i, ++e;  // the terminal reference's
}

double MultipleShootingProblem::objective(const double* z) const {
  double f = 0.0;
  const int N = horizon();
  for (int k = 0; k <= N; ++k) {
    StageVector w = StageVector::Zero();
    w.head(k < N ? kStage : kNx) =
        Eigen::Map<const Eigen::VectorXd>(z + kStage * k, k < N ? kStage : kNx);
    f += stages_.cost(k, w);
  }
  return f;
}

void MultipleShootingProblem::gradient(const double* z, double* grad) const {
  const int N = horizon();
  StageVector g, h;
  for (int k = 0; k <= N; ++k) {
    const int n = k < N ? kStage : kNx;
    StageVector w = StageVector::Zero();
    w.head(n) = Eigen::Map<const Eigen::VectorXd>(z + kStage * k, n);
    stages_.costDerivatives(k, w, g, h);
    Eigen::Map<Eigen::VectorXd>(grad + kStage * k, n) = g.head(n);
  }
}

void MultipleShootingProblem::constraints(const double* z, double* g) const {
  for (int k = 0; k < horizon(); ++k) {
    const Eigen::Map<const StageVector> w(z + kStage * k);
    const Eigen::Map<const State> xn(z + kStage * (k + 1));
    double* gr = g + rowsPerStage() * k;
    Eigen::Map<State> defect(gr);
    defect = xn - stages_.dynamics(w);
    gr[kNx] = w.segment<kNu>(kU).sum() - w[kS];
    stages_.positionRowValues(xn.head<3>(), gr + kNx + 1);
  }
}

void MultipleShootingProblem::jacobianValues(const double* z, double* v) const {
  const int N = horizon();
  int e = 0;
  DynamicsJacobian J;
  RowJacobian& C = scratch_.jacobian;
  std::vector<double>& c = scratch_.values;
  for (int k = 0; k < N; ++k) {
    const Eigen::Map<const StageVector> w(z + kStage * k);
    stages_.dynamicsJacobian(w, J);
    for (int i = 0; i < kNx; ++i) {
      for (int j = 0; j < kNx + kNu; ++j) v[e++] = -J(i, j);
      v[e++] = 1.0;
    }
    for (int i = 0; i < kNu; ++i) v[e++] = 1.0;
    v[e++] = -1.0;
    // Stage k+1's position rows act on p_{k+1} only.
    StageVector wn = StageVector::Zero();
    wn.head<kNx>() = Eigen::Map<const State>(z + kStage * (k + 1));
    stages_.rowJacobian(k + 1, wn, c.data(), C);
    const int off = stages_.positionRowOffset(k + 1);
    for (int j = 0; j < rowsPerStage() - kNx - 1; ++j)
      for (int b = 0; b < 3; ++b) v[e++] = C(off + j, b);
  }
}

void MultipleShootingProblem::hessianValues(const double* z, double sigma, const double* lambda,
                                            double* v) const {
  const int N = horizon();
  const bool obstacles = !obstacleConstraints().empty();
  int e = 0;
  StageVector g, h;
  std::vector<double>& y = scratch_.multipliers;
  std::fill(y.begin(), y.end(), 0.0);
  for (int k = 0; k < N; ++k) {
    const Eigen::Map<const StageVector> w(z + kStage * k);
    const double* lam = lambda + rowsPerStage() * k;
    // The defect is x_{k+1} − F: its Hessian is −∇²(λᵀF).
    StageMatrix H = StageMatrix::Zero();
    stages_.addDynamicsHessian(w, -Eigen::Map<const State>(lam), H);
    stages_.costDerivatives(k, w, g, h);
    H.diagonal() += sigma * h;
    for (int a = 0; a < kNonlinearVars; ++a)
      for (int b = 0; b <= a; ++b) v[e++] = H(kNonlinearIndex[a], kNonlinearIndex[b]);
    if (obstacles) {
      StageVector wn = StageVector::Zero();
      wn.head<kNx>() = Eigen::Map<const State>(z + kStage * (k + 1));
      const int off = stages_.positionRowOffset(k + 1);
      for (int j = 0; j < rowsPerStage() - kNx - 1; ++j) y[off + j] = lam[kNx + 1 + j];
      const Eigen::Matrix3d Hp = stages_.rowHessian(k + 1, wn, y.data());
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b <= a; ++b) v[e++] = Hp(a, b);
    }
  }
  StageVector wN = StageVector::Zero();
  wN.head<kNx>() = Eigen::Map<const State>(z + kStage * N);
  stages_.costDerivatives(N, wN, g, h);
  for (int i = 0; i < 3; ++i) v[e++] = sigma * h[kRates + i];
  for (int i = 0; i < 3; ++i) v[e++] = sigma * h[i];
}

Eigen::VectorXd MultipleShootingProblem::pack(const Trajectory& tr) const {
  const int N = horizon();
  const Input& uh = hover();
  Eigen::VectorXd z(kStage * N + kNx);
  for (int k = 0; k <= N; ++k) {
    const int kk = std::min<int>(k, static_cast<int>(tr.x.size()) - 1);
    z.segment<kNx>(kStage * k) = tr.x[kk];
    if (k == N) break;
    const Input u = tr.u.empty() ? uh : tr.u[std::min<int>(k, static_cast<int>(tr.u.size()) - 1)];
    z.segment<kNu>(kStage * k + kU) = u;
    z[kStage * k + kS] = std::max(0.0, u.sum() - total_thrust_max_);
  }
  z.head<kNx>() = stages_.initialState();
  return z;
}

Trajectory MultipleShootingProblem::unpack(const Eigen::VectorXd& z) const {
  const int N = horizon();
  Trajectory tr;
  tr.dt = sampleTime();
  tr.x.resize(N + 1);
  tr.u.resize(N);
  for (int k = 0; k <= N; ++k) {
    tr.x[k] = z.segment<kNx>(kStage * k);
    if (k < N) tr.u[k] = z.segment<kNu>(kStage * k + kU);
  }
  return tr;
}

PrimalDual MultipleShootingProblem::shift(const PrimalDual& prev, int N_prev) const {
  // Stage k of the new horizon takes stage k + 1 of the previous one; stages past the previous
  // end repeat its last stage, and x_N its last state.
  const int N = horizon();
  const int n = kStage * N + kNx, m = rowsPerStage() * N;
  PrimalDual out;
  out.z.resize(n);
  out.barrier = prev.barrier;
  const bool duals = prev.hasDuals();
  if (duals) {
    out.lambda.resize(m);
    out.lower_multipliers.resize(n);
    out.upper_multipliers.resize(n);
  }
  for (int k = 0; k < N; ++k) {
    const int src = std::min(k + 1, N_prev - 1);
    out.z.segment(kStage * k, kStage) = prev.z.segment(kStage * src, kStage);
    if (duals) {
      out.lower_multipliers.segment(kStage * k, kStage) =
          prev.lower_multipliers.segment(kStage * src, kStage);
      out.upper_multipliers.segment(kStage * k, kStage) =
          prev.upper_multipliers.segment(kStage * src, kStage);
      out.lambda.segment(rowsPerStage() * k, rowsPerStage()) =
          prev.lambda.segment(rowsPerStage() * src, rowsPerStage());
    }
  }
  out.z.tail<kNx>() = prev.z.tail<kNx>();
  if (duals) {
    out.lower_multipliers.tail<kNx>() = prev.lower_multipliers.tail<kNx>();
    out.upper_multipliers.tail<kNx>() = prev.upper_multipliers.tail<kNx>();
  }
  if (N > N_prev - 1 && N >= 1) {
    // The horizon did not shrink: the new last interval repeats the previous last one, ending
    // where the previous horizon ended.
    out.z.segment<kNx>(kStage * (N - 1)) = prev.z.tail<kNx>();
  }
  out.z.head<kNx>() = stages_.initialState();
  return out;
}

}  // namespace quadnav
