// Loads a course, plans it with A*, flies the closed loop (EKF + NMPC with the Riccati interior
// point) against a 20 % perturbed plant, and prints the verdict. Exit 0 on success.
// Usage: fly_course COURSE.json [seed]
#include <cstdio>
#include <cstdlib>
#include <random>

#include "quadnav/course/course_reader.hpp"
#include "quadnav/planning/initial_guess.hpp"
#include "quadnav/planning/path.hpp"
#include "quadnav/sim/closed_loop.hpp"
#include "quadnav/solvers/riccati_solver.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s COURSE.json [seed]\n", argv[0]);
    return 2;
  }
  try {
    const quadnav::Course course = quadnav::loadCourse(argv[1]);
    const quadnav::PlanResult plan = quadnav::planCourse(course, quadnav::PlannerOptions{});
    if (!plan.solved()) {
      std::fprintf(stderr, "no path: %s\n", plan.message.c_str());
      return 1;
    }
    quadnav::ClosedLoopOptions options;
    options.seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 1;
    const quadnav::Trajectory guess =
        quadnav::courseGuess(course, plan.path, options.nmpc.ocp.terminal_margin_steps);
    std::mt19937_64 rng(options.seed);
    const quadnav::Params truth = quadnav::perturbParams(course.vehicle.params, 0.2, rng);
    quadnav::RiccatiSolver solver;
    const quadnav::FlightResult r = quadnav::flyClosedLoop(course, truth, guess, options, solver);
    std::printf("%s: %s, %zu steps, %.3f s of compute, %d fallbacks\n", course.name.c_str(),
                r.verdict.success ? "SUCCESS" : "FAILED", r.steps.size(), r.compute_total_s,
                r.fallbacks);
    return r.verdict.success ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}
