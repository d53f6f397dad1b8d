#pragma once
// A primal–dual interior-point method for the stage-wise problem (StageOcp) whose Newton steps are
// solved by a Riccati recursion over the stages, with per-stage inertia detection (IPOPT's
// algorithm — filter line search, monotone barrier, inertia correction — on fatrop's structure).
#include <memory>
#include <string>
#include <utility>

#include "quadnav/ocp/ocp_solver.hpp"

namespace quadnav {

enum class HessianApproximation {
  kExact,        ///< ∇²f + λᵀ∇²F + Σ y ∇²c (exact second derivatives)
  kGaussNewton,  ///< ∇²f only (the cost is a sum of squares plus linear terms): no curvature of
                 ///< the dynamics or the obstacle rows
};

/// Which solves an option acts in: none, all, or those that control steps follow
/// (SolveRequest::steps_follow), not the open-loop solve alone.
enum class Scope {
  kOff,
  kOn,
  kInLoop,  ///< in solves that control steps follow (SolveRequest::steps_follow)
  kAlone,   ///< in the others (`quadnav solve`, a solve of its own)
};

/// How a cold solve lowers the barrier parameter μ (docs/ocp.md). Warm solves keep the monotone
/// rule: they start near their answer, at a small μ.
enum class MuStrategy {
  kMonotone,  ///< IPOPT's monotone rule alone: μ falls once the barrier problem is solved to 10 μ
  kProbing,   ///< and Mehrotra's probing: where no inertia correction was needed, μ falls to
              ///< σ μ_avg with σ = (μ_aff / μ_avg)³ from the affine step (never rises)
  kInLoop,    ///< probing in cold solves that control steps follow (steps_follow), not alone
};

/// Options of the Riccati interior point; the names and defaults follow IPOPT's where they mean
/// the same (docs/ocp.md lists them).
struct RiccatiOptions {
  double tol = 1e-3;              ///< overall scaled optimality error (IPOPT's tol)
  double constr_viol_tol = 1e-3;  ///< max |defect| and |c − s| at termination
  double dual_inf_tol = 1e-3;     ///< max |∇L| at termination
  double compl_inf_tol = 1e-3;    ///< max complementarity at termination
  double acceptable_tol = 1e-2;   ///< "acceptable" when met acceptable_iter times in a row
  int acceptable_iter = 5;        ///< 0 disables the acceptable exit
  double mu_init = 0.1;           ///< barrier parameter of a cold start
  double warm_mu_init = 1e-4;     ///< barrier parameter of a warm start
  double bound_push = 1e-2;       ///< initial point pushed this far inside its bounds (cold)
  double warm_bound_push = 1e-6;  ///< the same for warm starts (and the multipliers' floor)
  /// IPOPT's least-squares multipliers at a cold start (docs/ocp.md): λ and the rows' y that
  /// minimise the Lagrangian's gradient, kept unless one exceeds constr_mult_init_max
  /// (`constr_mult_init=alone|on|off`; alone by default: in the loop's cold solves they
  /// cost iterations).
  Scope constr_mult_init = Scope::kAlone;
  double constr_mult_init_max = 1000;
  /// Second-order corrections at most per line search (IPOPT's max_soc; 0, the default:
  /// none): after the full step is rejected with no lower infeasibility, the step is
  /// corrected for the constraints' curvature. Only in solves that leave no obstacle row out.
  int max_soc = 0;
  /// When the line search fails and IPOPT's soft restoration step does not help either, the
  /// solve starts cold again from the point it reached (pushed inside its bounds; λ, y zero; the
  /// bounds' and slacks' multipliers μ/d), at most this many times per solve; then it ends with
  /// `line_search_failed` (`cold_restarts=R`; 0: at once).
  int cold_restarts = 2;
  /// A warm start whose primal infeasibility (max |defect|, |c − s|) is above this is solved
  /// cold from its primal point (SolveResult::restarted_cold); 1e20: never.
  double warm_max_infeasibility = 0.3;
  /// A shifted warm start (SolveRequest::shifted) moved along the previous solve's
  /// sensitivity to the state at its stage 1: the Riccati gains of its last Newton step applied
  /// to x̂ − x_1 (the tangential predictor), within the bounds (`warm_predictor=on|off`).
  bool warm_predictor = true;
  /// The predictor only where max |x̂ − x_1| (the state's units: m, rad, m/s, rad/s) is at
  /// most this; a larger departure starts from the shifted point as it is.
  double predictor_radius = 0.03;
  /// Whether obstacle rows far from their bounds are left out of a solve (docs/ocp.md): those
  /// farther than screen_radius at the start (by (c − lb)/‖∇c‖, a lower bound on the distance),
  /// each put back once the position comes within half of that or a step could bring it within
  /// a quarter (`screen=loop|on|off`; in the loop only by default: the rows left out change a cold
  /// solve's central path, and with it which local optimum it reaches).
  Scope screen = Scope::kInLoop;
  double screen_radius = 1.0;  ///< [m] (`screen_radius=R`)
  /// Where the solver moves a one-sided row's slack to the row's value c (docs/ocp.md): where
  /// c satisfies the row by more than the slack says, which lowers both the infeasibility and
  /// the barrier term (`slack_reset=loop|on|off`).
  Scope slack_reset = Scope::kInLoop;
  MuStrategy mu_strategy = MuStrategy::kInLoop;  ///< `mu_strategy=loop|probing|monotone`
  /// Threads (1–64) of the loops over the stages: derivatives, trials, condensing, errors; the
  /// Riccati sweeps relay from thread to thread. Results do not depend on it, bit for bit.
  int threads = 1;
  HessianApproximation hessian = HessianApproximation::kExact;
};

/// Parses "key=value" (as given to --riccati) into `options`; throws std::invalid_argument
/// naming the key or the value.
void setRiccatiOption(RiccatiOptions& options, const std::string& text);

/// Iteration counts and times of the last solve, beyond SolveResult.
struct RiccatiStatistics {
  int inertia_corrections = 0;  ///< Riccati sweeps redone with a larger regularisation
  int line_search_trials = 0;
  int soft_restorations = 0;  ///< steps taken because they reduced the KKT error (no line search)
  double initial_mu = 0.0;    ///< barrier parameter the solve started at
  double final_mu = 0.0;
  int probing_steps = 0;   ///< iterations whose μ Mehrotra's probing lowered
  bool predicted = false;  ///< whether the solve started from the predicted warm start
  int rows_left_out = 0;   ///< obstacle rows left out at the start (RiccatiOptions::screen)
  int rows_admitted = 0;   ///< of them, put back during the solve
  int second_order_corrections = 0;  ///< corrected steps tried (RiccatiOptions::max_soc)
  int cold_restarts = 0;             ///< cold restarts after a failed line search
};

class RiccatiSolver : public OcpSolver {
 public:
  explicit RiccatiSolver(RiccatiOptions options = {});
  ~RiccatiSolver() override;
  std::string name() const override { return "riccati"; }
  void reserve(const MultipleShootingProblem& problem) override;
  /// Workspaces are allocated by reserve(), or on the first solve of a horizon at least this
  /// long, and reused.
  SolveResult solveOcp(const MultipleShootingProblem& problem, const PrimalDual& start,
                       const SolveRequest& request) override;
  const RiccatiOptions& options() const { return options_; }
  const RiccatiStatistics& statistics() const { return stats_; }

 private:
  struct Workspace;
  RiccatiOptions options_;
  RiccatiStatistics stats_;
  std::unique_ptr<Workspace> ws_;
};

}  // namespace quadnav
