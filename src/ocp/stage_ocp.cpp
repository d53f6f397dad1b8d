#include "quadnav/ocp/stage_ocp.hpp"

#include <algorithm>

namespace quadnav {

namespace {
constexpr double kInf = StageOcp::infinity();
constexpr int kU = kNx;  // offset of u in a stage
}  // namespace

StageOcp::StageOcp(const Course& course, const OcpOptions& options)
    : opt_(options),
      dt_(course.timing.sample_time),
      target_(course.target.position),
      window_half_(course.target.tolerance * options.terminal_tolerance_scale),
      box_R_(course.box.rotation()),
      box_c_(course.box.center()),
      limits_(course.vehicle.limits),
      theta_(course.vehicle.params) {
  t_window_ = course.timing.windowTime(options.terminal_margin_steps);
  const double r = limits_.radius;
  box_half_ = (0.5 * course.box.size()).array() - r - options.wall_margin;
  const double grow = course.inflation() + r + options.obstacle_margin;
  for (const auto& o : course.obstacles)
    obstacles_.emplace_back(o.inflated(grow), course.canFlyOver(o), options.obstacle_sharpness,
                            options.tall_obstacle_margin);
  for (int j = 0; j < static_cast<int>(obstacles_.size()); ++j) all_obstacles_.push_back(j);
}

void StageOcp::configure(int N, double t0, const State& x0, const Params& theta) {
  N_ = N;
  t0_ = t0;
  x0_ = x0;
  theta_ = theta;
  u_hover_ = hoverInput(theta);
}

void StageOcp::setTerminalReference(const Eigen::Vector3d* r) {
  has_reference_ = r != nullptr;
  if (r) reference_ = *r;
}

bool StageOcp::inTerminalWindow(int k) const {
  return k >= opt_.terminal_first_node && t0_ + k * dt_ >= t_window_ - 1e-9 * dt_;
}

double StageOcp::cost(int k, const StageVector& w) const {
  double f = 0.0;
  if (k < N_) {
    for (int i = 0; i < kNu; ++i)
      f += opt_.effort_weight * (w[kU + i] - u_hover_[i]) * (w[kU + i] - u_hover_[i]);
  }
  for (int i = 0; i < 3; ++i) f += opt_.rate_weight * w[kRateP + i] * w[kRateP + i];
  if (k < N_) f += opt_.thrust_penalty * w[kSlack];
  if (k == N_ && has_reference_)
    f += opt_.terminal_reference_weight * (w.head<3>() - reference_).squaredNorm();
  return f;
}

void StageOcp::costDerivatives(int k, const StageVector& w, StageVector& g, StageVector& h) const {
  g.setZero();
  h.setZero();
  for (int i = 0; i < 3; ++i) {
    g[kRateP + i] = 2.0 * opt_.rate_weight * w[kRateP + i];
    h[kRateP + i] = 2.0 * opt_.rate_weight;
  }
  if (k == N_) {
    if (has_reference_) {
      g.head<3>() = 2.0 * opt_.terminal_reference_weight * (w.head<3>() - reference_);
      h.head<3>().setConstant(2.0 * opt_.terminal_reference_weight);
    }
    return;
  }
  for (int i = 0; i < kNu; ++i) {
    g[kU + i] = 2.0 * opt_.effort_weight * (w[kU + i] - u_hover_[i]);
    h[kU + i] = 2.0 * opt_.effort_weight;
  }
  g[kSlack] = opt_.thrust_penalty;
}

State StageOcp::dynamics(const StageVector& w) const {
  return discreteStep<double, double>(w.head<kNx>(), w.segment<kNu>(kU), theta_, dt_);
}

namespace {
// Entries [offset, offset + R) of *v[l] in lane l, l < n; the lanes past n repeat stage n − 1
// (every lane computes something finite and harmless).
template <int R, class V>
Eigen::Matrix<Lanes, R, 1> toLanes(int n, const V* const v[], int offset) {
  Eigen::Matrix<Lanes, R, 1> out;
  for (int i = 0; i < R; ++i)
    out[i] = Lanes([&](int l) { return (*v[std::min(l, n - 1)])[offset + i]; });
  return out;
}
// Lane l of F into *out[l], l < n.
void fromLanes(int n, const StateT<Lanes>& F, State* const out[]) {
  for (int l = 0; l < n; ++l)
    for (int i = 0; i < kNx; ++i) (*out[l])[i] = F[i][l];
}
}  // namespace

void StageOcp::dynamics(int n, const StageVector* const w[], State* const F[]) const {
  fromLanes(n,
            discreteStep<Lanes, double>(toLanes<kNx>(n, w, 0), toLanes<kNu>(n, w, kU), theta_, dt_),
            F);
}

void StageOcp::dynamicsDerivatives(int n, const StageVector* const w[], const State* const lambda[],
                                   State* const F[], DynamicsJacobian* const J[],
                                   StageMatrix* const H[]) const {
  StateJacobianT<Lanes> Jl;
  NonlinearHessianT<Lanes> Hl;
  fromLanes(n,
            discreteStepDerivatives(toLanes<kNx>(n, w, 0), toLanes<kNu>(n, w, kU), theta_, dt_,
                                    toLanes<kNx>(n, lambda, 0), Jl, Hl),
            F);
  for (int l = 0; l < n; ++l) {
    DynamicsJacobian& Jk = *J[l];
    for (int c = 0; c < kNx + kNu; ++c)
      for (int r = 0; r < kNx; ++r) Jk(r, c) = Jl(r, c)[l];
    Jk.col(kSlack).setZero();
    StageMatrix& Hk = *H[l];
    for (int b = 0; b < kNonlinearVars; ++b)
      for (int a = 0; a < kNonlinearVars; ++a)
        Hk(kNonlinearIndex[a], kNonlinearIndex[b]) += Hl(a, b)[l];
  }
}

State StageOcp::dynamicsJacobian(const StageVector& w, DynamicsJacobian& J) const {
  StateJacobian Jxu;
  const State F = discreteStepJacobian(w.head<kNx>(), w.segment<kNu>(kU), theta_, dt_, Jxu);
  J.leftCols<kNx + kNu>() = Jxu;
  J.col(kSlack).setZero();
  return F;
}

void StageOcp::addDynamicsHessian(const StageVector& w, const State& lambda, StageMatrix& H) const {
  StateJacobian J;
  NonlinearHessian Hn;
  discreteStepDerivatives(w.head<kNx>(), w.segment<kNu>(kU), theta_, dt_, lambda, J, Hn);
  for (int a = 0; a < kNonlinearVars; ++a)
    for (int b = 0; b < kNonlinearVars; ++b) H(kNonlinearIndex[a], kNonlinearIndex[b]) += Hn(a, b);
}

void StageOcp::bounds(int k, StageVector& lo, StageVector& hi) const {
  lo.setConstant(-kInf);
  hi.setConstant(kInf);
  if (k >= 1) {
    lo[kRoll] = lo[kPitch] = -opt_.tilt_max;
    hi[kRoll] = hi[kPitch] = opt_.tilt_max;
    if (inTerminalWindow(k))
      for (int a = 0; a < 3; ++a)
        lo[a] = target_[a] - window_half_, hi[a] = target_[a] + window_half_;
  }
  if (k < N_) {
    for (int i = 0; i < kNu; ++i) lo[kU + i] = limits_.thrust_min, hi[kU + i] = limits_.thrust_max;
    lo[kSlack] = 0.0;
    if (!thrustLimitActive()) hi[kSlack] = 0.0;
  }
}

int StageOcp::rows(int k) const {
  return (k < N_ ? 1 : 0) + (k >= 1 ? kBoxRows + static_cast<int>(obstacles_.size()) : 0);
}

void StageOcp::rowBounds(int k, double* lo, double* hi) const {
  int r = 0;
  if (k < N_) {
    lo[r] = -kInf;
    hi[r++] = thrustLimitActive() ? limits_.total_thrust_max : kInf;
  }
  if (k < 1) return;
  for (int a = 0; a < kBoxRows; ++a) lo[r] = -box_half_[a], hi[r++] = box_half_[a];
  for (const auto& o : obstacles_) lo[r] = o.lowerBound(), hi[r++] = kInf;
}

void StageOcp::positionRowValues(const Eigen::Vector3d& p, double* c) const {
  positionRowValues(p, c, all_obstacles_.data(), static_cast<int>(all_obstacles_.size()));
}

void StageOcp::positionRowValues(const Eigen::Vector3d& p, double* c, const int* obstacles,
                                 int n) const {
  Eigen::Map<Eigen::Vector3d> box(c);
  box = box_R_.transpose() * (p - box_c_);
  for (int i = 0; i < n; ++i) c[kBoxRows + i] = obstacles_[obstacles[i]].value(p);
}

void StageOcp::rowValues(int k, const StageVector& w, double* c) const {
  rowValues(k, w, c, all_obstacles_.data(), static_cast<int>(all_obstacles_.size()));
}

void StageOcp::rowValues(int k, const StageVector& w, double* c, const int* obstacles,
                         int n) const {
  int r = 0;
  if (k < N_) c[r++] = w.segment<kNu>(kU).sum() - w[kSlack];
  if (k >= 1) positionRowValues(w.head<3>(), c + r, obstacles, n);
}

void StageOcp::rowJacobian(int k, const StageVector& w, double* c, RowJacobian& J, const double* y,
                           Eigen::Matrix3d* Hp) const {
  rowJacobian(k, w, c, J, all_obstacles_.data(), static_cast<int>(all_obstacles_.size()), y, Hp);
}

void StageOcp::rowJacobian(int k, const StageVector& w, double* c, RowJacobian& J,
                           const int* obstacles, int n, const double* y,
                           Eigen::Matrix3d* Hp) const {
  if (Hp) Hp->setZero();
  int r = 0;
  if (k < N_) {
    c[r] = w.segment<kNu>(kU).sum() - w[kSlack];
    J.row(r).setZero();
    J.row(r).segment<kNu>(kU).setOnes();
    J(r++, kSlack) = -1.0;
  }
  if (k < 1) return;
  const Eigen::Vector3d p = w.head<3>();
  Eigen::Map<Eigen::Vector3d> box(c + r);
  box = box_R_.transpose() * (p - box_c_);
  for (int a = 0; a < kBoxRows; ++a, ++r) {
    J.row(r).setZero();
    J.row(r).head<3>() = box_R_.col(a).transpose();
  }
  for (int i = 0; i < n; ++i) {
    const ObstacleEvaluation e = obstacles_[obstacles[i]].evaluate(p);
    c[r] = e.value;
    J.row(r).setZero();
    J.row(r).head<3>() = e.gradient.transpose();
    if (Hp && y[r] != 0.0) *Hp += y[r] * e.hessian;
    ++r;
  }
}

Eigen::Matrix3d StageOcp::rowHessian(int k, const StageVector& w, const double* y) const {
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  if (k < 1) return H;
  const int first = positionRowOffset(k) + kBoxRows;
  const Eigen::Vector3d p = w.head<3>();
  for (std::size_t j = 0; j < obstacles_.size(); ++j) {
    const double yj = y[first + j];
    if (yj != 0.0) H += yj * obstacles_[j].evaluate(p).hessian;
  }
  return H;
}

}  // namespace quadnav
