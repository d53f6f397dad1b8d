#pragma once
// The Newton step of a stage-wise KKT system by a Riccati recursion (Rao, Wright & Rawlings
// 1998; the generalised form of fatrop and HPIPM): O(N·(n_x + n_v)³), fixed-size blocks.
#include <Eigen/Core>
#include <vector>

#include "quadnav/ocp/stage_ocp.hpp"
#include "quadnav/solvers/stage_pool.hpp"

namespace quadnav {

/// One stage of the equality-constrained QP
///   min Σ_k ½ Δw_kᵀ H_k Δw_k + g_kᵀ Δw_k   (stage N: its state block only)
///   s.t. Δx_0 = dx0,  Δx_{k+1} = A_k Δx_k + B_k Δv_k + b_k,   [A_k B_k] = J_k,
/// with its solution and the recursion's workspace. w = (x, v): x first, then the controls.
struct RiccatiStage {
  // (Every block starts at zero: constructing a stage touches its memory, so that a
  // workspace sized ahead of the first solve costs that solve no page faults.)
  // Input.
  StageMatrix H = StageMatrix::Zero();  ///< condensed Hessian (symmetric; lower triangle read)
  StageVector g = StageVector::Zero();  ///< condensed gradient
  DynamicsJacobian J = DynamicsJacobian::Zero();  ///< [A_k B_k] (k < N)
  State b = State::Zero();                        ///< defect F(w_k) − x_{k+1} (k < N)
  // Output.
  StageVector dw = StageVector::Zero();  ///< the step (stage N: its state part)
  State lambda = State::Zero();  ///< multiplier of the dynamics into stage k (of Δx_0 = dx0)
  // Workspace.
  Eigen::Matrix<double, kNx, kNx> P = Eigen::Matrix<double, kNx, kNx>::Zero();   ///< cost-to-go
  State p = State::Zero();                                                       ///< its gradient
  Eigen::Matrix<double, kNx, kNv> Kt = Eigen::Matrix<double, kNx, kNv>::Zero();  ///< gain Kᵀ
  Eigen::Matrix<double, kNv, 1> d = Eigen::Matrix<double, kNv, 1>::Zero();       ///< feed-forward
  /// Cholesky factor of R̄ (lower triangle) and the reciprocals of its diagonal.
  Eigen::Matrix<double, kNv, kNv> L = Eigen::Matrix<double, kNv, kNv>::Identity();
  Eigen::Matrix<double, kNv, 1> L_inv = Eigen::Matrix<double, kNv, 1>::Ones();
};

/// A step of one stage: the variables' and the dynamics multiplier's.
struct RiccatiStep {
  StageVector dw = StageVector::Zero();
  State lambda = State::Zero();
};

/// The first-order change of the last factorisation's solution when the state of stage `first`
/// moves by dx: Δx_first = dx, Δv_k = K_k Δx_k, Δx_{k+1} = A_k Δx_k + B_k Δv_k, Δλ_k = P_k Δx_k
/// (the feed-forward terms vanish: the system is solved). Stages first..first+n−1 (≤ N; stage
/// N's controls zero) into out[0..n).
void riccatiSensitivity(const std::vector<RiccatiStage>& st, int N, int first, int n,
                        const State& dx, std::vector<RiccatiStep>& out);

/// Solves the QP of stages st[0..N] with `delta`·I added to every H_k. Returns the first stage
/// k whose reduced Hessian R̄_k = R_k + B_kᵀ P_{k+1} B_k + δI is not positive definite (then the
/// KKT matrix does not have the inertia an interior point needs: raise δ), or −1 on success.
/// With a `pool`, each stage is swept on the thread that owns it in the pool's loops (the sweeps
/// stay sequential; the stages' data do not move between cores). The same result either way.
int riccatiSolve(std::vector<RiccatiStage>& st, int N, const State& dx0, double delta,
                 StagePool* pool = nullptr);

/// The backward sweep of riccatiSolve alone: the factorisation (P_k, K_k, the Cholesky factors)
/// for riccatiResolve, without the step. The same return value.
int riccatiFactorise(std::vector<RiccatiStage>& st, int N, double delta, StagePool* pool = nullptr);

/// Solves again with the factorisation of the last successful riccatiSolve or riccatiFactorise
/// (P_k, K_k and the Cholesky factors kept) for new g_k, b_k and dx0: the sweeps without the
/// O(n³) work.
void riccatiResolve(std::vector<RiccatiStage>& st, int N, const State& dx0);

/// One step of iterative refinement: the residual of the KKT system (with `delta`) at the
/// current solution is solved for with riccatiResolve and the correction added. Uses
/// `scratch` (same size as st) for the residual system. Returns the residual's max-norm before
/// the correction.
double riccatiRefine(std::vector<RiccatiStage>& st, std::vector<RiccatiStage>& scratch, int N,
                     const State& dx0, double delta);

}  // namespace quadnav
