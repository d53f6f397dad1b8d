#pragma once
// The optimal control problem of one NMPC step, by multiple shooting, as a SparseNlp.
#include <Eigen/Core>
#include <vector>

#include "quadnav/course/course.hpp"
#include "quadnav/model/trajectory.hpp"
#include "quadnav/ocp/obstacle_constraint.hpp"
#include "quadnav/ocp/ocp_options.hpp"
#include "quadnav/solvers/nlp.hpp"

namespace quadnav {

/// min  Σ_k [ w_u ‖u_k − u_h‖² + w_ω ‖ω_k‖² + w_s s_k ] + w_ω ‖ω_N‖²
/// s.t. x_0 = x̂ (fixed by its bounds), for k = 0..N−1:
///        x_{k+1} − RK4(x_k, u_k, θ, T_s) = 0                       (12, dynamics defect)
///        Σ_i u_{k,i} − s_k ≤ F_max,  s_k ≥ 0                         (1, soft total thrust)
///        |Rᵀ(p_{k+1} − c)|_a ≤ h_a − r − wall_margin (a = 1..3)         (3, oriented box, linear)
///        c_j(p_{k+1}) ≥ lb_j  for every obstacle j                   (M, ObstacleConstraint)
///      thrust_min ≤ u_k ≤ thrust_max,  |φ_k|, |θ_k| ≤ tilt_max         (variable bounds)
///      |p_k − target|∞ ≤ ε·scale for every node with t_k ≥ T_t − m·T_s (variable bounds)
///
/// Decision vector (one argument order, stage-wise):
///   z = [ x_0 u_0 s_0 | x_1 u_1 s_1 | … | x_{N−1} u_{N−1} s_{N−1} | x_N ],  17N + 12 entries;
///   stage k starts at 17k. Constraints are stage-wise too: stage k's 16 + M rows start at
///   k(16 + M) in the order defect, thrust, box, obstacles.
/// The Jacobian and the Hessian of the Lagrangian are exact (forward-mode AD of the model,
/// analytic obstacle derivatives) with a pattern fixed by this structure.
class MultipleShootingProblem : public SparseNlp {
 public:
  static constexpr int kStage = kNx + kNu + 1;  ///< variables per stage

  /// Problem data from a course (geometry inflated by ρ + radius + margin, limits, target).
  MultipleShootingProblem(const Course& course, const OcpOptions& options);

  /// Sets the horizon: N intervals, the time t0 [s] of node 0 since the start of the course,
  /// the fixed initial state and the model parameters θ.
  void configure(int N, double t0, const State& x0, const Params& theta);

  int horizon() const { return N_; }
  double t0() const { return t0_; }
  double sampleTime() const { return dt_; }
  const Params& params() const { return theta_; }
  const OcpOptions& options() const { return opt_; }
  const std::vector<ObstacleConstraint>& obstacleConstraints() const { return obstacles_; }
  /// Whether node k lies in the terminal window.
  bool inTerminalWindow(int k) const;
  /// Whether the soft total-thrust limit can bind (total_thrust_max < 4·thrust_max); when it
  /// cannot, its rows are unbounded and the slacks fixed at 0.
  bool thrustLimitActive() const { return limits_.total_thrust_max < 4.0 * limits_.thrust_max; }
  /// Hover thrust per rotor of θ.
  double hover() const { return u_hover_; }

  /// The decision vector of a trajectory (N + 1 states, N inputs); slacks set to the
  /// thrust excess, x_0 replaced by the fixed initial state.
  Eigen::VectorXd pack(const Trajectory& tr) const;
  /// The trajectory of a decision vector.
  Trajectory unpack(const Eigen::VectorXd& z) const;
  /// A primal–dual point of the previous horizon (N_prev intervals) shifted forward by one
  /// stage for the current one; the last stage is repeated when the horizon did not shrink.
  PrimalDual shift(const PrimalDual& previous, int N_prev) const;

  // SparseNlp
  NlpDimensions dimensions() const override;
  void bounds(double* z_lower, double* z_upper, double* g_lower, double* g_upper) const override;
  void jacobianStructure(int* rows, int* cols) const override;
  void hessianStructure(int* rows, int* cols) const override;
  double objective(const double* z) const override;
  void gradient(const double* z, double* grad) const override;
  void constraints(const double* z, double* g) const override;
  void jacobianValues(const double* z, double* values) const override;
  void hessianValues(const double* z, double sigma, const double* lambda,
                     double* values) const override;

 private:
  int rowsPerStage() const { return kNx + 1 + 3 + static_cast<int>(obstacles_.size()); }
  int jacobianPerStage() const;
  int hessianPerStage() const;

  OcpOptions opt_;
  double dt_;
  double t_window_;  // nodes at or after this time are in the terminal window
  Eigen::Vector3d target_;
  double window_half_;
  Eigen::Matrix3d box_R_;
  Eigen::Vector3d box_c_, box_half_;
  std::vector<ObstacleConstraint> obstacles_;
  VehicleLimits limits_;

  int N_ = 0;
  double t0_ = 0.0;
  State x0_ = State::Zero();
  Params theta_;
  double u_hover_ = 0.0;
};

}  // namespace quadnav
