#pragma once
// One open-loop optimisation of a course from its start state over the whole horizon.
#include "quadnav/course/course.hpp"
#include "quadnav/ocp/multiple_shooting_problem.hpp"
#include "quadnav/ocp/ocp_solver.hpp"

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

}  // namespace quadnav
