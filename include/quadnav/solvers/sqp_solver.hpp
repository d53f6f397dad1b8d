#pragma once
// Sequential quadratic programming on the stage-wise problem, and the real-time iteration
// (acados' RTI: one SQP iteration per control step, in a preparation and a feedback phase).
// Each QP is solved by the Riccati interior point of stage_qp.hpp.
#include <memory>
#include <string>

#include "quadnav/ocp/ocp_solver.hpp"
#include "quadnav/solvers/riccati_solver.hpp"
#include "quadnav/solvers/stage_qp.hpp"

namespace quadnav {

/// What RTI's feedback phase does once the measurement is in.
enum class RtiFeedback {
  kSensitivity,  ///< the QP is solved in the preparation phase for the predicted state; the
                 ///< feedback adds its first-order change for the measured one (one Riccati
                 ///< back-substitution with the solution's factorisation)
  kQp,           ///< the whole QP is solved for the measured state (acados' RTI feedback)
};

/// Options of the SQP and RTI solvers (`--sqp key=value`; docs/ocp.md lists them).
struct SqpOptions {
  double tol = 1e-3;              ///< overall scaled KKT error (as RiccatiOptions::tol)
  double constr_viol_tol = 1e-3;  ///< max |defect| and row violation at termination
  double dual_inf_tol = 1e-3;     ///< max |∇L| at termination
  double compl_inf_tol = 1e-3;    ///< max complementarity at termination
  /// The QP interior point's tolerance; 0: for SQP min(1e-6, max(tol/10, E²)) at its error E
  /// (a tighter tol continues the default's path), 1e-5 for RTI (docs/ocp.md).
  double qp_tol = 0.0;
  int qp_max_iterations = 50;  ///< its iteration cap
  /// SQP only: a QP left without a solution (also after convexifying) is solved again in
  /// elastic mode with this weight on its rows' violation (QpOptions::elastic_weight;
  /// `--sqp qp_elastic=W`, 0: the solve fails instead; docs/ocp.md).
  double qp_elastic_weight = 1e4;
  /// RTI (and SQP's warm QPs): their warm slacks start at least qp_warm_step × the last step's
  /// largest |Δp| inside their bounds, between qp_warm_floor / 10 and qp_warm_floor (0:
  /// qp_warm_floor), and every slack–multiplier pair at t·z ≥ qp_warm_floor²
  /// (QpOptions::warm_floor, warm_product).
  double qp_warm_floor = 0.01;
  double qp_warm_step = 0.3;  ///< `--sqp qp_warm_step=S`: S above (docs/ocp.md)
  /// SQP only: the QPs of a warm solve (the closed loop's steps after the first) warm started
  /// as RTI's are, from the multipliers at hand with the floors above (`--sqp warm_qp=on|off`);
  /// a cold solve's QPs start from scratch either way (docs/ocp.md).
  bool warm_qps = true;
  /// Exact: ∇²L, and when the QP is not convex with it (a Riccati factorisation needs a
  /// regularisation), every stage's block projected onto the positive semidefinite cone;
  /// Gauss–Newton: ∇²f only (convex as it is).
  HessianApproximation hessian = HessianApproximation::kExact;
  RtiFeedback rti_feedback = RtiFeedback::kSensitivity;  ///< RTI only
  /// RTI only: the preparation linearises with the θ̂ of this sample's EKF update, so it waits
  /// for the update (false), or with θ̂ from before it, so that it reads nothing of the
  /// measurement (true; `--sqp rti_theta=updated|prior`, docs/ocp.md).
  bool rti_prior_theta = false;
  /// RTI only: after a full solve that later steps continue, one preparation at its solution,
  /// thrown away, so that the first RTI step finds its code and workspaces in the caches
  /// (`--sqp rti_warmup=on|off`, docs/ocp.md).
  bool rti_warm_up = true;
  /// RTI only: its QPs' QpOptions::screen_radius [m], widened to twice the last step's largest
  /// |Δp| (`--sqp rti_screen=R`, 0: every row kept). SQP keeps every row: with an exact
  /// Hessian, which rows are in changes when its QPs need convexifying, and so the path it takes
  /// (docs/ocp.md).
  double rti_screen = 1.0;
  /// RTI only: L · |Δp_k|² added to its QPs' objective at every stage (`--sqp rti_damping=L`,
  /// 0: none), a Levenberg–Marquardt term on the positions, which have no curvature in the
  /// Gauss–Newton Hessian: without it the flyover's plan swung ±1.5 m from step to step. A step
  /// of 0 is unchanged by it, so RTI's fixed points are too (docs/ocp.md).
  double rti_damping = 10.0;
  /// RTI only: a step whose plan violates the constraints (dynamics, bounds, rows) by more than
  /// this is not applied: the interior point's warm solve from the same start replaces it, as
  /// the Riccati solver's step (solver status "rti_infeasible+…"; `--sqp rti_max_violation=V`,
  /// 0: never). RTI's plans stay within 0.025 on the bundled courses and single steps of random
  /// ones reach 0.14; on a course timed near full thrust they were 0.3–3.3 off and the vehicle
  /// tumbled into an obstacle (docs/ocp.md, "RTI far from feasible").
  double rti_max_violation = 0.5;
};

/// Parses "key=value" (as given to --sqp) into `options`; throws std::invalid_argument naming
/// the key or the value.
void setSqpOption(SqpOptions& options, const std::string& text);

/// What the last solve did, beyond SolveResult (acados' statistics).
struct SqpStatistics {
  int qp_iterations = 0;  ///< interior-point iterations of all its QPs
  int qp_failures = 0;    ///< QPs that ended without a solution
  int convexified = 0;    ///< QPs solved again with the projected Hessian
  int elastic = 0;        ///< QPs solved again in elastic mode (SqpOptions::qp_elastic_weight)
  int line_search_trials = 0;
  double prepare_s = 0.0;   ///< RTI: linearisation and QP set-up (before the measurement)
  double feedback_s = 0.0;  ///< RTI: the QP with the measured state, and the step
};

/// SQP to convergence (`--solver sqp`): QPs by the Riccati interior point, an ℓ1 merit function
/// with a backtracking (Armijo) line search, the same tolerances, caps and statuses as the
/// interior points.
class SqpSolver : public OcpSolver {
 public:
  explicit SqpSolver(SqpOptions options = {});
  ~SqpSolver() override;
  std::string name() const override { return "sqp"; }
  void reserve(const MultipleShootingProblem& problem) override;
  SolveResult solveOcp(const MultipleShootingProblem& problem, const PrimalDual& start,
                       const SolveRequest& request) override;
  const SqpStatistics& statistics() const { return stats_; }

