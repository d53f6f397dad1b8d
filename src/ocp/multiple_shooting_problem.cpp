#include "quadnav/ocp/multiple_shooting_problem.hpp"

#include <cmath>
#include <limits>

#include "quadnav/model/discrete_model.hpp"

namespace quadnav {

namespace {
constexpr double kInf = 1e20;  // IPOPT's "no bound"
constexpr int kStage = MultipleShootingProblem::kStage;
constexpr int kU = kNx;        // offset of u in a stage
constexpr int kS = kNx + kNu;  // offset of the slack
constexpr int kRates = 9;      // offset of p, q, r in x
constexpr int kTriangle = kNonlinearVars * (kNonlinearVars + 1) / 2;
}  // namespace

MultipleShootingProblem::MultipleShootingProblem(const Course& course, const OcpOptions& options)
    : opt_(options),
      dt_(course.timing.sample_time),
      target_(course.target.position),
      window_half_(course.target.tolerance * options.terminal_tolerance_scale),
      box_R_(course.box.rotation()),
      box_c_(course.box.center()),
      limits_(course.vehicle.limits),
      theta_(course.vehicle.params) {
  t_window_ = course.timing.target_time - options.terminal_margin_steps * dt_;
  const double r = limits_.radius;
  box_half_ = (0.5 * course.box.size()).array() - r - options.wall_margin;
  const double grow = course.inflation() + r + options.obstacle_margin;
  for (const auto& o : course.obstacles)
    obstacles_.emplace_back(o.inflated(grow), course.canFlyOver(o), options.obstacle_sharpness,
                            options.tall_obstacle_margin);
}

void MultipleShootingProblem::configure(int N, double t0, const State& x0, const Params& theta) {
  N_ = N;
  t0_ = t0;
  x0_ = x0;
  theta_ = theta;
  u_hover_ = hoverThrust(theta);
}

bool MultipleShootingProblem::inTerminalWindow(int k) const {
  return t0_ + k * dt_ >= t_window_ - 1e-9 * dt_;
}

int MultipleShootingProblem::jacobianPerStage() const {
  return kNx * (kNx + kNu) + kNx + 5 + 9 + 3 * static_cast<int>(obstacles_.size());
}
int MultipleShootingProblem::hessianPerStage() const {
  return kTriangle + (obstacles_.empty() ? 0 : 6);
}

NlpDimensions MultipleShootingProblem::dimensions() const {
  NlpDimensions d;
  d.variables = kStage * N_ + kNx;
  d.constraints = rowsPerStage() * N_;
  d.jacobian_nonzeros = jacobianPerStage() * N_;
  d.hessian_nonzeros = hessianPerStage() * N_ + 3;
  return d;
}

void MultipleShootingProblem::bounds(double* zl, double* zu, double* gl, double* gu) const {
  const int n = kStage * N_ + kNx;
  for (int i = 0; i < n; ++i) zl[i] = -kInf, zu[i] = kInf;
  for (int k = 0; k <= N_; ++k) {
    const int o = kStage * k;
    zl[o + 3] = zl[o + 4] = -opt_.tilt_max;
    zu[o + 3] = zu[o + 4] = opt_.tilt_max;
    if (inTerminalWindow(k))
      for (int a = 0; a < 3; ++a)
        zl[o + a] = target_[a] - window_half_, zu[o + a] = target_[a] + window_half_;
    if (k < N_) {
      for (int i = 0; i < kNu; ++i)
        zl[o + kU + i] = limits_.thrust_min, zu[o + kU + i] = limits_.thrust_max;
      zl[o + kS] = 0.0;
      if (!thrustLimitActive()) zu[o + kS] = 0.0;  // fixed: IPOPT removes it
    }
  }
  for (int i = 0; i < kNx; ++i) zl[i] = zu[i] = x0_[i];  // x_0 is fixed
  const int M = static_cast<int>(obstacles_.size());
  for (int k = 0; k < N_; ++k) {
    const int r = rowsPerStage() * k;
    for (int i = 0; i < kNx; ++i) gl[r + i] = gu[r + i] = 0.0;
    gl[r + kNx] = -kInf;
    gu[r + kNx] = thrustLimitActive() ? limits_.total_thrust_max : kInf;
    for (int a = 0; a < 3; ++a)
      gl[r + kNx + 1 + a] = -box_half_[a], gu[r + kNx + 1 + a] = box_half_[a];
    for (int j = 0; j < M; ++j)
      gl[r + kNx + 4 + j] = obstacles_[j].lowerBound(), gu[r + kNx + 4 + j] = kInf;
  }
}

void MultipleShootingProblem::jacobianStructure(int* rows, int* cols) const {
  const int M = static_cast<int>(obstacles_.size());
  int e = 0;
  for (int k = 0; k < N_; ++k) {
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
  int e = 0;
  for (int k = 0; k < N_; ++k) {
    const int c = kStage * k, cn = kStage * (k + 1);
    for (int a = 0; a < kNonlinearVars; ++a)
      for (int b = 0; b <= a; ++b)
        rows[e] = c + kNonlinearIndex[a], cols[e++] = c + kNonlinearIndex[b];
    if (!obstacles_.empty())
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b <= a; ++b) rows[e] = cn + a, cols[e++] = cn + b;
  }
  for (int i = 0; i < 3; ++i) rows[e] = cols[e] = kStage * N_ + kRates + i, ++e;
}

double MultipleShootingProblem::objective(const double* z) const {
  double f = 0.0;
  for (int k = 0; k < N_; ++k) {
    const double* w = z + kStage * k;
    for (int i = 0; i < kNu; ++i)
      f += opt_.effort_weight * (w[kU + i] - u_hover_) * (w[kU + i] - u_hover_);
    for (int i = 0; i < 3; ++i) f += opt_.rate_weight * w[kRates + i] * w[kRates + i];
    f += opt_.thrust_penalty * w[kS];
  }
  const double* xN = z + kStage * N_;
  for (int i = 0; i < 3; ++i) f += opt_.rate_weight * xN[kRates + i] * xN[kRates + i];
  return f;
}

void MultipleShootingProblem::gradient(const double* z, double* grad) const {
  const int n = kStage * N_ + kNx;
  for (int i = 0; i < n; ++i) grad[i] = 0.0;
  for (int k = 0; k <= N_; ++k) {
    const int o = kStage * k;
    for (int i = 0; i < 3; ++i) grad[o + kRates + i] = 2.0 * opt_.rate_weight * z[o + kRates + i];
    if (k == N_) break;
    for (int i = 0; i < kNu; ++i)
      grad[o + kU + i] = 2.0 * opt_.effort_weight * (z[o + kU + i] - u_hover_);
    grad[o + kS] = opt_.thrust_penalty;
  }
}

void MultipleShootingProblem::constraints(const double* z, double* g) const {
  const int M = static_cast<int>(obstacles_.size());
  for (int k = 0; k < N_; ++k) {
    const double* w = z + kStage * k;
    const Eigen::Map<const State> x(w), xn(w + kStage);
    const Eigen::Map<const Input> u(w + kU);
    double* gr = g + rowsPerStage() * k;
    Eigen::Map<State> defect(gr);
    defect = xn - discreteStep<double, double>(x, u, theta_, dt_);
    gr[kNx] = u.sum() - w[kS];
    const Eigen::Vector3d p = xn.head<3>();
    Eigen::Map<Eigen::Vector3d> box(gr + kNx + 1);
    box = box_R_.transpose() * (p - box_c_);
    for (int j = 0; j < M; ++j) gr[kNx + 4 + j] = obstacles_[j].value(p);
  }
}

void MultipleShootingProblem::jacobianValues(const double* z, double* v) const {
  const int M = static_cast<int>(obstacles_.size());
  int e = 0;
  StateJacobian J;
  for (int k = 0; k < N_; ++k) {
    const double* w = z + kStage * k;
    const Eigen::Map<const State> x(w);
    const Eigen::Map<const Input> u(w + kU);
    discreteStepJacobian(x, u, theta_, dt_, J);
    for (int i = 0; i < kNx; ++i) {
      for (int j = 0; j < kNx + kNu; ++j) v[e++] = -J(i, j);
      v[e++] = 1.0;
    }
    for (int i = 0; i < kNu; ++i) v[e++] = 1.0;
    v[e++] = -1.0;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) v[e++] = box_R_(b, a);  // (Rᵀ)_{ab}
    const Eigen::Map<const Eigen::Vector3d> p(w + kStage);
    for (int j = 0; j < M; ++j) {
      const Eigen::Vector3d gj = obstacles_[j].evaluate(p).gradient;
      for (int b = 0; b < 3; ++b) v[e++] = gj[b];
    }
  }
}

