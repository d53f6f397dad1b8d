#pragma once
// The multiple-shooting problem of one NMPC step, stage by stage (the shape of fatrop's OCP
// abstraction and crocoddyl's action models): every cost and constraint term is written here
// once; MultipleShootingProblem (the flat NLP that IPOPT takes) and the Riccati interior point
// are both built on it.
#include <Eigen/Core>
#include <limits>
#include <vector>

#include "quadnav/course/course.hpp"
#include "quadnav/model/discrete_model.hpp"
#include "quadnav/ocp/obstacle_constraint.hpp"
#include "quadnav/ocp/ocp_options.hpp"

namespace quadnav {

inline constexpr int kNv = kNu + 1;    ///< controls of a stage: 4 rotor thrusts, thrust-limit slack
inline constexpr int kNw = kNx + kNv;  ///< variables of a stage w_k = (x_k, v_k)
inline constexpr int kSlack = kNx + kNu;  ///< index of the slack s_k in w_k

using StageVector = Eigen::Matrix<double, kNw, 1>;
using StageMatrix = Eigen::Matrix<double, kNw, kNw>;
using DynamicsJacobian = Eigen::Matrix<double, kNx, kNw>;  ///< ∂F/∂w_k = [A_k B_k], slack column 0
/// Jacobian rows of a stage's general constraints with respect to w_k (at most rowCapacity()).
using RowJacobian = Eigen::Matrix<double, Eigen::Dynamic, kNw, Eigen::RowMajor>;

/// Stages k = 0..N of
///   min  Σ_{k<N} ℓ(w_k) + ℓ_N(x_N),  ℓ = w_u ‖u − u_h(θ)‖² + w_ω ‖ω‖² + w_s s,  ℓ_N = w_ω ‖ω_N‖²
///   (u_h(θ): hoverInput, the commands of torque-free hover, rotor by rotor)
///   s.t. x_0 = x̂,  x_{k+1} = F(x_k, u_k, θ)                       (RK4 over T_s)
///        lower_k ≤ w_k ≤ upper_k                                    (bounds())
///        row_lower_k ≤ c_k(w_k) ≤ row_upper_k                       (rows())
/// Bounds: thrusts and slack ≥ 0 (k < N); |φ|, |θ| ≤ tilt_max and the terminal window
/// |p − target|∞ ≤ ε·scale on the state of stages k ≥ 1 (stage 0's state is fixed by x̂).
/// General rows, in this order: the soft total-thrust row Σu − s ≤ F_max (k < N), then, on p_k for
/// k ≥ 1, the oriented box |Rᵀ(p − c)| ≤ size/2 − r − wall_margin (3 rows) and one row
/// c_j(p) ≥ lb_j per obstacle (ObstacleConstraint). Infinite bounds are ±infinity().
class StageOcp {
 public:
  static constexpr double infinity() { return std::numeric_limits<double>::infinity(); }

  /// Problem data from a course (geometry inflated by ρ + radius + margin, limits, target).
  StageOcp(const Course& course, const OcpOptions& options);

  /// Sets the horizon: N intervals, the time t0 [s] of node 0, the initial state x̂ and θ.
  void configure(int N, double t0, const State& x0, const Params& theta);
  /// A terminal cost w_T ‖p_N − r‖² toward `r` (OcpOptions::terminal_reference_weight); null:
  /// none (the default). Kept by configure().
  void setTerminalReference(const Eigen::Vector3d* r);
  /// Whether a terminal reference is set.
  bool hasTerminalReference() const { return has_reference_; }

  int horizon() const { return N_; }
  double t0() const { return t0_; }
  double sampleTime() const { return dt_; }
  const State& initialState() const { return x0_; }
  const Params& params() const { return theta_; }
  const OcpOptions& options() const { return opt_; }
  /// The commands of torque-free hover under θ (hoverInput: each rotor's hover thrust over its
  /// effectiveness), the effort's reference.
  const Input& hover() const { return u_hover_; }
  const std::vector<ObstacleConstraint>& obstacleConstraints() const { return obstacles_; }
  /// Whether the terminal window binds node k: t_k ≥ T_t − terminal_margin_steps·T_s and
  /// k ≥ terminal_first_node.
  bool inTerminalWindow(int k) const;
  /// Whether the soft total-thrust limit can bind (total_thrust_max < 4·thrust_max); when it
  /// cannot, its row is unbounded and the slack fixed at 0.
  bool thrustLimitActive() const { return limits_.total_thrust_max < 4.0 * limits_.thrust_max; }

  // Cost.
  /// ℓ_k(w_k); stage N counts only its state.
  double cost(int k, const StageVector& w) const;
  /// ∇ℓ_k and the diagonal of ∇²ℓ_k (the cost is separable).
  void costDerivatives(int k, const StageVector& w, StageVector& gradient,
                       StageVector& hessian_diagonal) const;

