#include <gtest/gtest.h>

#include <stdexcept>

#include "quadnav/solvers/solver_factory.hpp"
#include "tests/bundled_courses.hpp"

namespace quadnav {
namespace {

using testing::astarGuess;
using testing::bundledCourse;

TEST(SolverFactory, MakesEverySolverByName) {
  for (const char* name : {"riccati", "ipopt", "sqp", "rti"})
    EXPECT_EQ(makeOcpSolver(name, "")->name(), name);
  EXPECT_EQ(defaultHessian("rti"), "gauss-newton");
  EXPECT_EQ(defaultHessian("riccati"), "exact");
}

TEST(SolverFactory, RejectsWhatIsNotASolverOrAHessianItTakes) {
  auto message = [](const char* solver, const char* hessian) {
    try {
      makeOcpSolver(solver, hessian);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("fmincon", "").find("solver must be"), std::string::npos);
  EXPECT_NE(message("riccati", "bfgs").find("hessian must be"), std::string::npos);
  EXPECT_NE(message("ipopt", "gauss-newton").find("not ipopt"), std::string::npos);
}

// The Hessian named is the steps' for RTI: its full solve stays exact, the exact-Hessian
// Riccati solver's bit for bit; for the Riccati solver it is the solver's own.
TEST(SolverFactory, TheHessianGoesWhereItBelongs) {
  const Course c = bundledCourse("default");
  MultipleShootingProblem p(c, OcpOptions{});
  p.configure(c.timing.totalSteps(), 0.0, c.start.state(), c.vehicle.params);
  const PrimalDual cold{p.pack(astarGuess(c)), {}, {}, {}};
  const SolveRequest request{45, false};
  const SolveResult exact = makeOcpSolver("riccati", "exact")->solveOcp(p, cold, request);
  const SolveResult gn = makeOcpSolver("riccati", "gauss-newton")->solveOcp(p, cold, request);
  const SolveResult rti = makeOcpSolver("rti", "gauss-newton")->solveOcp(p, cold, request);
  ASSERT_NE(exact.solution.z, gn.solution.z);
  EXPECT_EQ(rti.solution.z, exact.solution.z);
}

}  // namespace
}  // namespace quadnav