void MultipleShootingProblem::hessianValues(const double* z, double sigma, const double* lambda,
                                            double* v) const {
  const int M = static_cast<int>(obstacles_.size());
  int e = 0;
  Eigen::Matrix<double, kNonlinearVars, kNonlinearVars> H;
  for (int k = 0; k < N_; ++k) {
    const double* w = z + kStage * k;
    const double* lam = lambda + rowsPerStage() * k;
    const Eigen::Map<const State> x(w), l(lam);
    const Eigen::Map<const Input> u(w + kU);
    // The defect is x_{k+1} − F: its Hessian is −∇²(λᵀF).
    discreteStepLagrangianHessian(x, u, theta_, dt_, l, H);
    H = -H;
    for (int i = 0; i < 3; ++i) H(3 + i, 3 + i) += 2.0 * sigma * opt_.rate_weight;      // ω
    for (int i = 0; i < kNu; ++i) H(6 + i, 6 + i) += 2.0 * sigma * opt_.effort_weight;  // u
    for (int a = 0; a < kNonlinearVars; ++a)
      for (int b = 0; b <= a; ++b) v[e++] = H(a, b);
    if (M > 0) {
      Eigen::Matrix3d Hp = Eigen::Matrix3d::Zero();
      const Eigen::Map<const Eigen::Vector3d> p(w + kStage);
      for (int j = 0; j < M; ++j) {
        const double lj = lam[kNx + 4 + j];
        if (lj != 0.0) Hp += lj * obstacles_[j].evaluate(p).hessian;
      }
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b <= a; ++b) v[e++] = Hp(a, b);
    }
  }
  for (int i = 0; i < 3; ++i) v[e++] = 2.0 * sigma * opt_.rate_weight;
}

