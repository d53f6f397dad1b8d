#pragma once
// The optimal control problem of one NMPC step, by multiple shooting: the stage-wise problem
// (StageOcp) and its flat view as a SparseNlp for general NLP solvers (IPOPT).
#include <Eigen/Core>
#include <vector>

#include "quadnav/course/course.hpp"
#include "quadnav/model/trajectory.hpp"
#include "quadnav/ocp/stage_ocp.hpp"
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
/// The terms are StageOcp's; this class adds the conventions of a flat NLP: x_0 fixed by equal
/// bounds, 1e20 for "no bound", the slacks fixed at 0 when the thrust limit cannot bind, and the
/// rows on p_{k+1} (stage k+1's position rows) stored in block k.
///
/// Decision vector (one argument order, stage-wise):
///   z = [ x_0 u_0 s_0 | x_1 u_1 s_1 | … | x_{N−1} u_{N−1} s_{N−1} | x_N ],  17N + 12 entries;
///   stage k starts at 17k. Constraints are stage-wise too: stage k's 16 + M rows start at
///   k(16 + M) in the order defect, thrust, box, obstacles.
/// The Jacobian and the Hessian of the Lagrangian are exact (forward-mode AD of the model,
/// analytic obstacle derivatives) with a pattern fixed by this structure.
class MultipleShootingProblem : public SparseNlp {
 public:
  static constexpr int kStage = kNw;  ///< variables per stage

  /// Problem data from a course (geometry inflated by ρ + radius + margin, limits, target).
  MultipleShootingProblem(const Course& course, const OcpOptions& options);

  /// Sets the horizon: N intervals, the time t0 [s] of node 0 since the start of the course,
  /// the fixed initial state and the model parameters θ.
  void configure(int N, double t0, const State& x0, const Params& theta);
  /// StageOcp::setTerminalReference.
  void setTerminalReference(const Eigen::Vector3d* r) { stages_.setTerminalReference(r); }

  /// The stage-wise description of the same problem.
  const StageOcp& stages() const { return stages_; }
  int horizon() const { return stages_.horizon(); }
  double t0() const { return stages_.t0(); }
  double sampleTime() const { return stages_.sampleTime(); }
  const Params& params() const { return stages_.params(); }
  const OcpOptions& options() const { return stages_.options(); }
  const std::vector<ObstacleConstraint>& obstacleConstraints() const {
    return stages_.obstacleConstraints();
  }
  /// Whether the terminal window binds node k (see StageOcp).
  bool inTerminalWindow(int k) const { return stages_.inTerminalWindow(k); }
  /// Whether the soft total-thrust limit can bind (see StageOcp).
  bool thrustLimitActive() const { return stages_.thrustLimitActive(); }
  /// The torque-free hover commands of θ (StageOcp::hover).
  const Input& hover() const { return stages_.hover(); }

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
  int rowsPerStage() const { return kNx + stages_.rowCapacity(); }
  int jacobianPerStage() const;
  int hessianPerStage() const;

  StageOcp stages_;
  double total_thrust_max_;
  // One stage's rows, sized at construction, so evaluations do not allocate (not thread-safe,
  // like the solvers that call them).
  struct Scratch {
    std::vector<double> row_lower, row_upper, values, multipliers;
    RowJacobian jacobian;
  };
  mutable Scratch scratch_;
};

}  // namespace quadnav
