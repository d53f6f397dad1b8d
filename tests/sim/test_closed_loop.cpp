#include <gtest/gtest.h>

#include "quadnav/course/course_reader.hpp"
#include "quadnav/planning/initial_guess.hpp"
#include "quadnav/sim/closed_loop.hpp"
#include "quadnav/solvers/ipopt_solver.hpp"

namespace quadnav {
namespace {

Course course(const std::string& name) {
  return loadCourse(std::string(QUADNAV_SOURCE_DIR) + "/courses/" + name + ".json");
}

Trajectory guessFor(const Course& c) {
  return courseGuess(c, planCourse(c, PlannerOptions{}).path, OcpOptions{}.terminal_margin_steps);
}

Params perturbed(const Course& c, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  return perturbParams(c.vehicle.params, 0.2, rng);
}

// Wraps the IPOPT backend and fails on chosen steps (failure injection).
class FailingSolver : public OcpSolver {
 public:
  explicit FailingSolver(std::vector<int> fail_at, SolveStatus how = SolveStatus::kFailure,
                         bool nan = false)
      : fail_at_(std::move(fail_at)), how_(how), nan_(nan) {}
  std::string name() const override { return "failing-ipopt"; }
  SolveResult solveOcp(const MultipleShootingProblem& nlp, const PrimalDual& start,
                       const SolveRequest& req) override {
    const int call = calls_++;
    if (std::find(fail_at_.begin(), fail_at_.end(), call) == fail_at_.end())
      return inner_.solve(nlp, start, req);
    SolveResult r;
    r.status = how_;
    r.solver_status = "injected";
    r.solution = start;
    if (how_ == SolveStatus::kFailure || nan_) r.solution.z.setConstant(std::nan(""));
    r.max_constraint_violation = 1.0;  // a capped iterate too bad to apply
    return r;
  }