  // Dynamics.
  /// F(x_k, u_k, θ).
  State dynamics(const StageVector& w) const;
  /// F for n ≤ kLanes stages at once, one per SIMD lane: F[l] from w[l], l < n (the solvers'
  /// trial points; the value the batched dynamicsDerivatives below gives, bit for bit).
  void dynamics(int n, const StageVector* const w[], State* const F[]) const;
  /// F and ∂F/∂w_k (the slack column is zero).
  State dynamicsJacobian(const StageVector& w, DynamicsJacobian& J) const;
  /// F, ∂F/∂w_k and H += ∇²_w (λᵀF(w)) in one pass (discreteStepDerivatives) for n ≤ kLanes
  /// stages at once, one per SIMD lane (the solvers' evaluations): F[l], J[l] and H[l] from
  /// w[l] and lambda[l], l < n. Per stage about half the time of one pass on doubles with
  /// AVX-512 (8 lanes), 13 % less with SSE2 (2); the same values but for the last bits of sin
  /// and cos.
  void dynamicsDerivatives(int n, const StageVector* const w[], const State* const lambda[],
                           State* const F[], DynamicsJacobian* const J[],
                           StageMatrix* const H[]) const;
  /// H += ∇²_w (λᵀF(w)) (the exact Hessian of the dynamics' Lagrangian term).
  void addDynamicsHessian(const StageVector& w, const State& lambda, StageMatrix& H) const;

  // Bounds and general rows.
  /// lower ≤ w_k ≤ upper (stage N's controls are not variables: their bounds are ±infinity).
  void bounds(int k, StageVector& lower, StageVector& upper) const;
  /// Rows of stage k: thrust (k < N) then box and obstacles (k ≥ 1).
  int rows(int k) const;
  /// Index of stage k's first position row (box, then obstacles): 1 when it has a thrust row.
  int positionRowOffset(int k) const { return k < N_ ? 1 : 0; }
  /// The most rows any stage has (for workspaces).
  int rowCapacity() const { return 1 + 3 + static_cast<int>(obstacles_.size()); }
  void rowBounds(int k, double* lower, double* upper) const;
  /// c_k(w_k) into c (rows(k) entries).
  void rowValues(int k, const StageVector& w, double* c) const;
  /// c_k(w_k) and its Jacobian (the first rows(k) rows of J are written); with `y` and `Hp`,
  /// also Hp = Σ_i y_i ∇²c_{k,i} (rowHessian) from the same obstacle evaluations.
  void rowJacobian(int k, const StageVector& w, double* c, RowJacobian& J,
                   const double* y = nullptr, Eigen::Matrix3d* Hp = nullptr) const;
  /// The same two for some of the obstacle rows: the stage's first obstacleRowOffset(k) rows
  /// (thrust, box), then the rows of the `n` obstacles listed (indices into
  /// obstacleConstraints()), in the list's order; `y` in the same order.
  void rowValues(int k, const StageVector& w, double* c, const int* obstacles, int n) const;
  void rowJacobian(int k, const StageVector& w, double* c, RowJacobian& J, const int* obstacles,
                   int n, const double* y = nullptr, Eigen::Matrix3d* Hp = nullptr) const;
  /// Index of stage k's first obstacle row.
  int obstacleRowOffset(int k) const { return k >= 1 ? positionRowOffset(k) + kBoxRows : rows(k); }
  /// Σ_i y_i ∇²c_{k,i}(w_k), which acts on the position only (obstacle rows).
  Eigen::Matrix3d rowHessian(int k, const StageVector& w, const double* y) const;

  // The position rows alone (the flat NLP puts p_{k+1}'s rows in block k).
  static constexpr int kBoxRows = 3;
  /// Box rows Rᵀ(p − c) into c[0..2], obstacle rows into c[3..].
  void positionRowValues(const Eigen::Vector3d& p, double* c) const;
  const Eigen::Matrix3d& boxRotation() const { return box_R_; }
  const Eigen::Vector3d& boxHalfSize() const { return box_half_; }

 private:
  OcpOptions opt_;
  double dt_;
  double t_window_;  // nodes at or after this time are in the terminal window
  Eigen::Vector3d target_;
  double window_half_;
  Eigen::Matrix3d box_R_;
  Eigen::Vector3d box_c_, box_half_;
  std::vector<ObstacleConstraint> obstacles_;
  std::vector<int> all_obstacles_;  // 0, 1, …: the full rows as a list

  // Box rows, then the rows of the obstacles listed.
  void positionRowValues(const Eigen::Vector3d& p, double* c, const int* obstacles, int n) const;
  VehicleLimits limits_;

  int N_ = 0;
  double t0_ = 0.0;
  State x0_ = State::Zero();
  Params theta_;
  Input u_hover_ = Input::Zero();
  bool has_reference_ = false;
  Eigen::Vector3d reference_ = Eigen::Vector3d::Zero();
};

}  // namespace quadnav
