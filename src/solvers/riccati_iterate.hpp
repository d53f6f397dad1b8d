#pragma once
// The iterate of the Riccati interior point, stage by stage, and what is computed at it
// (private to src/solvers/). Allocated once per horizon length and row count.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "quadnav/ocp/stage_ocp.hpp"
#include "quadnav/solvers/nlp.hpp"
#include "quadnav/solvers/riccati_recursion.hpp"
#include "quadnav/solvers/riccati_solver.hpp"
#include "quadnav/solvers/stage_pool.hpp"
#include "quadnav/solvers/stage_qp.hpp"

namespace quadnav::riccati {

/// Errors of the current iterate (IPOPT's definitions, unscaled unless named).
struct Errors {
  double primal = 0.0;    ///< max |F − x⁺|, |c − s|
  double dual = 0.0;      ///< max |∇_w L|, |∇_s L|
  double compl0 = 0.0;    ///< max complementarity
  double complMu = 0.0;   ///< max |complementarity − μ|
  double scaled0 = 0.0;   ///< IPOPT's overall error E_0 (dual and compl. scaled by s_d, s_c)
  double scaledMu = 0.0;  ///< E_μ
};

/// One stage k: variables w = (x, v) with bounds, general rows c(w) = s with slack bounds,
/// the multipliers (λ of the dynamics into k, y of the rows, z of the bounds, v of the slacks).
/// The fixed-size blocks start at zero (constructing a stage touches its memory).
struct Stage {
  StageVector w = StageVector::Zero(), lo = StageVector::Zero(), hi = StageVector::Zero();
  std::array<bool, kNw> has_lo{}, has_hi{}, fixed{}, free{};       // free: a variable of the solver
  StageVector zl = StageVector::Zero(), zu = StageVector::Zero();  // 0 where there is no bound
  State lambda = State::Zero();                                    // dynamics into stage k
  int m = 0;                                                       // rows
  int pos_rows = 0;  // rows from this one on act on the position w[0..2] alone
  // The obstacles whose rows the stage carries (rows obstacle_row, obstacle_row + 1, …, in this
  // order), and with Iterate::setScreen those left out, each with a lower bound on the distance
  // from p0 (the position where they were screened) to its bound.
  int obstacle_row = 0;
  std::vector<int> kept, left;
  std::vector<double> left_distance;
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
  Eigen::VectorXd c, rl, ru, s, y, vl, vu;
  std::vector<char> row_lo, row_hi;
  RowJacobian C;
  // Derivatives at w.
  State F = State::Zero();                        // F(w) (k < N)
  DynamicsJacobian J = DynamicsJacobian::Zero();  // ∂F/∂w
  StageVector grad = StageVector::Zero(), hdiag = StageVector::Zero();
  StageMatrix Hl = StageMatrix::Zero();  // ∇²L without barrier terms
  // Step.
  StageVector dzl = StageVector::Zero(), dzu = StageVector::Zero();
  Eigen::VectorXd ds, dy, dvl, dvu;
  State dlambda = State::Zero();
  // Line-search trial, and its defect F(w_t) − x_t⁺ (k < N).
  StageVector w_t = StageVector::Zero();
  Eigen::VectorXd s_t, c_t;
  State defect_t = State::Zero();
  // A second-order correction's constraint values: the dynamics' and the rows' (c − s).
  State soc_b = State::Zero();
  Eigen::VectorXd soc_r;
  bool finite = true;  // evaluate(): every value finite
  // This stage's share of a loop's sums and extrema (the loops over the stages run in parallel;
  // the shares are combined in stage order, the same for any thread count).
  struct Part {
    Errors errors;
    double sum[3] = {0.0, 0.0, 0.0};
    int count[2] = {0, 0};
  };
  mutable Part part;
};

class Iterate {
 public:
  /// Sizes every stage for N intervals and `rows` rows per stage (no allocation when smaller).
  void reserve(int N, int rows);
  /// Runs the loops over the stages on `pool` (null: on the caller's thread); results are the
  /// same, bit for bit. The pool outlives the iterate's use of it.
  void setPool(StagePool* pool) { pool_ = pool; }
  /// With the reset, evaluate() and trial() move the slack of a one-sided row to the row's value
  /// where that lowers |c − s| and the barrier term both (RiccatiOptions::slack_reset; off until
  /// set).
  void setSlackReset(bool on) { reset_ = on; }
  /// With a radius R > 0, initialise() leaves out each obstacle row whose distance to its bound
  /// is more than R (by the lower bound (c − lb)/‖∇c‖, which holds for the convex c), and
  /// admitRows() puts rows back that the position, or a step from it, could come near; 0 (the
  /// default): every row.
  void setScreen(double radius) { screen_ = radius; }
  /// The starting point from `start` (flat layout): x_0 = x̂ (or the start's own x_0 with
  /// `start_x0`, where RTI's preparation linearises), pushed into bounds, slacks from c.
  void initialise(const StageOcp& ocp, const PrimalDual& start, bool warm, double push, double mu,
                  bool start_x0 = false);
  /// IPOPT's least-squares multipliers of a cold start (after evaluate()): λ of the dynamics and
  /// y of the rows minimising the norm of the Lagrangian's gradient (in w and in the slacks),
  /// the bound multipliers as they are; by one Riccati solve. Kept as they were when the
  /// largest exceeds `max_abs` (false).
  bool leastSquaresMultipliers(std::vector<RiccatiStage>& kkt, double max_abs);
  /// Moves the point (after initialise()) along `step` on stages 0..n−1 — w and λ by the
  /// largest α ≤ 1 that keeps w a fraction 0.99 inside its bounds — and sets the rows' slacks
  /// from their new values as initialise() does (pushed `push` inside). Returns α.
  double predict(const StageOcp& ocp, const std::vector<RiccatiStep>& step, int n, double push);
  /// A cold start at the current point: the variables and slacks pushed `push` inside their
  /// bounds as initialise() pushes them, λ and y zero, each bound's and slack's multiplier μ
  /// over its distance (the rows kept and left out stay). Call evaluate() after it.
  void restartCold(const StageOcp& ocp, double mu, double push);
  /// Puts back the rows left out (setScreen) that the step to w + αΔw could bring within
  /// `margin`·R of their bounds (α = 0: the point as it is): their slacks from their values
  /// pushed `push` inside, multipliers centred on μ. Returns how many.
  int admitRows(const StageOcp& ocp, double alpha, const std::vector<RiccatiStage>& kkt, double mu,
                double push, double margin);
  /// Rows left out at the moment, over the stages.
  int rowsLeftOut() const;
  /// Values, gradients, Jacobians and (per `hessian`) second derivatives at the iterate.
  /// False when a value is not finite.
  bool evaluate(const StageOcp& ocp, HessianApproximation hessian);
  Errors errors(double mu) const;
  /// Fills the KKT stages with the condensed Hessian and gradient of the barrier problem (μ).
  void condense(double mu, std::vector<RiccatiStage>& kkt) const;
  /// The same for the gradient alone (the Hessian, and a factorisation of it, stay): the
  /// right-hand side for another μ.
  void condenseGradient(double mu, std::vector<RiccatiStage>& kkt) const;
  /// Recovers the slack and multiplier steps from the Riccati solution.
  void recoverStep(double mu, const std::vector<RiccatiStage>& kkt);
  /// Largest α ≤ 1 keeping primal (or dual) variables a fraction τ inside their bounds.
  double maxPrimalStep(double tau, const std::vector<RiccatiStage>& kkt) const;
  double maxDualStep(double tau) const;
  /// Mean complementarity (bound or row distance × its multiplier) after primal and dual steps
  /// of lengths alpha_pr and alpha_du along the current step; 0 when there is no bound.
  double meanComplementarity(double alpha_pr, double alpha_du,
                             const std::vector<RiccatiStage>& kkt) const;
  /// θ (ℓ1 infeasibility) and φ (barrier objective) of the trial point w + αΔw, s + αΔs (its
  /// slacks reset as evaluate() resets them, when the reset is on); false when not finite.
  bool trial(const StageOcp& ocp, double alpha, double mu, const std::vector<RiccatiStage>& kkt,
             double& theta, double& phi);
  /// θ and φ at the current point (after evaluate()).
  void measures(double mu, double& theta, double& phi) const;
  /// ∇φᵀΔ along the step.
  double barrierSlope(double mu, const std::vector<RiccatiStage>& kkt) const;
  /// IPOPT's second-order correction after the trial at α was rejected: the constraint values
  /// α·c(w) + c(w_t) of the current point and that trial (`first`), or α·c_soc + c(w_t) of the
  /// last correction and its trial; from then on condenseGradient() and recoverStep() take them
  /// in place of c(w), and the stages' b too, until endCorrection().
  void correct(double alpha, bool first, std::vector<RiccatiStage>& kkt);
  void endCorrection() { soc_ = false; }
  /// Takes the step (primal and λ, y with α, bound multipliers with α_z) and applies IPOPT's
  /// κ_Σ safeguard.
  void accept(double alpha, double alpha_z, double mu, const std::vector<RiccatiStage>& kkt);
  /// The iterate in the flat layout of MultipleShootingProblem (IPOPT's multiplier signs).
  PrimalDual flat(const StageOcp& ocp) const;
  /// A solve's result at the iterate: flat point, objective, violation on the flat problem;
  /// a non-finite point is a failure whatever `status` says.
  SolveResult result(const MultipleShootingProblem& problem, SolveStatus status, const char* word,
                     int iterations) const;
  double objective(const StageOcp& ocp) const;
  /// max |Δw| / (1 + |w|): a step this small is taken without line search.
  double relativeStepSize(const std::vector<RiccatiStage>& kkt) const;
  int horizon() const { return N_; }
  /// x_0 of the iterate (x̂, or the start's with initialise(…, start_x0)).
  State firstState() const { return st_[0].w.head<kNx>(); }
  /// x_k of the iterate.
  State stateAt(int k) const { return st_[k].w.head<kNx>(); }

