#include <gtest/gtest.h>

#include <vector>

#include "quadnav/ocp/nmpc.hpp"
#include "quadnav/planning/initial_guess.hpp"
#include "quadnav/solvers/sqp_solver.hpp"
#include "tests/bundled_courses.hpp"

namespace quadnav {
namespace {

// Returns scripted results (status, iterations) in turn and records every request.
class ScriptedSolver : public OcpSolver {
 public:
  struct Reply {
    SolveStatus status;
    int iterations;
    bool restarted_cold = false;
    double violation = 5e-3;  // applied when capped (≤ 1e-2), and retried (> 1e-3)
  };
  explicit ScriptedSolver(std::vector<Reply> replies, bool prepares = false)
      : replies_(std::move(replies)), prepares_(prepares) {}
  std::vector<SolveRequest> requests;
  std::vector<Params> params;  // the problem's θ at each solve
  std::vector<PrimalDual> starts;
  std::vector<bool> references;  // whether the problem had a terminal reference
  std::string name() const override { return "scripted"; }
  bool preparesBeforeMeasurement() const override { return prepares_; }
  SolveResult solveOcp(const MultipleShootingProblem& p, const PrimalDual& start,
                       const SolveRequest& req) override {
    const Reply r = replies_.at(requests.size());
    requests.push_back(req);
    params.push_back(p.params());
    starts.push_back(start);
    references.push_back(p.stages().hasTerminalReference());
    SolveResult out;
    out.status = r.status;
    out.iterations = r.iterations;
    out.solution = start;
    const NlpDimensions d = p.dimensions();
    out.solution.lambda = Eigen::VectorXd::Zero(d.constraints);
    out.solution.lower_multipliers = Eigen::VectorXd::Zero(d.variables);
    out.solution.upper_multipliers = Eigen::VectorXd::Zero(d.variables);
    out.max_constraint_violation = r.violation;
    out.restarted_cold = r.restarted_cold;
    return out;
  }

