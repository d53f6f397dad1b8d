#pragma once
// Nonlinear MPC by repeated multiple-shooting solves: warm start from the shifted previous
// primal–dual solution and a shrinking (or fixed receding) horizon.
#include <memory>
#include <vector>

#include "quadnav/course/course.hpp"
#include "quadnav/ocp/multiple_shooting_problem.hpp"
#include "quadnav/ocp/ocp_solver.hpp"

namespace quadnav {

enum class HorizonMode {
  kShrinking,  ///< the horizon ends at T_t + T_e (the design), never shorter than min_horizon
  kReceding,   ///< a fixed number of intervals, receding_length
};

struct NmpcOptions {
  OcpOptions ocp;
  HorizonMode horizon = HorizonMode::kShrinking;
  int min_horizon = 10;      ///< intervals; the shrinking horizon stops shrinking here
  int receding_length = 30;  ///< intervals of the receding horizon
  int cold_max_iterations = 45;
  int warm_max_iterations = 20;
  bool warm_start = true;  ///< shift the previous primal and dual solution
  /// When a warm-started solve fails, or does not converge from a converged previous solution,
  /// solve again cold from the same primal point (within the warm solve's cap); the step's time
  /// and iterations count both. A warm solve that continues an unfinished one (the previous
  /// step stopped at its cap) is retried only when it fails, within what is left of its cap.
  /// Off: no retry.
  bool cold_retry = true;
  /// A warm solve stopped at its cap is retried only when its iterate violates a constraint
  /// by more than this (the solvers' constraint tolerance): within it, the iterate is applied
  /// and the next step continues it. 0: retried whatever its violation.
  double retry_min_violation = 1e-3;
};

/// One NMPC solve: the solver's answer and the plan it gives.
struct NmpcStep {
  SolveResult result;    ///< status, iterations, time, objective, violation
  Trajectory plan;       ///< predicted states and inputs from the returned point
  int horizon = 0;       ///< intervals of this solve
  bool warm = false;     ///< whether it was warm started
  bool retried = false;  ///< whether a failed warm solve was retried cold
};

class Nmpc {
 public:
  Nmpc(const Course& course, const NmpcOptions& options, OcpSolver& solver);

  /// Intervals of the solve made at control step j.
  int horizonAt(int j) const;
  /// Solves at control step j (time j·T_s) from the state estimate x and parameters θ.
  /// The first call, or one after reset(), starts cold from `guess` (which must cover at least
  /// horizonAt(j) intervals: it is cut or padded with its last state); later calls shift the
  /// previous solution. The returned step's plan starts at x.
  /// With the receding horizon, a solve whose horizon ends before the terminal window opens
  /// gets a terminal cost toward the last cold start's guess at the horizon's end (its position
  /// there, or its last one): without it nothing pulls the plan toward the target.
  /// `prior_theta`: θ̂ before this sample's measurement (the filter's prediction). A warm step
  /// of a solver that prepares it before the measurement (RTI) is set up with it, so that of
  /// the measurement it reads only x (a cold retry takes θ again); null: θ throughout.
  NmpcStep solve(int j, const State& x, const Params& theta, const Trajectory* guess = nullptr,
                 const Params* prior_theta = nullptr);
  /// Solves control step j's problem before the loop starts (the vehicle waiting at x with θ),
  /// cold from `guess` with up to `max_iterations`: the next solve(j) starts warm from its
  /// solution, unshifted, with x_0 the measured state. A failed presolve leaves it cold.
  NmpcStep presolve(int j, const State& x, const Params& theta, const Trajectory& guess,
                    int max_iterations);
  /// Forgets the previous solution (the next solve is cold).
  void reset() {
    has_previous_ = false;
    presolved_step_ = -1;
  }
  /// Whether the next solve is warm started (it then needs no guess).
  bool warm() const { return has_previous_; }
  const MultipleShootingProblem& problem() const { return problem_; }
  /// Whether warm steps are prepared before the measurement (OcpSolver's).
  bool preparesBeforeMeasurement() const { return solver_.preparesBeforeMeasurement(); }

 private:
  // solve(), with the iteration cap of a cold start given (presolve() has its own).
  NmpcStep solveStep(int j, const State& x, const Params& theta, const Trajectory* guess,
                     const Params* prior_theta, int cold_max_iterations);

  const Course& course_;
  NmpcOptions opt_;
  OcpSolver& solver_;
  MultipleShootingProblem problem_;
  PrimalDual previous_;
  int previous_N_ = 0;
  bool has_previous_ = false;
  bool previous_converged_ = false;  ///< whether previous_ is a converged solution
  int presolved_step_ = -1;          ///< the step whose problem previous_ solves (presolve())
  // The receding horizon's reference: the last cold start's guess positions, from step ref_j0_.
  std::vector<Eigen::Vector3d> reference_;
  int reference_j0_ = 0;
};

}  // namespace quadnav
