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
  /// Solves `problem` from `start` (in the flat layout of MultipleShootingProblem, multipliers
  /// with IPOPT's signs); the result's solution is in the same layout.
  virtual SolveResult solveOcp(const MultipleShootingProblem& problem, const PrimalDual& start,
                               const SolveRequest& request) = 0;
};

}  // namespace quadnav