 private:
  std::vector<Reply> replies_;
  bool prepares_;
};

// A receding horizon that ends before the terminal window opens (default course: T_t = 8 s, the
// window from step 75) gets the terminal cost toward the cold start's guess, at its position at
// the horizon's end; from the step whose horizon reaches the window on it has none; the
// shrinking horizon never has one.
TEST(Nmpc, ARecedingHorizonShortOfTheWindowIsPulledAlongTheGuess) {
  const Course c = testing::bundledCourse("default");
  const Trajectory guess = testing::astarGuess(c);
  NmpcOptions o;
  o.horizon = HorizonMode::kReceding;
  o.receding_length = 30;
  std::vector<ScriptedSolver::Reply> replies(50, {SolveStatus::kSuccess, 1});
  ScriptedSolver solver(replies);
  Nmpc mpc(c, o, solver);
  const State x = c.start.state();
  const Params& th = c.vehicle.params;
  mpc.solve(0, x, th, &guess);
  EXPECT_TRUE(solver.references.back());
  for (int j = 1; j <= 45; ++j) {
    mpc.solve(j, x, th);
    EXPECT_EQ(solver.references.back(), j + 30 < 75) << "step " << j;
  }
  ScriptedSolver plain(replies);
  Nmpc shrinking(c, NmpcOptions{}, plain);
  shrinking.solve(0, x, th, &guess);
  shrinking.solve(1, x, th);
  EXPECT_FALSE(plain.references[0]);
  EXPECT_FALSE(plain.references[1]);
}

// A warm solve that continues a capped one (the warm cap, 20) and fails after 15 iterations is
// retried cold with the 5 that are left: no step exceeds the warm cap. After a converged step,
// the retry of a failed warm solve gets the full warm cap.
TEST(Nmpc, AFailedContinuationIsRetriedWithinWhatIsLeftOfItsBudget) {
  const Course c = testing::bundledCourse("default");
  const Trajectory guess = testing::astarGuess(c);
  ScriptedSolver solver({{SolveStatus::kIterationCap, 45},
                         {SolveStatus::kFailure, 15},
                         {SolveStatus::kIterationCap, 5},
                         {SolveStatus::kSuccess, 12},
                         {SolveStatus::kFailure, 20},
                         {SolveStatus::kSuccess, 15}});
  Nmpc mpc(c, NmpcOptions{}, solver);
  const State x = c.start.state();
  const Params& th = c.vehicle.params;
  mpc.solve(0, x, th, &guess);
  const NmpcStep continued = mpc.solve(1, x, th);
  ASSERT_EQ(solver.requests.size(), 3u);
  EXPECT_EQ(solver.requests[1].max_iterations, 20);
  EXPECT_TRUE(solver.requests[1].warm_start);
  EXPECT_EQ(solver.requests[2].max_iterations, 5);
  EXPECT_FALSE(solver.requests[2].warm_start);
  EXPECT_EQ(continued.result.iterations, 20);
  mpc.solve(2, x, th);  // continues again (the retry was capped), converges
  mpc.solve(3, x, th);  // warm after a converged step: fails, retried with the warm cap
  ASSERT_EQ(solver.requests.size(), 6u);
  EXPECT_EQ(solver.requests[4].max_iterations, 20);
  EXPECT_EQ(solver.requests[5].max_iterations, 20);
  EXPECT_FALSE(solver.requests[5].warm_start);
}

// A warm solve that the solver already restarted cold from its primal point (a warm start far
// from feasible) and that reached its cap is not retried cold: the retry would repeat it.
TEST(Nmpc, AWarmSolveRestartedColdIsNotRetried) {
  const Course c = testing::bundledCourse("default");
  const Trajectory guess = testing::astarGuess(c);
  ScriptedSolver solver({{SolveStatus::kSuccess, 30},
                         {SolveStatus::kIterationCap, 20, true},
                         {SolveStatus::kSuccess, 5},
                         {SolveStatus::kIterationCap, 20},
                         {SolveStatus::kSuccess, 12}});
  Nmpc mpc(c, NmpcOptions{}, solver);
  const State x = c.start.state();
  const Params& th = c.vehicle.params;
  mpc.solve(0, x, th, &guess);
  const NmpcStep restarted = mpc.solve(1, x, th);
  EXPECT_FALSE(restarted.retried);
  EXPECT_EQ(restarted.result.iterations, 20);
  ASSERT_EQ(solver.requests.size(), 2u);
  mpc.solve(2, x, th);                          // continues the capped solve, converges
  const NmpcStep capped = mpc.solve(3, x, th);  // warm, capped: retried cold as before
  EXPECT_TRUE(capped.retried);
  ASSERT_EQ(solver.requests.size(), 5u);
  EXPECT_FALSE(solver.requests[4].warm_start);
}

// A warm solve that stops at its cap within the constraint tolerance is not retried: its
// iterate is applied, and the next step continues it within the warm cap. With
// retry_min_violation = 0 it is retried.
TEST(Nmpc, AWarmSolveCappedWithinTheConstraintToleranceIsNotRetried) {
  const Course c = testing::bundledCourse("default");
  const Trajectory guess = testing::astarGuess(c);
  const State x = c.start.state();
  const Params& th = c.vehicle.params;
  for (const double threshold : {1e-3, 0.0}) {
    ScriptedSolver solver({{SolveStatus::kSuccess, 30},
                           {SolveStatus::kIterationCap, 20, false, 1e-4},
                           {SolveStatus::kSuccess, 6},
                           {SolveStatus::kSuccess, 3}});
    NmpcOptions o;
    o.retry_min_violation = threshold;
    Nmpc mpc(c, o, solver);
    mpc.solve(0, x, th, &guess);
    const NmpcStep capped = mpc.solve(1, x, th);
    mpc.solve(2, x, th);
    if (threshold > 0.0) {
      EXPECT_FALSE(capped.retried);
      EXPECT_EQ(capped.result.status, SolveStatus::kIterationCap);
      ASSERT_EQ(solver.requests.size(), 3u);
      EXPECT_TRUE(solver.requests[2].warm_start);  // step 2 continues it
      EXPECT_EQ(solver.requests[2].max_iterations, 20);
    } else {
      EXPECT_TRUE(capped.retried);
      ASSERT_EQ(solver.requests.size(), 4u);
      EXPECT_FALSE(solver.requests[2].warm_start);
      EXPECT_EQ(solver.requests[3].max_iterations, 20);  // after the converged retry
    }
  }
}

// A presolve is a cold solve of step 0's problem with its own cap; step 0 then starts warm from
// its solution unshifted, with x_0 the state measured at step 0, and step 1 shifts as usual (and
// says so: SolveRequest::shifted). A failed presolve leaves step 0 cold.
TEST(Nmpc, APresolvedStepStartsWarmFromThePresolveUnshifted) {
  const Course c = testing::bundledCourse("default");
  const Trajectory guess = testing::astarGuess(c);
  const Params& th = c.vehicle.params;
  const State x = c.start.state();
  State measured = x;
  measured[kVx] += 0.01;
  ScriptedSolver solver(
      {{SolveStatus::kSuccess, 90}, {SolveStatus::kSuccess, 2}, {SolveStatus::kSuccess, 1}});
  Nmpc mpc(c, NmpcOptions{}, solver);
  const NmpcStep pre = mpc.presolve(0, x, th, guess, 150);
  EXPECT_EQ(pre.result.iterations, 90);
  EXPECT_TRUE(mpc.warm());
  mpc.solve(0, measured, th);
  mpc.solve(1, measured, th);
  ASSERT_EQ(solver.requests.size(), 3u);
  EXPECT_EQ(solver.requests[0].max_iterations, 150);
  EXPECT_FALSE(solver.requests[0].warm_start);
  EXPECT_TRUE(solver.requests[0].steps_follow);
  EXPECT_TRUE(solver.requests[1].warm_start);
  EXPECT_EQ(solver.requests[1].max_iterations, NmpcOptions{}.warm_max_iterations);
  EXPECT_FALSE(solver.requests[0].shifted);
  EXPECT_FALSE(solver.requests[1].shifted);
  EXPECT_TRUE(solver.requests[2].shifted);
  Eigen::VectorXd expected = solver.starts[0].z;  // the presolve's solution (the scripted
  expected.head<kNx>() = measured;                // solver returns its start)
  EXPECT_EQ(solver.starts[1].z, expected);
  const int n = static_cast<int>(expected.size()), stage = MultipleShootingProblem::kStage;
  EXPECT_EQ(solver.starts[2].z.segment(stage, n - 2 * stage - kNx),
            expected.segment(2 * stage, n - 2 * stage - kNx));  // shifted by one stage

  ScriptedSolver failing({{SolveStatus::kFailure, 150}, {SolveStatus::kSuccess, 30}});
  Nmpc cold(c, NmpcOptions{}, failing);
  cold.presolve(0, x, th, guess, 150);
  EXPECT_FALSE(cold.warm());
  cold.solve(0, measured, th, &guess);
  ASSERT_EQ(failing.requests.size(), 2u);
  EXPECT_FALSE(failing.requests[1].warm_start);
  EXPECT_EQ(failing.requests[1].max_iterations, NmpcOptions{}.cold_max_iterations);
}

// A solver that prepares its warm steps before the measurement (RTI) gets the problem set up
// with θ̂ from before it; its cold solves and cold retries, and every solve of the other
// solvers, with the θ̂ after it.
TEST(Nmpc, PreparedWarmStepsUseTheParametersKnownBeforeTheMeasurement) {
  const Course c = testing::bundledCourse("default");
  const Trajectory guess = testing::astarGuess(c);
  const State x = c.start.state();
  Params prior = c.vehicle.params, post = c.vehicle.params;
  post[kMass] *= 1.1;
  for (const bool prepares : {true, false}) {
    ScriptedSolver solver({{SolveStatus::kSuccess, 30},
                           {SolveStatus::kSuccess, 3},
                           {SolveStatus::kFailure, 20},
                           {SolveStatus::kSuccess, 12}},
                          prepares);
    Nmpc mpc(c, NmpcOptions{}, solver);
    mpc.solve(0, x, post, &guess, &prior);   // cold
    mpc.solve(1, x, post, nullptr, &prior);  // warm
    mpc.solve(2, x, post, nullptr, &prior);  // warm, fails: retried cold
    ASSERT_EQ(solver.params.size(), 4u);
    EXPECT_EQ(solver.params[0], post);
    EXPECT_EQ(solver.params[1], prepares ? prior : post) << "prepares " << prepares;
    EXPECT_EQ(solver.params[2], prepares ? prior : post) << "prepares " << prepares;
    EXPECT_EQ(solver.params[3], post);
  }
}

// With rti_theta=prior, RTI's warm step reads of the measurement only x̂: a θ̂ updated with it
// (here 10 % in mass) changes nothing, bit for bit. By default (updated) it moves with it.
TEST(Nmpc, WithThePriorThetaAnRtiStepDoesNotReadTheParameterUpdate) {
  const Course c = testing::bundledCourse("default");
  const Trajectory guess = testing::astarGuess(c);
  const State x = c.start.state();
  const Params& prior = c.vehicle.params;
  Params post = prior;
  post[kMass] *= 1.1;
  auto second = [&](OcpSolver& solver, const Params& theta) {
    Nmpc mpc(c, NmpcOptions{}, solver);
    mpc.solve(0, x, prior, &guess, &prior);
    return mpc.solve(1, x, theta, nullptr, &prior).result;
  };
  SqpOptions before;
  before.rti_prior_theta = true;
  RtiSolver r1(before), r2(before);
  const SolveResult a = second(r1, prior), b = second(r2, post);
  ASSERT_EQ(a.solver_status, "rti_step");
  ASSERT_EQ(b.solver_status, "rti_step");
  EXPECT_EQ(a.solution.z, b.solution.z);
  RtiSolver u1, u2;
  const SolveResult ua = second(u1, prior), ub = second(u2, post);
  ASSERT_EQ(ua.solver_status, "rti_step");
  ASSERT_EQ(ub.solver_status, "rti_step");
  EXPECT_GT((ua.solution.z - ub.solution.z).cwiseAbs().maxCoeff(), 1e-3);
}

}  // namespace
}  // namespace quadnav
