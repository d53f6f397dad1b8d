#pragma once
// A convex QP with the stage structure of the multiple-shooting problem, and a primal–dual
// interior point for it (Mehrotra's predictor–corrector, HPIPM's scheme) whose Newton steps are
// the Riccati recursion of riccati_recursion.hpp: the QP core of the SQP and RTI solvers.
#include <Eigen/Core>
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "quadnav/ocp/stage_ocp.hpp"
#include "quadnav/solvers/riccati_recursion.hpp"

namespace quadnav {

/// Stage k of  min Σ_k ½ Δw_kᵀ H_k Δw_k + g_kᵀ Δw_k
///             s.t. Δx_0 = dx0,  Δx_{k+1} = J_k Δw_k + b_k,
///                  lo_k ≤ Δw_k ≤ hi_k,  rl_k ≤ C_k Δw_k ≤ ru_k.
/// Entries that are not variables (free = false) stay 0; infinite bounds are none.
/// (The blocks start at zero: constructing a stage touches its memory, see OcpSolver::reserve.)
struct QpStage {
  StageMatrix H = StageMatrix::Zero();  ///< symmetric, positive semidefinite on the free entries
  StageVector g = StageVector::Zero();
  DynamicsJacobian J = DynamicsJacobian::Zero();  ///< k < N
  State b = State::Zero();                        ///< k < N
  StageVector lo = StageVector::Zero(), hi = StageVector::Zero();
  std::array<bool, kNw> free{};
  int m = 0;  ///< rows (C, rl, ru, yl, yu may hold more: only the first m count)
  RowJacobian C;
  Eigen::VectorXd rl, ru;
  // Solution: the step, the dynamics multiplier into stage k, and the inequality multipliers
  // (≥ 0) of the lower and upper bounds and rows.
  StageVector dw = StageVector::Zero();
  State lambda = State::Zero();
  StageVector zl = StageVector::Zero(), zu = StageVector::Zero();
  Eigen::VectorXd yl, yu;
};

struct QpOptions {
  double tol = 1e-8;        ///< max residual of stationarity, equalities and every t_i z_i
  int max_iterations = 50;  ///< interior-point iterations
  bool warm = false;        ///< start from the multipliers already in the stages (RTI)
  /// Warm slacks are raised to at least this: at 1e-4 the first steps of a QP whose
  /// linearisation had moved were blocked at the boundary (30–45 iterations instead of 8–16 in
  /// RTI on the flyover; docs/ocp.md).
  double warm_floor = 0.1;
  /// Warm multipliers are raised to at least this over their slack: every pair starts with
  /// t·z ≥ warm_product, a multiplier far from its bound small, one near it large.
  double warm_product = 0.01;
  /// Slacks and multipliers step each to their own boundary (HPIPM's split step; RTI's QPs),
  /// not all by the shorter of the two (SQP's, whose path to its optimum it would change).
  bool split_step = false;
  /// Rows on the position alone (box, obstacles) that Δp would have to move more than this
  /// [m] to reach, in their linearisation, are left out of the iterations; any of them the
  /// answer violates is put back and the QP solved again, so that the answer is the whole QP's
  /// (its left-out rows hold, with multipliers 0). 0: none left out.
  double screen_radius = 0.0;
  /// After this many iterations without a new lowest residual, the rest of the solve takes
  /// centred Newton steps without Mehrotra's corrector, which can cycle (RTI's QPs: 4;
  /// docs/ocp.md). 0: the corrector throughout (SQP's, whose path to its optimum it would change).
  int stall_iterations = 0;
  /// The same as soon as the residual exceeds this multiple of its lowest (RTI's QPs: 100; 0:
  /// never).
  double stall_growth = 0.0;
  /// Elastic mode (SNOPT's): when > 0, every general and position row may be violated by an
  /// elastic variable e ≥ 0 of cost elastic_weight · e, so that a QP whose linearised rows
  /// cannot all hold still has a solution (the least weighted ℓ1 violation, the objective
  /// beside it); its row multipliers are then at most the weight. Bounds stay hard. Cold
  /// solves only. 0: off (docs/ocp.md).
  double elastic_weight = 0.0;
};

enum class QpStatus { kSolved, kIterationCap, kFailure };

struct QpResult {
  QpStatus status = QpStatus::kFailure;
  int iterations = 0;
  double residual = 0.0;           ///< the largest KKT residual at the returned point
  int regularisations = 0;         ///< Riccati sweeps redone with δ·I added
  bool last_regularised = false;   ///< the last factorisation needed δ > 0: the QP may not be
                                   ///< convex at the returned point
  int screened = 0;                ///< rows left out at the last solve (QpOptions::screen_radius)
  int resolves = 0;                ///< solves redone with violated rows put back (iterations
                                   ///< counts all of them)
  int corrector_dropped = 0;       ///< solves that went on without Mehrotra's corrector after
                                   ///< their residual stalled or grew (QpOptions::stall_*)
  double elastic_violation = 0.0;  ///< elastic mode: the sum of the elastic variables at the end
};

/// Solves the QP of stages[0..N]. Workspaces are kept for the next solve of the same size.
class StageQpSolver {
 public:
  /// Sizes the workspaces for N intervals and `rows` rows per stage.
  void reserve(int N, int rows);
  QpResult solve(std::vector<QpStage>& stages, int N, const State& dx0, const QpOptions& options);
  /// Factorises the Newton system at the solution of the last solve() (for sensitivity()).
  /// False when a stage's reduced Hessian is not positive definite there.
  bool factoriseAtSolution(const std::vector<QpStage>& stages, int N);
  /// The first-order change of that solution when Δx_0 moves by dx0 (the tangential predictor,
  /// with the barrier terms of the solution holding the active set): added to dw, λ and the
  /// inequality multipliers (kept ≥ 0). O(N·n²): no factorisation.
  void sensitivity(std::vector<QpStage>& stages, int N, const State& dx0);