 private:
  struct Workspace;
  SqpOptions options_;
  SqpStatistics stats_;
  std::unique_ptr<Workspace> ws_;
};

/// The real-time iteration (`--solver rti`). A cold solve (the first step, or after reset) is
/// the Riccati interior point to convergence; a warm one is a single full SQP step from the
/// shifted previous solution: prepare() linearises at that guess — its stage 0 included, so it
/// needs no measurement — and builds the QP (and with RtiFeedback::kSensitivity solves it for
/// the predicted state x_0 of the guess); feedback() brings in the measured x̂ and takes the
/// step. A warm step whose QP is solved returns kSuccess ("rti_step"), unless its plan is further
/// from feasible than SqpOptions::rti_max_violation (then the interior point's warm solve
/// replaces it); one whose QP fails returns kFailure, and the loop treats it as any failed
/// solve. SolveResult::prepare_time_s holds the time outside the feedback phase (preparation,
/// and the bookkeeping after the step).
class RtiSolver : public OcpSolver {
 public:
  /// `options` for the RTI steps, `first` for the full solves (its own Hessian option).
  explicit RtiSolver(SqpOptions options = {}, RiccatiOptions first = {});
  ~RtiSolver() override;
  std::string name() const override { return "rti"; }
  bool preparesBeforeMeasurement() const override { return options_.rti_prior_theta; }
  /// The full solve's workspaces and the RTI steps' (linearisation, QP).
  void reserve(const MultipleShootingProblem& problem) override;
  /// prepare() then feedback() when `request` is warm (with duals); the full solve otherwise,
  /// and the interior point's warm solve when the last full solve stopped at its cap further
  /// from feasible than SqpOptions::rti_max_violation (it continues that solve, as the Riccati
  /// solver's step would).
  SolveResult solveOcp(const MultipleShootingProblem& problem, const PrimalDual& start,
                       const SolveRequest& request) override;
  /// Linearises `problem` at `start` and builds the QP (does not read problem's x̂).
  void prepare(const MultipleShootingProblem& problem, const PrimalDual& start);
  /// Solves the prepared QP for the state x̂ of `problem` and takes the full step.
  SolveResult feedback(const MultipleShootingProblem& problem);
  const SqpStatistics& statistics() const { return stats_; }

 private:
  struct Workspace;
  SqpOptions options_;
  // Whether r violates the constraints by more than rti_max_violation (when that is on).
  bool beyondMaxViolation(const SolveResult& r) const;
  // The interior point's solve; remembers whether it stopped unconverged beyond the bound, so
  // that the next step continues it.
  SolveResult fullSolve(const MultipleShootingProblem& problem, const PrimalDual& start,
                        const SolveRequest& request);
  RiccatiSolver first_;
  bool full_unfinished_ = false;  // the last full solve stopped at its cap, far from feasible
  SqpStatistics stats_;
  std::unique_ptr<Workspace> ws_;
};

}  // namespace quadnav