  // The SQP's view of the iterate (riccati_iterate_sqp.cpp): no barrier, slacks at the rows'
  // values.
  /// s = c clipped into the row bounds (after evaluate()).
  void clipSlacks();
  /// The QP of the step at the iterate: Hessian (per stage projected onto the positive
  /// semidefinite cone when `project`), gradient, linearised dynamics, bounds and rows, and the
  /// iterate's multipliers as the QP's warm start; `position_damping` · I added to the
  /// positions' block (a Levenberg–Marquardt term on Δp; RTI's, 0 for SQP).
  void buildQp(std::vector<QpStage>& qp, bool project, double position_damping = 0.0) const;
  /// w += αΔw (into the bounds), the multipliers moved a fraction α to the QP's.
  void applyQpStep(double alpha, const std::vector<QpStage>& qp);
  /// ℓ1 infeasibility θ (defects and row violations) and objective f at w + αΔw, or at the
  /// iterate itself for α = 0 (after evaluate()); false when not finite.
  bool merit(const StageOcp& ocp, double alpha, const std::vector<QpStage>& qp, double& theta,
             double& f);
  /// ∇fᵀΔw.
  double costSlope(const std::vector<QpStage>& qp) const;

 private:
  template <bool kWithHessian>
  void condenseImpl(double mu, std::vector<RiccatiStage>& kkt) const;
  template <class F>
  void eachStage(F&& f) const {
    if (pool_) {
      pool_->forEach(N_ + 1, f);
    } else {
      for (int k = 0; k <= N_; ++k) f(k);
    }
  }
  // f(k0, k1) for groups [k0, k1) of at most kLanes stages, each within one thread's chunk of
  // eachStage (so that a stage's data stay with that thread), on the pool's threads when there
  // is one.
  template <class F>
  void eachGroup(F&& f) const {
    auto groups = [&](int begin, int end) {
      for (int k0 = begin; k0 < end; k0 += kLanes) f(k0, std::min(k0 + kLanes, end));
    };
    if (pool_) {
      pool_->forEachChunk(N_ + 1, groups);
    } else {
      groups(0, N_ + 1);
    }
  }
  // defect_t of stages [k0, k1) (at most kLanes) set to F(w_t), in one SIMD pass.
  void trialDynamics(const StageOcp& ocp, int k0, int k1);
  // θ and φ from the stages' shares of measures() or trial().
  void sumMeasures(double& theta, double& phi) const;
  // Stage k's rows at its w, and their slacks from them pushed `push` inside their bounds.
  void slacksFromRows(const StageOcp& ocp, int k, double push);

  std::vector<Stage> st_;
  mutable ViolationScratch violation_;  // result()'s
  int N_ = 0;
  int rows_ = -1;
  StagePool* pool_ = nullptr;
  bool reset_ = false;
  bool soc_ = false;  // correct(): constraint values of the second-order correction
  double screen_ = 0.0;
};

}  // namespace quadnav::riccati