 private:
  IpoptSolver inner_;
  std::vector<int> fail_at_;
  SolveStatus how_;
  bool nan_;
  int calls_ = 0;
};

TEST(ClosedLoop, FliesTheDefaultCourseWithPerturbationAndNoise) {
  const Course c = course("default");
  IpoptSolver solver;
  const FlightResult r =
      flyClosedLoop(c, perturbed(c, 11), guessFor(c), ClosedLoopOptions{}, solver);
  EXPECT_TRUE(r.verdict.success) << (r.verdict.failures.empty() ? "" : r.verdict.failures[0]);
  EXPECT_EQ(r.steps.size(), 100u);
  EXPECT_EQ(r.plant.t.size(), 1001u);  // t = 0 and every sub-step
  EXPECT_DOUBLE_EQ(r.plant.t.back(), 10.0);
  EXPECT_EQ(r.plant.u.size(), 1000u);
  ASSERT_TRUE(r.verdict.reached_at_s.has_value());
  EXPECT_LE(*r.verdict.reached_at_s, c.timing.target_time);
  EXPECT_GT(r.verdict.clearance.min_clearance, 0.0);
  EXPECT_EQ(r.fallbacks, 0);
  // The EKF learns the identifiable thrust per unit mass better than nominal.
  const Params& th = r.steps.back().th_est;
  const double truth = r.true_params[kThrustGain] / r.true_params[kMass];
  const double est = th[kThrustGain] / th[kMass];
  const double nom = c.vehicle.params[kThrustGain] / c.vehicle.params[kMass];
  EXPECT_LT(std::abs(est - truth), std::abs(nom - truth));
}

TEST(ClosedLoop, SameSeedGivesABitIdenticalFlight) {
  const Course c = course("rotated");
  IpoptSolver s1, s2;
  ClosedLoopOptions o;
  o.seed = 5;
  const Params th = perturbed(c, 5);
  const Trajectory g = guessFor(c);
  const FlightResult a = flyClosedLoop(c, th, g, o, s1);
  const FlightResult b = flyClosedLoop(c, th, g, o, s2);
  ASSERT_EQ(a.plant.x.size(), b.plant.x.size());
  for (std::size_t i = 0; i < a.plant.x.size(); ++i) ASSERT_EQ(a.plant.x[i], b.plant.x[i]) << i;
  for (std::size_t i = 0; i < a.steps.size(); ++i) {
    ASSERT_EQ(a.steps[i].u, b.steps[i].u) << i;
    ASSERT_EQ(a.steps[i].th_est, b.steps[i].th_est) << i;
  }
}

TEST(ClosedLoop, FailedSolvesFallBackToTheShiftedPlanAndAreCounted) {
  const Course c = course("default");
  FailingSolver solver({10, 11, 12, 40});
  const FlightResult r =
      flyClosedLoop(c, c.vehicle.params, guessFor(c), ClosedLoopOptions{}, solver);
  EXPECT_EQ(r.fallbacks, 4);
  EXPECT_EQ(r.max_consecutive_fallbacks, 3);
  EXPECT_TRUE(r.steps[10].fallback);
  EXPECT_EQ(r.steps[10].status, SolveStatus::kFailure);
  EXPECT_FALSE(r.steps[13].fallback);
  // The fallback input is the previous plan shifted: step 10 applies step 9's plan at index 1.
  EXPECT_TRUE(r.steps[10].u.allFinite());
  EXPECT_TRUE(r.verdict.success) << (r.verdict.failures.empty() ? "" : r.verdict.failures[0]);
}

TEST(ClosedLoop, AFailingFirstSolveHovers) {
  const Course c = course("default");
  FailingSolver solver({0});
  const FlightResult r =
      flyClosedLoop(c, c.vehicle.params, guessFor(c), ClosedLoopOptions{}, solver);
  EXPECT_TRUE(r.steps[0].fallback);
  EXPECT_EQ(r.steps[0].u, Input::Constant(hoverThrust(c.vehicle.params)));
  EXPECT_EQ(r.fallbacks, 1);
}

TEST(ClosedLoop, ACappedIterateWithLargeViolationFallsBack) {
  const Course c = course("default");
  FailingSolver solver({20}, SolveStatus::kIterationCap);
  const FlightResult r =
      flyClosedLoop(c, c.vehicle.params, guessFor(c), ClosedLoopOptions{}, solver);
  EXPECT_TRUE(r.steps[20].fallback);
  EXPECT_EQ(r.steps[20].status, SolveStatus::kIterationCap);
}

TEST(ClosedLoop, ANaNSolutionReportedAsSuccessIsNotApplied) {
  // A solver that claims success but returns NaN: the loop must not trust the status word.
  const Course c = course("default");
  FailingSolver solver({15, 30}, SolveStatus::kSuccess, true);
  const FlightResult r =
      flyClosedLoop(c, c.vehicle.params, guessFor(c), ClosedLoopOptions{}, solver);
  for (int k : {15, 30}) {
    EXPECT_TRUE(r.steps[k].fallback) << k;
    EXPECT_EQ(r.steps[k].solver_status, "injected") << k;  // what steps.csv logs
    EXPECT_TRUE(r.steps[k].u.allFinite()) << k;
  }
  EXPECT_EQ(r.fallbacks, 2);
  for (const auto& x : r.plant.x) ASSERT_TRUE(x.allFinite());
  EXPECT_TRUE(r.verdict.success) << (r.verdict.failures.empty() ? "" : r.verdict.failures[0]);
}

TEST(FlightCheck, NamesAMissedTargetWindow) {
  Course c = course("default");
  PlantRecord rec;
  for (int i = 0; i <= 100; ++i) {
    rec.t.push_back(0.1 * i);
    State x = State::Zero();
    x.head<3>() = c.target.position;
    if (i == 90) x[0] += 0.2;  // out of the window at t = 9 s
    rec.x.push_back(x);
  }
  const FlightVerdict v = judgeFlight(c, rec, {}, c.vehicle.params);
  EXPECT_FALSE(v.success);
  ASSERT_EQ(v.failures.size(), 1u);
  EXPECT_NE(v.failures[0].find("target window missed at t = 9.00 s"), std::string::npos)
      << v.failures[0];
  EXPECT_NEAR(*v.reached_at_s, 9.1, 1e-12);
}

}  // namespace
}  // namespace quadnav
