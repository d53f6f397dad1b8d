#include <gtest/gtest.h>

#include <cmath>

#include "quadnav/solvers/ipopt_solver.hpp"

namespace quadnav {
namespace {

// Hock–Schittkowski problem 71 (IPOPT's own example): optimum f* = 17.0140173 at
// (1, 4.743, 3.8211, 1.3794).
class Hs071 : public SparseNlp {
 public:
  double extra_lower = 25.0;  // g1 = x1 x2 x3 x4 ≥ extra_lower (raise it to make it infeasible)
  NlpDimensions dimensions() const override { return {4, 2, 8, 10}; }
  void bounds(double* zl, double* zu, double* gl, double* gu) const override {
    for (int i = 0; i < 4; ++i) zl[i] = 1.0, zu[i] = 5.0;
    gl[0] = extra_lower, gu[0] = 2e19;
    gl[1] = gu[1] = 40.0;
  }
  void jacobianStructure(int* r, int* c) const override {
    for (int e = 0; e < 8; ++e) r[e] = e / 4, c[e] = e % 4;
  }
  void hessianStructure(int* r, int* c) const override {
    int e = 0;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j <= i; ++j) r[e] = i, c[e++] = j;
  }
  double objective(const double* x) const override {
    return x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2];
  }
  void gradient(const double* x, double* g) const override {
    g[0] = x[0] * x[3] + x[3] * (x[0] + x[1] + x[2]);
    g[1] = x[0] * x[3];
    g[2] = x[0] * x[3] + 1;
    g[3] = x[0] * (x[0] + x[1] + x[2]);
  }
  void constraints(const double* x, double* g) const override {
    g[0] = x[0] * x[1] * x[2] * x[3];
    g[1] = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3];
  }
  void jacobianValues(const double* x, double* v) const override {
    v[0] = x[1] * x[2] * x[3], v[1] = x[0] * x[2] * x[3], v[2] = x[0] * x[1] * x[3],
    v[3] = x[0] * x[1] * x[2];
    for (int i = 0; i < 4; ++i) v[4 + i] = 2 * x[i];
  }
  void hessianValues(const double* x, double s, const double* l, double* v) const override {
    v[0] = s * 2 * x[3] + l[1] * 2;
    v[1] = s * x[3] + l[0] * x[2] * x[3];
    v[2] = l[1] * 2;
    v[3] = s * x[3] + l[0] * x[1] * x[3];
    v[4] = l[0] * x[0] * x[3];
    v[5] = l[1] * 2;
    v[6] = s * (2 * x[0] + x[1] + x[2]) + l[0] * x[1] * x[2];
    v[7] = s * x[0] + l[0] * x[0] * x[2];
    v[8] = s * x[0] + l[0] * x[0] * x[1];
    v[9] = l[1] * 2;
  }
};

PrimalDual start() {
  PrimalDual p;
  p.z = Eigen::Vector4d(1, 5, 5, 1);
  return p;
}

IpoptSettings tight() {
  IpoptSettings s = defaultIpoptSettings();
  s.options.push_back({"tol", "1e-9"});
  s.options.push_back({"constr_viol_tol", "1e-9"});
  s.options.push_back({"compl_inf_tol", "1e-9"});
  s.options.push_back({"dual_inf_tol", "1e-9"});
  return s;
}

TEST(IpoptSolver, SolvesHs071) {
  IpoptSolver solver(tight());
  Hs071 nlp;
  const SolveResult r = solver.solve(nlp, start(), SolveRequest{100, false});
  ASSERT_EQ(r.status, SolveStatus::kSuccess) << r.solver_status;
  EXPECT_NEAR(r.objective, 17.0140173, 1e-6);
  EXPECT_NEAR(r.solution.z[1], 4.7429994, 1e-5);
  EXPECT_LT(r.max_constraint_violation, 1e-7);
  EXPECT_GT(r.iterations, 0);
  EXPECT_GT(r.solve_time_s, 0.0);
  ASSERT_EQ(r.solution.lambda.size(), 2);
}

TEST(IpoptSolver, WarmStartFromTheSolutionTakesFewIterations) {
  IpoptSolver solver(tight());
  Hs071 nlp;
  const SolveResult cold = solver.solve(nlp, start(), SolveRequest{100, false});
  const SolveResult warm = solver.solve(nlp, cold.solution, SolveRequest{100, true});
  ASSERT_TRUE(warm.converged());
  EXPECT_LT(warm.iterations, cold.iterations);
  EXPECT_NEAR(warm.objective, cold.objective, 1e-7);
}

TEST(IpoptSolver, IterationCapReturnsTheLastIterate) {
  IpoptSolver solver(tight());
  Hs071 nlp;
  const SolveResult r = solver.solve(nlp, start(), SolveRequest{2, false});
  EXPECT_EQ(r.status, SolveStatus::kIterationCap);
  EXPECT_EQ(r.iterations, 2);
  EXPECT_EQ(r.solution.z.size(), 4);
  EXPECT_NE(r.solution.z, start().z);
}

TEST(IpoptSolver, InfeasibleProblemIsReported) {
  IpoptSolver solver;
  Hs071 nlp;
  nlp.extra_lower = 1000.0;  // x1 x2 x3 x4 ≥ 1000 with x ≤ 5 and ‖x‖² = 40: impossible
  const SolveResult r = solver.solve(nlp, start(), SolveRequest{200, false});
  EXPECT_FALSE(r.converged());
  EXPECT_TRUE(r.status == SolveStatus::kInfeasible || r.status == SolveStatus::kFailure)
      << r.solver_status;
  EXPECT_GT(r.max_constraint_violation, 1.0);
}

TEST(IpoptSolver, BadOptionsAreRejectedWithTheirName) {
  IpoptSettings s = defaultIpoptSettings();
  s.options.push_back({"no_such_option", "1"});
  try {
    IpoptSolver solver(s);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_option"), std::string::npos);
  }
  s = defaultIpoptSettings();
  s.options.push_back({"tol", "abc"});
  EXPECT_THROW(IpoptSolver{s}, std::invalid_argument);
  s = defaultIpoptSettings();
  s.options.push_back({"max_iter", "1.5"});
  EXPECT_THROW(IpoptSolver{s}, std::invalid_argument);
  EXPECT_THROW(parseIpoptOption("tol"), std::invalid_argument);
  EXPECT_EQ(parseIpoptOption("tol=1e-8").second, "1e-8");
}

// A problem whose evaluation returns NaN: the solve fails cleanly.
class NanNlp : public Hs071 {
  double objective(const double*) const override { return std::nan(""); }
};

TEST(IpoptSolver, NanEvaluationIsAFailureNotACrash) {
  IpoptSolver solver;
  NanNlp nlp;
  const SolveResult r = solver.solve(nlp, start(), SolveRequest{50, false});
  EXPECT_EQ(r.status, SolveStatus::kFailure) << r.solver_status;
}

}  // namespace
}  // namespace quadnav