  /// The non-zero columns of each row of a stage's C (rows touch few of the 17 entries).
  struct RowPattern {
    std::vector<std::array<int, kNw>> cols;
    std::vector<int> count;
    void find(const QpStage& s);
  };

 private:
  // One stage's inequalities as sides of a_jᵀΔw: the bounded variables first (a_j a unit
  // vector), then the general rows, then the rows on the position alone (a dense m×3 block:
  // the box and obstacle rows). Each side is a lower (a_jᵀΔw − t_l = e_l) and an upper
  // (e_u − a_jᵀΔw − t_u = 0) one; a side that does not exist has on = 0, t = 1, z = 0 and
  // every residual and step 0, so one vectorised expression serves all of them. In elastic
  // mode a row's side holds an elastic variable s ≥ 0 too (a_jᵀΔw − t_l + s_l = e_l), whose
  // multiplier ρ − z is eliminated; soft = 1 on those sides, 0 elsewhere (s = 0).
  struct Ineq {
    int nb = 0, mg = 0, mp = 0;                   // bounded variables, general rows, position rows
    int n_sides = 0;                              // the sides that exist
    int n_soft = 0;                               // of them, those with an elastic variable
    std::array<int, kNw> var{};                   // bounded variable j -> its index in Δw
    std::vector<int> row;                         // general then position rows -> the stage's row
    Eigen::Matrix<double, Eigen::Dynamic, 3> Cp;  // the position rows' C on p
    RowPattern nz;                                // of the stage's rows
    Eigen::ArrayXd lon, uon, el, eu, tl, zl, tu, zu, rpl, rpu;
    Eigen::ArrayXd dtl, dzl, dtu, dzu, atl, azl, atu, azu;  // step, affine step
    Eigen::ArrayXd il, iu, jl, ju;  // 1/t and 1/z (0 where missing), formed once per iteration
    Eigen::ArrayXd av, w;           // a_jᵀv, side weights (scratch)
    Eigen::ArrayXd soft, sl, su, dsl, dsu, asl, asu, wl, wu;  // elastic mode (wl, wu: weights)
    std::vector<int> dropped;  // rows left out (QpOptions::screen_radius)
    std::vector<char> keep;    // rows never to leave out again in this solve
    int size() const { return nb + mg + mp; }
  };
  void start(std::vector<QpStage>& st, int N, const State& dx0, const QpOptions& o);
  // The interior-point iterations from start(); false when they stopped at a failed
  // regularisation (the stages' multipliers are then left as they were).
  bool iterate(std::vector<QpStage>& st, int N, const State& dx0, const QpOptions& o,
               QpResult& out);
  // Marks the left-out rows that the step violates by more than tol to be kept; true if any.
  bool violatesDropped(const std::vector<QpStage>& st, int N, double tol);
  void condenseHessian(const std::vector<QpStage>& st, int N);
  void condenseGradient(const std::vector<QpStage>& st, int N, double sigma_mu, bool corrector);
  void recover(const std::vector<QpStage>& st, int N, bool affine, double sigma_mu,
               bool corrector = true);
  // Elastic mode: each side's Q of its Newton step into dsl/dsu, and the step from Q.
  void elasticTerms(Ineq& q, int n, double sigma_mu, bool corrector);
  void recoverElastic(Ineq& q, int n, bool affine, double sigma_mu, bool corrector);
  // The largest steps of the slacks and of the multipliers to their boundary (may exceed 1).
  std::pair<double, double> maxSteps(int N, bool affine) const;
  // The largest KKT residual, and μ; leaves H Δw + g in hg_ and the dynamics residuals in kkt_'s b.
  double residuals(const std::vector<QpStage>& st, int N, const State& dx0, double& mu);
  std::vector<Ineq> in_;
  std::vector<RiccatiStage> kkt_;
  std::vector<StageVector> rd_;  // stationarity residual per stage
  std::vector<StageVector> hg_;  // H Δw + g per stage, at the Δw of the last residuals()
  double compl_ = 0.0;           // the largest t_i z_i
  double rho_ = 0.0;             // QpOptions::elastic_weight of the solve in progress
  int rows_ = 0;
};

std::string toString(QpStatus s);

}  // namespace quadnav