Eigen::VectorXd MultipleShootingProblem::pack(const Trajectory& tr) const {
  Eigen::VectorXd z(kStage * N_ + kNx);
  for (int k = 0; k <= N_; ++k) {
    const int kk = std::min<int>(k, static_cast<int>(tr.x.size()) - 1);
    z.segment<kNx>(kStage * k) = tr.x[kk];
    if (k == N_) break;
    const Input u = tr.u.empty() ? Input::Constant(u_hover_)
                                 : tr.u[std::min<int>(k, static_cast<int>(tr.u.size()) - 1)];
    z.segment<kNu>(kStage * k + kU) = u;
    z[kStage * k + kS] = std::max(0.0, u.sum() - limits_.total_thrust_max);
  }
  z.head<kNx>() = x0_;
  return z;
}

Trajectory MultipleShootingProblem::unpack(const Eigen::VectorXd& z) const {
  Trajectory tr;
  tr.dt = dt_;
  tr.x.resize(N_ + 1);
  tr.u.resize(N_);
  for (int k = 0; k <= N_; ++k) {
    tr.x[k] = z.segment<kNx>(kStage * k);
    if (k < N_) tr.u[k] = z.segment<kNu>(kStage * k + kU);
  }
  return tr;
}

PrimalDual MultipleShootingProblem::shift(const PrimalDual& prev, int N_prev) const {
  // Stage k of the new horizon takes stage k + 1 of the previous one; stages past the previous
  // end repeat its last stage, and x_N its last state.
  const int n = kStage * N_ + kNx, m = rowsPerStage() * N_;
  PrimalDual out;
  out.z.resize(n);
  const bool duals = prev.hasDuals();
  if (duals) {
    out.lambda.resize(m);
    out.z_lower.resize(n);
    out.z_upper.resize(n);
  }
  for (int k = 0; k < N_; ++k) {
    const int src = std::min(k + 1, N_prev - 1);
    out.z.segment(kStage * k, kStage) = prev.z.segment(kStage * src, kStage);
    if (duals) {
      out.z_lower.segment(kStage * k, kStage) = prev.z_lower.segment(kStage * src, kStage);
      out.z_upper.segment(kStage * k, kStage) = prev.z_upper.segment(kStage * src, kStage);
      out.lambda.segment(rowsPerStage() * k, rowsPerStage()) =
          prev.lambda.segment(rowsPerStage() * src, rowsPerStage());
    }
  }
  out.z.tail<kNx>() = prev.z.tail<kNx>();
  if (duals) {
    out.z_lower.tail<kNx>() = prev.z_lower.tail<kNx>();
    out.z_upper.tail<kNx>() = prev.z_upper.tail<kNx>();
  }
  if (N_ > N_prev - 1 && N_ >= 1) {
    // The horizon did not shrink: the new last interval repeats the previous last one, ending
    // where the previous horizon ended.
    out.z.segment<kNx>(kStage * (N_ - 1)) = prev.z.tail<kNx>();
  }
  out.z.head<kNx>() = x0_;
  return out;
}

}  // namespace quadnav
