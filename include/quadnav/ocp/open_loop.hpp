#pragma once
// One open-loop optimisation of a course from its start state over the whole horizon.
#include <nlohmann/json.hpp>
#include <string>

#include "quadnav/course/course.hpp"
#include "quadnav/ocp/multiple_shooting_problem.hpp"
#include "quadnav/ocp/ocp_solver.hpp"
#include "quadnav/ocp/solution_check.hpp"
#include "quadnav/planning/path.hpp"

namespace quadnav {

struct OpenLoopSolution {
  SolveResult result;
  Trajectory trajectory;  ///< of the returned point (the last iterate when not converged)
  NlpDimensions dimensions;
};

/// Solves the course's problem (N = totalSteps(), from the start state, with the course's vehicle
/// parameters) cold from `guess`, with at most `max_iterations` iterations.
OpenLoopSolution solveOpenLoop(const Course& course, const OcpOptions& options,
                               const Trajectory& guess, OcpSolver& solver, int max_iterations);

/// How an open-loop solve was set up, as its summary.json records it.
struct SolveSetup {
  std::string solver = "riccati";
  std::string hessian = "exact";
  int riccati_threads = 0;  ///< the Riccati solver's threads (0: a solver without them)
  std::string guess = "astar";
  double effort_weight = OcpOptions{}.effort_weight;
  const PlanResult* plan = nullptr;  ///< the A* result behind the guess, if any
};

/// summary.json of `quadnav solve` (docs/spec/outputs.md): success means converged and the
/// dense re-simulation `check` holds.
nlohmann::json solveSummary(const Course& course, const OpenLoopSolution& solution,
                            const SolutionCheck& check, const SolveSetup& setup);

}  // namespace quadnav
