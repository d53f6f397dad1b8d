#include <gtest/gtest.h>

#include <vector>

#include "quadnav/ocp/nmpc.hpp"
#include "quadnav/planning/initial_guess.hpp"
#include "tests/bundled_courses.hpp"

namespace quadnav {
namespace {

// Returns scripted results (status, iterations) in turn and records every request.
class ScriptedSolver : public OcpSolver {
 public:
  struct Reply {
    SolveStatus status;
    int iterations;
  };
  explicit ScriptedSolver(std::vector<Reply> replies) : replies_(std::move(replies)) {}
  std::vector<SolveRequest> requests;
  std::string name() const override { return "scripted"; }
  SolveResult solveOcp(const MultipleShootingProblem& p, const PrimalDual& start,
                       const SolveRequest& req) override {
    const Reply r = replies_.at(requests.size());
    requests.push_back(req);
    SolveResult out;
    out.status = r.status;
    out.iterations = r.iterations;
    out.solution = start;
    const NlpDimensions d = p.dimensions();
    out.solution.lambda = Eigen::VectorXd::Zero(d.constraints);
    out.solution.lower_multipliers = Eigen::VectorXd::Zero(d.variables);
    out.solution.upper_multipliers = Eigen::VectorXd::Zero(d.variables);
    out.max_constraint_violation = 1e-3;
    return out;
  }

 private:
  std::vector<Reply> replies_;
};

// A warm solve that continues a capped one (budget 2 × 20) and fails after 30 iterations is
// retried cold with the 10 that are left: no step exceeds the budget of a warm solve and its
// retry. After a converged step, the retry of a failed warm solve gets the full warm cap.
TEST(Nmpc, AFailedContinuationIsRetriedWithinWhatIsLeftOfItsBudget) {
  const Course c = testing::bundledCourse("default");
  const Trajectory guess = testing::astarGuess(c);
  ScriptedSolver solver({{SolveStatus::kIterationCap, 45},
                         {SolveStatus::kFailure, 30},
                         {SolveStatus::kIterationCap, 10},
                         {SolveStatus::kSuccess, 12},
                         {SolveStatus::kFailure, 20},
                         {SolveStatus::kSuccess, 15}});
  Nmpc mpc(c, NmpcOptions{}, solver);
  const State x = c.start.state();
  const Params& th = c.vehicle.params;
  mpc.solve(0, x, th, &guess);
  const NmpcStep continued = mpc.solve(1, x, th);
  ASSERT_EQ(solver.requests.size(), 3u);
  EXPECT_EQ(solver.requests[1].max_iterations, 40);
  EXPECT_TRUE(solver.requests[1].warm_start);
  EXPECT_EQ(solver.requests[2].max_iterations, 10);
  EXPECT_FALSE(solver.requests[2].warm_start);
  EXPECT_EQ(continued.result.iterations, 40);
  mpc.solve(2, x, th);  // continues again (the retry was capped), converges
  mpc.solve(3, x, th);  // warm after a converged step: fails, retried with the warm cap
  ASSERT_EQ(solver.requests.size(), 6u);
  EXPECT_EQ(solver.requests[4].max_iterations, 20);
  EXPECT_EQ(solver.requests[5].max_iterations, 20);
  EXPECT_FALSE(solver.requests[5].warm_start);
}

}  // namespace
}  // namespace quadnav
