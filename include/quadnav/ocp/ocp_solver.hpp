#pragma once
// The interface of the solvers of one NMPC step's problem: general NLP solvers (IPOPT) take its
// flat view, structure-exploiting ones (the Riccati interior point) its stages.
#include <string>

#include "quadnav/ocp/multiple_shooting_problem.hpp"
#include "quadnav/solvers/nlp.hpp"

namespace quadnav {

class OcpSolver {
 public:
  virtual ~OcpSolver() = default;
  virtual std::string name() const = 0;
  /// Allocates the workspaces for `problem`'s horizon and rows ahead of the first solve, and
  /// touches them (as acados does when it creates a solver), so that no control step pays for
  /// it; shorter horizons reuse them. solveOcp() allocates whatever is still missing.
  virtual void reserve(const MultipleShootingProblem& problem) { (void)problem; }
  /// Solves `problem` from `start` (in the flat layout of MultipleShootingProblem, multipliers
  /// with IPOPT's signs); the result's solution is in the same layout.
  virtual SolveResult solveOcp(const MultipleShootingProblem& problem, const PrimalDual& start,
                               const SolveRequest& request) = 0;
  /// Whether a warm step is prepared before the measurement arrives and reads of it only the
  /// state x̂ (RTI): its problem is then set up with the parameters known before it (Nmpc).
  virtual bool preparesBeforeMeasurement() const { return false; }
};

}  // namespace quadnav
