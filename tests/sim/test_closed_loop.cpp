#include <gtest/gtest.h>

#include <chrono>
#include <map>
#include <thread>

#include "quadnav/course/course_reader.hpp"
#include "quadnav/course/generator.hpp"
#include "quadnav/ocp/hover_lqr.hpp"
#include "quadnav/planning/initial_guess.hpp"
#include "quadnav/sim/closed_loop.hpp"
#include "quadnav/sim/plant.hpp"
#include "quadnav/solvers/ipopt_solver.hpp"
#include "quadnav/solvers/riccati_solver.hpp"
#include "quadnav/solvers/solver_factory.hpp"
#include "quadnav/solvers/sqp_solver.hpp"
#include "tests/bundled_courses.hpp"

namespace quadnav {
namespace {

using testing::astarGuess;
using testing::bundledCourse;

Params perturbed(const Course& c, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  return perturbParams(c.vehicle.params, 0.2, rng);
}

// Wraps the IPOPT backend and fails on chosen steps (failure injection).
class FailingSolver : public OcpSolver {
 public:
  std::map<int, Trajectory> plans;  ///< the plans it returned, by control step
  explicit FailingSolver(std::vector<int> fail_at, SolveStatus how = SolveStatus::kFailure,
                         bool nan = false)
      : fail_at_(std::move(fail_at)), how_(how), nan_(nan) {}
  std::string name() const override { return "failing-ipopt"; }
  SolveResult solveOcp(const MultipleShootingProblem& nlp, const PrimalDual& start,
                       const SolveRequest& req) override {
    // The control step from the problem's start time, so a retried solve fails too.
    const int step = static_cast<int>(std::lround(nlp.t0() / nlp.sampleTime()));
    if (std::find(fail_at_.begin(), fail_at_.end(), step) == fail_at_.end()) {
      SolveResult r = inner_.solve(nlp, start, req);
      plans[step] = nlp.unpack(r.solution.z);
      return r;
    }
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
};

TEST(ClosedLoop, FliesTheDefaultCourseWithPerturbationAndNoise) {
  const Course c = bundledCourse("default");
  IpoptSolver solver;
  const FlightResult r =
      flyClosedLoop(c, perturbed(c, 11), astarGuess(c), ClosedLoopOptions{}, solver);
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

TEST(ClosedLoop, TheRiccatiSolverFliesTheDefaultCourseAsIpoptDoes) {
  const Course c = bundledCourse("default");
  RiccatiSolver riccati;
  const FlightResult r =
      flyClosedLoop(c, perturbed(c, 11), astarGuess(c), ClosedLoopOptions{}, riccati);
  EXPECT_TRUE(r.verdict.success) << (r.verdict.failures.empty() ? "" : r.verdict.failures[0]);
  EXPECT_EQ(r.fallbacks, 0);
  ASSERT_TRUE(r.verdict.reached_at_s.has_value());
  EXPECT_LE(*r.verdict.reached_at_s, c.timing.target_time);
  int converged = 0;
  for (const StepLog& l : r.steps) converged += l.status == SolveStatus::kSuccess;
  EXPECT_GE(converged, 95);
}

// The real-time iteration on the same flight: one QP per step after the first full solve, each
// step's phases and QP iterations logged, and bit-identical when repeated.
TEST(ClosedLoop, TheRealTimeIterationFliesTheDefaultCourse) {
  const Course c = bundledCourse("default");
  RtiSolver a, b;
  const Trajectory g = astarGuess(c);
  const FlightResult r = flyClosedLoop(c, perturbed(c, 11), g, ClosedLoopOptions{}, a);
  EXPECT_TRUE(r.verdict.success) << (r.verdict.failures.empty() ? "" : r.verdict.failures[0]);
  EXPECT_EQ(r.fallbacks, 0);
  EXPECT_EQ(r.steps[0].solver_status, "converged");  // the first step: the interior point
  for (std::size_t j = 1; j < r.steps.size(); ++j) {
    const StepLog& l = r.steps[j];
    EXPECT_EQ(l.solver_status, "rti_step") << "step " << j;
    EXPECT_EQ(l.iterations, 1) << "step " << j;
    EXPECT_GT(l.qp_iterations, 0) << "step " << j;
    EXPECT_GT(l.prepare_s, 0.0) << "step " << j;
    EXPECT_NEAR(l.prepare_s + l.feedback_s, l.solve_time_s, 1e-12) << "step " << j;
  }
  const FlightResult again = flyClosedLoop(c, perturbed(c, 11), g, ClosedLoopOptions{}, b);
  EXPECT_EQ(r.plant.x, again.plant.x);
}

// RTI whose QP fails on chosen steps: its warm start poisoned with NaN bound multipliers, as a
// corrupted shift would give (failure injection).
class PoisonedRti : public OcpSolver {
 public:
  explicit PoisonedRti(std::vector<int> at) : at_(std::move(at)) {}
  std::string name() const override { return "poisoned-rti"; }
  SolveResult solveOcp(const MultipleShootingProblem& p, const PrimalDual& start,
                       const SolveRequest& req) override {
    const int step = static_cast<int>(std::lround(p.t0() / p.sampleTime()));
    if (!req.warm_start || !start.hasDuals() ||
        std::find(at_.begin(), at_.end(), step) == at_.end())
      return inner_.solveOcp(p, start, req);
    PrimalDual bad = start;
    bad.lower_multipliers.setConstant(std::nan(""));
    return inner_.solveOcp(p, bad, req);
  }

 private:
  std::vector<int> at_;
  RtiSolver inner_;
};

// The terminal window from node 2 of each plan on (terminal_first_node): from node 1, a state a
// few cm off the last plan made the steps about the window's opening (T_t − 5 T_s = 7.5 s here)
// take up to the warm cap and its retry. Seeds 1-8 of the default course, the longest step from
// step 70 on.
TEST(ClosedLoop, TheWindowFromNode2ShortensTheStepsAtItsOpening) {
  const Course c = bundledCourse("default");
  const Trajectory g = astarGuess(c);
  auto longestLateSteps = [&](int first_node) {
    int sum = 0;
    for (std::uint64_t seed = 1; seed <= 8; ++seed) {
      ClosedLoopOptions o;
      o.seed = seed;
      o.nmpc.ocp.terminal_first_node = first_node;
      RiccatiSolver s;
      const FlightResult r = flyClosedLoop(c, perturbed(c, seed), g, o, s);
      EXPECT_TRUE(r.verdict.success) << seed << ", from node " << first_node;
      int longest = 0;
      for (std::size_t j = 70; j < r.steps.size(); ++j)
        longest = std::max(longest, r.steps[j].iterations);
      sum += longest;
    }
    return sum;
  };
  const int from1 = longestLateSteps(1), from2 = longestLateSteps(OcpOptions{}.terminal_first_node);
  EXPECT_LT(from2, 0.6 * from1) << from2 << " against " << from1;
}

TEST(ClosedLoop, AFailedRtiQpIsHandledAsAnyFailedSolve) {
  const Course c = bundledCourse("default");
  const Trajectory g = astarGuess(c);
  // Without the cold retry: the step falls back to the shifted previous plan, the next one is
  // an RTI step again from the last good solution.
  ClosedLoopOptions o;
  o.nmpc.cold_retry = false;
  PoisonedRti no_retry({5, 6});
  const FlightResult r = flyClosedLoop(c, perturbed(c, 11), g, o, no_retry);
  for (int j : {5, 6}) {
    EXPECT_TRUE(r.steps[j].fallback) << j;
    EXPECT_EQ(r.steps[j].solver_status, "qp_failed") << j;
  }
  EXPECT_EQ(r.steps[7].solver_status, "rti_step");
  EXPECT_FALSE(r.steps[7].fallback);
  EXPECT_EQ(r.fallbacks, 2);
  EXPECT_TRUE(r.verdict.success);
  // With it (the default): the failed step is solved again cold by the interior point (within
  // the warm iteration cap), whose answer is applied.
  PoisonedRti retry({5});
  const FlightResult q = flyClosedLoop(c, perturbed(c, 11), g, ClosedLoopOptions{}, retry);
  EXPECT_FALSE(q.steps[5].fallback);
  EXPECT_NE(q.steps[5].solver_status, "qp_failed");
  EXPECT_NE(q.steps[5].solver_status, "rti_step");
  EXPECT_EQ(q.steps[6].solver_status, "rti_step");
  EXPECT_TRUE(q.verdict.success);
}

// The QP iterations of RTI's warm steps (Gauss–Newton, as `fly --solver rti`) with options `o`,
// summed over the flights of seeds 1–5 (one flight's count moves with the last bits of its
// arithmetic: docs/benchmarks.md); every flight must succeed.
int rtiWarmQpIterations(const Course& c, SqpOptions o) {
  o.hessian = HessianApproximation::kGaussNewton;
  int sum = 0;
  for (int seed = 1; seed <= 5; ++seed) {
    RtiSolver rti(o);
    const FlightResult r =
        flyClosedLoop(c, perturbed(c, seed), astarGuess(c), ClosedLoopOptions{}, rti);
    EXPECT_TRUE(r.verdict.success) << "seed " << seed;
    for (std::size_t k = 1; k < r.steps.size(); ++k) sum += r.steps[k].qp_iterations;
  }
  return sum;
}

// RTI with `fewer` takes fewer warm-step QP iterations on `course` than with `more`: below
// `factor` × their count.
void expectFewerQpIterations(const char* course, const SqpOptions& fewer, const SqpOptions& more,
                             double factor) {
  const Course c = bundledCourse(course);
  const int a = rtiWarmQpIterations(c, fewer), b = rtiWarmQpIterations(c, more);
  EXPECT_LT(a, factor * b) << a << " against " << b;
}

// RTI's warm QPs start their slacks at least qp_warm_floor / 10 inside the orthant, and up to
// qp_warm_floor after a long step: without the damping the flyover's plan swings by a metre
// from step to step, and at a floor of 1e-4 its QPs were blocked at the boundary (2388 QP
// iterations against 1466, seed 1). Dropping Mehrotra's corrector when a QP stalls rescues part
// of those: over seeds 1–5, 10131 against 7982 (seed by seed 0.78–0.87 of it; on seed 1 alone a
// change of rounding once brought it to 0.97).
TEST(ClosedLoop, RtiQpsStartedInsideTheirOrthantTakeFewerIterations) {
  SqpOptions low, standard_floor;
  low.rti_damping = standard_floor.rti_damping = 0.0;
  low.qp_warm_floor = 1e-4;
  expectFewerQpIterations("flyover", standard_floor, low, 0.95);
}

// RTI's warm slacks start as far inside as the last step reached (qp_warm_step), and every
// pair at t·z ≥ qp_warm_floor²: after the small steps of narrow10, fewer QP iterations than
// with every slack at least qp_warm_floor inside (1357 against 1600 over seeds 1–5).
TEST(ClosedLoop, RtiQpsStartedNearTheLastStepTakeFewerIterations) {
  SqpOptions fixed;
  fixed.qp_warm_step = 0.0;
  expectFewerQpIterations("narrow10", {}, fixed, 0.95);
}

// RTI's damping (rti_damping): without it the flyover's plan swings from step to step, and its
// QPs take more iterations (2356 against 7982 over seeds 1–5).
TEST(ClosedLoop, RtiQpsWithTheDampingTakeFewerIterations) {
  SqpOptions free;
  free.rti_damping = 0.0;
  expectFewerQpIterations("flyover", {}, free, 0.8);
}

// RTI's QPs leave out the rows far from their bounds (rti_screen): on the maze's 27 obstacles
// the flight succeeds, its QPs taking no more iterations than with every row kept. (Fewer, until
// the warm start raised a far row's multiplier only to qp_warm_floor² / t: what leaving rows out
// saves now is each iteration's time, docs/benchmarks.md; 1664 against 1667 over seeds 1–5.)
TEST(ClosedLoop, RtiQpsWithFarRowsLeftOutTakeNoMoreIterations) {
  const Course c = bundledCourse("maze");
  SqpOptions every_row;
  every_row.rti_screen = 0.0;
  const int all = rtiWarmQpIterations(c, every_row), screened = rtiWarmQpIterations(c, {});
  EXPECT_LE(screened, 1.05 * all) << screened << " against " << all;
}

// Run 20 of `verify --runs 200 --obstacles 1-10 --perturb 0.2 --seed 1 --solver rti --delay 1`
// (the flight of its replay command). With Mehrotra's corrector throughout, the QP of step 22
// cycled to its 50-iteration cap and the step was solved again cold (15 ms); going on without the
// corrector once the residual stalls (QpOptions::stall_iterations), it takes 14 iterations.
TEST(ClosedLoop, AnRtiQpOnWhichMehrotrasCorrectorCycledIsSolved) {
  GeneratorOptions g;
  g.obstacles = 5;
  const Course c = generateCourse(388798129321929036ULL, g);
  ClosedLoopOptions o;
  o.seed = 255705458612863283ULL;
  setDelay(o, "1");
  const std::unique_ptr<OcpSolver> rti = makeOcpSolver("rti", "", {}, {}, {});
  const FlightResult r =
      flyClosedLoop(c, flightParams(c, 0.2, false, o.seed), astarGuess(c), o, *rti);
  EXPECT_TRUE(r.verdict.success);
  int most = 0;
  for (std::size_t k = 1; k < r.steps.size(); ++k) {
    EXPECT_EQ(r.steps[k].solver_status, "rti_step") << "step " << k;
    most = std::max(most, r.steps[k].qp_iterations);
  }
  EXPECT_LT(most, 20);
}

// RTI's warm-up (a preparation thrown away after each full solve) reaches nothing of a flight:
// not its QPs' warm starts, nor the last step that widens the rows left out.
TEST(ClosedLoop, RtiWarmUpLeavesTheFlightBitIdentical) {
  const Course c = bundledCourse("flyover");
  const Trajectory g = astarGuess(c);
  auto fly = [&](bool warm_up) {
    SqpOptions o;
    o.hessian = HessianApproximation::kGaussNewton;
    o.rti_warm_up = warm_up;
    RtiSolver rti(o);
    return flyClosedLoop(c, perturbed(c, 2), g, ClosedLoopOptions{}, rti);
  };
  const FlightResult a = fly(true), b = fly(false);
  EXPECT_GT(a.steps[0].prepare_s, 0.0);  // the warm-up is the full solve's preparation time
  EXPECT_EQ(b.steps[0].prepare_s, 0.0);
  ASSERT_EQ(a.plant.x.size(), b.plant.x.size());
  for (std::size_t i = 0; i < a.plant.x.size(); ++i) ASSERT_EQ(a.plant.x[i], b.plant.x[i]) << i;
}

TEST(ClosedLoop, RiccatiFlightsAreBitIdenticalForTheSameSeed) {
  const Course c = bundledCourse("narrow10");
  RiccatiSolver s1, s2;
  ClosedLoopOptions o;
  o.seed = 3;
  const Params th = perturbed(c, 3);
  const Trajectory g = astarGuess(c);
  const FlightResult a = flyClosedLoop(c, th, g, o, s1);
  const FlightResult b = flyClosedLoop(c, th, g, o, s2);
  ASSERT_EQ(a.plant.x.size(), b.plant.x.size());
  for (std::size_t i = 0; i < a.plant.x.size(); ++i) ASSERT_EQ(a.plant.x[i], b.plant.x[i]) << i;
}

// With a presolve the first step's problem is solved before t = 0 (counted in the total, not
// as a step) and step 0 is a warm solve from it; with a one-step delay the presolve solves for
// t_1, as the first solve does.
TEST(ClosedLoop, APresolveMakesTheFirstStepAWarmSolve) {
  const Course c = bundledCourse("default");
  RiccatiSolver plain, presolved;
  ClosedLoopOptions o;
  const FlightResult a = flyClosedLoop(c, perturbed(c, 11), astarGuess(c), o, plain);
  o.presolve_iterations = 150;
  const FlightResult b = flyClosedLoop(c, perturbed(c, 11), astarGuess(c), o, presolved);
  EXPECT_TRUE(b.verdict.success) << (b.verdict.failures.empty() ? "" : b.verdict.failures[0]);
  EXPECT_EQ(a.presolve_iterations, 0);
  EXPECT_TRUE(a.presolve_status.empty());
  EXPECT_EQ(b.presolve_status, "converged");
  EXPECT_GT(b.presolve_iterations, 10);
  EXPECT_GT(b.presolve_s, 0.0);
  EXPECT_LT(b.steps[0].iterations, 10);  // warm from the presolve
  EXPECT_GT(a.steps[0].iterations, 10);  // cold
  double steps_s = 0.0;
  for (const StepLog& l : b.steps) steps_s += l.step_time_s;
  EXPECT_NEAR(b.compute_total_s, steps_s + b.presolve_s, 1e-9);
  EXPECT_EQ(b.fallbacks, 0);

  o.delay = DelayMode::kSteps;
  o.delay_steps = 1;
  RiccatiSolver delayed;
  const FlightResult d = flyClosedLoop(c, perturbed(c, 11), astarGuess(c), o, delayed);
  EXPECT_TRUE(d.verdict.success) << (d.verdict.failures.empty() ? "" : d.verdict.failures[0]);
  EXPECT_EQ(d.presolve_status, "converged");
  EXPECT_LT(d.steps[0].iterations, 10);
  EXPECT_EQ(d.steps[0].horizon, c.timing.totalSteps() - 1);
}

// With a one-step delay the input computed at step j is applied at step j + 1: the first step
// applies hover, and step j+1 applies what the solve of step j planned for its own time.
TEST(ClosedLoop, AOneStepDelayAppliesEachInputOneStepLater) {
  const Course c = bundledCourse("default");
  RiccatiSolver solver;
  ClosedLoopOptions o;
  o.delay = DelayMode::kSteps;
  o.delay_steps = 1;
  const FlightResult r = flyClosedLoop(c, perturbed(c, 11), astarGuess(c), o, solver);
  EXPECT_TRUE(r.verdict.success) << (r.verdict.failures.empty() ? "" : r.verdict.failures[0]);
  EXPECT_EQ(r.steps[0].u, Input::Constant(hoverThrust(c.vehicle.params)));
  EXPECT_EQ(r.steps[0].horizon, c.timing.totalSteps() - 1);  // solved for t_1
  EXPECT_EQ(r.plant.u[0], r.steps[0].u);
}

// A solver that takes longer than T_s on chosen calls: those steps are deadline misses.
class SlowSolver : public OcpSolver {
 public:
  explicit SlowSolver(std::vector<int> slow_at) : slow_at_(std::move(slow_at)) {}
  std::string name() const override { return "slow"; }
  SolveResult solveOcp(const MultipleShootingProblem& p, const PrimalDual& start,
                       const SolveRequest& req) override {
    const int call = calls_++;
    if (std::find(slow_at_.begin(), slow_at_.end(), call) != slow_at_.end())
      std::this_thread::sleep_for(std::chrono::milliseconds(120));
    return inner_.solveOcp(p, start, req);
  }

 private:
  RiccatiSolver inner_;
  std::vector<int> slow_at_;
  int calls_ = 0;
};

TEST(ClosedLoop, StepsOverTheSampleTimeAreDeadlineMisses) {
  const Course c = bundledCourse("default");
  SlowSolver solver({5, 50});
  const FlightResult r =
      flyClosedLoop(c, c.vehicle.params, astarGuess(c), ClosedLoopOptions{}, solver);
  EXPECT_TRUE(r.steps[5].deadline_miss);
  EXPECT_TRUE(r.steps[50].deadline_miss);
  EXPECT_GE(r.deadline_misses, 2);
  EXPECT_EQ(r.deadline_misses,
            static_cast<int>(std::count_if(r.steps.begin(), r.steps.end(),
                                           [](const StepLog& l) { return l.deadline_miss; })));
}

// Under the measured delay the previous input is held for the compute time: a 120 ms step
// holds it for the whole period, and every period is the previous input for at least one
// sub-step, then the new one. (How long depends on this machine's speed, so only the pattern is
// asserted; under a sanitizer every step may overrun.)
TEST(ClosedLoop, TheMeasuredDelayHoldsThePreviousInputForTheComputeTime) {
  const Course c = bundledCourse("default");
  SlowSolver solver({5});
  ClosedLoopOptions o;
  o.delay = DelayMode::kMeasured;
  const FlightResult r = flyClosedLoop(c, c.vehicle.params, astarGuess(c), o, solver);
  const int n = o.plant_substeps;
  for (int s = 0; s < n; ++s) EXPECT_EQ(r.plant.u[5 * n + s], r.steps[4].u) << s;
  for (std::size_t j = 1; j < r.steps.size(); ++j) {
    int s = 0;
    while (s < n && r.plant.u[j * n + s] == r.steps[j - 1].u) ++s;
    EXPECT_GE(s, 1) << "step " << j << ": the new input came without delay";
    for (; s < n; ++s) ASSERT_EQ(r.plant.u[j * n + s], r.steps[j].u) << "step " << j << ", " << s;
  }
}

// When the 120 ms a PreparingSolver spends outside its feedback phase fall: in a preparation
// after the measurement (RTI's default), in one before it (rti_theta=prior), or in a warm-up
// after the input is known.
enum class Preparation { kAfterMeasurement, kBeforeMeasurement, kAfterInput };

// A solver whose step 5 spends 120 ms in a preparation phase or a warm-up (reported as
// prepare_time_s, and as warm_up_s); its plans are the shifted guesses, at once, each with its
// own first input.
class PreparingSolver : public OcpSolver {
 public:
  explicit PreparingSolver(Preparation when) : when_(when) {}
  std::string name() const override { return "preparing"; }
  bool preparesBeforeMeasurement() const override {
    return when_ == Preparation::kBeforeMeasurement;
  }
  SolveResult solveOcp(const MultipleShootingProblem& p, const PrimalDual& start,
                       const SolveRequest&) override {
    const auto t0 = std::chrono::steady_clock::now();
    if (calls_++ == 5) std::this_thread::sleep_for(std::chrono::milliseconds(120));
    SolveResult out;
    out.status = SolveStatus::kSuccess;
    out.solution = start;
    out.solution.z.segment<kNu>(kNx).array() += 1e-3 * calls_;
    const NlpDimensions d = p.dimensions();
    out.solution.lambda = Eigen::VectorXd::Zero(d.constraints);
    out.solution.lower_multipliers = Eigen::VectorXd::Zero(d.variables);
    out.solution.upper_multipliers = Eigen::VectorXd::Zero(d.variables);
    out.prepare_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.solve_time_s = out.prepare_time_s;
    if (when_ == Preparation::kAfterInput) out.warm_up_s = out.prepare_time_s;
    return out;
  }

 private:
  Preparation when_;
  int calls_ = 0;
};

// The measured delay holds the previous input through a preparation that waits for the
// measurement (RTI's default, rti_theta=updated), not through one that runs before it (prior)
// nor through a warm-up after the input is known.
TEST(ClosedLoop, TheMeasuredDelayCountsAPreparationOnlyWhenItFollowsTheMeasurement) {
  const Course c = bundledCourse("default");
  ClosedLoopOptions o;
  o.delay = DelayMode::kMeasured;
  const int n = o.plant_substeps;
  for (const Preparation when : {Preparation::kAfterMeasurement, Preparation::kBeforeMeasurement,
                                 Preparation::kAfterInput}) {
    PreparingSolver solver(when);
    const FlightResult r = flyClosedLoop(c, c.vehicle.params, astarGuess(c), o, solver);
    ASSERT_GT(r.steps.size(), 6u);
    ASSERT_NE(r.steps[5].u, r.steps[4].u);
    int held = 0;
    while (held < n && r.plant.u[5 * n + held] == r.steps[4].u) ++held;
    if (when == Preparation::kAfterMeasurement)
      EXPECT_EQ(held, n) << "the preparation after the measurement was not counted";
    else
      EXPECT_LT(held, n) << "a preparation before the measurement or a warm-up was counted";
  }
}

// A solver whose "converged" plans hover until t = 0.3 s, then pitch the vehicle over: full
// thrust on the front rotors, none on the back ones.
class FlippingSolver : public OcpSolver {
 public:
  std::string name() const override { return "flipping"; }
  SolveResult solveOcp(const MultipleShootingProblem& p, const PrimalDual& start,
                       const SolveRequest&) override {
    SolveResult r;
    r.status = SolveStatus::kSuccess;
    r.solver_status = "flip";
    Trajectory t = p.unpack(start.z);
    for (Input& u : t.u)
      u = p.t0() < 0.3 - 1e-9 ? Input::Constant(hoverThrust(nominalParams()))
                              : Input(1.5, 1.5, 0, 0);
    r.solution = start;
    r.solution.z = p.pack(t);
    return r;
  }
};

// When the plant tumbles out of the model (pitch 90°) the flight stops after its last whole
// period, is a failure that is not safe, and no non-finite number reached the rotors.
TEST(ClosedLoop, AVehicleThatTumblesEndsTheFlightAsAnUnsafeFailure) {
  const Course c = bundledCourse("default");
  FlippingSolver solver;
  const FlightResult r =
      flyClosedLoop(c, c.vehicle.params, astarGuess(c), ClosedLoopOptions{}, solver);
  ASSERT_TRUE(r.verdict.tumbled_at_s.has_value());
  const int n = ClosedLoopOptions{}.plant_substeps;
  const std::size_t flown = r.steps.size();
  EXPECT_EQ(flown, 3u);  // pitched over within the period that starts at 0.3 s
  EXPECT_GT(*r.verdict.tumbled_at_s, flown * c.timing.sample_time);
  EXPECT_LE(*r.verdict.tumbled_at_s, (flown + 1) * c.timing.sample_time + 1e-12);
  ASSERT_EQ(r.plant.x.size(), flown * n + 1);
  ASSERT_EQ(r.plant.u.size(), flown * n);
  for (const State& x : r.plant.x) EXPECT_TRUE(inModelDomain(x));
  for (const Input& u : r.plant.u) EXPECT_TRUE(u.allFinite());
  EXPECT_FALSE(r.verdict.success);
  EXPECT_FALSE(r.verdict.safe());
  ASSERT_FALSE(r.verdict.failures.empty());
  EXPECT_NE(r.verdict.failures[0].find("tumbled"), std::string::npos) << r.verdict.failures[0];
  EXPECT_EQ(r.violation_input, "plan");
}

// A disturbance of 0.01 N (2 % of hover) on each rotor's thrust: an EKF that assumes none
// explains the rate kicks (l/I·2σ·T_s ≈ 0.5 rad/s per step, 100× its process noise) by its
// parameters, which run off (arm +180 %), and the vehicle leaves the box within 1.3 s; an EKF
// that assumes it flies the course (docs/closed_loop.md).
TEST(ClosedLoop, AnEkfThatAssumesTheInputNoiseFliesThroughIt) {
  const Course c = bundledCourse("default");
  const Params th = perturbed(c, 4);
  const Trajectory g = astarGuess(c);
  ClosedLoopOptions o;
  o.seed = 4;
  o.input_noise = 0.01;
  o.ekf.input_noise = 0.01;
  RiccatiSolver assumed, ignored;
  const FlightResult a = flyClosedLoop(c, th, g, o, assumed);
  EXPECT_TRUE(a.verdict.success);
  EXPECT_EQ(a.fallbacks, 0);
  o.ekf.input_noise = 0.0;
  const FlightResult b = flyClosedLoop(c, th, g, o, ignored);
  EXPECT_FALSE(b.verdict.success);
}

TEST(ClosedLoop, SameSeedGivesABitIdenticalFlight) {
  const Course c = bundledCourse("rotated");
  IpoptSolver s1, s2;
  ClosedLoopOptions o;
  o.seed = 5;
  const Params th = perturbed(c, 5);
  const Trajectory g = astarGuess(c);
  const FlightResult a = flyClosedLoop(c, th, g, o, s1);
  const FlightResult b = flyClosedLoop(c, th, g, o, s2);
  ASSERT_EQ(a.plant.x.size(), b.plant.x.size());
  for (std::size_t i = 0; i < a.plant.x.size(); ++i) ASSERT_EQ(a.plant.x[i], b.plant.x[i]) << i;
  for (std::size_t i = 0; i < a.steps.size(); ++i) {
    ASSERT_EQ(a.steps[i].u, b.steps[i].u) << i;
    ASSERT_EQ(a.steps[i].th_est, b.steps[i].th_est) << i;
  }
}

TEST(ClosedLoop, FailedSolvesFallBackToLqrOnTheLastPlanAndReseed) {
  const Course c = bundledCourse("default");
  FailingSolver solver({10, 11, 12, 40});
  const FlightResult r =
      flyClosedLoop(c, c.vehicle.params, astarGuess(c), ClosedLoopOptions{}, solver);
  EXPECT_EQ(r.fallbacks, 4);
  EXPECT_EQ(r.max_consecutive_fallbacks, 3);
  EXPECT_TRUE(r.steps[10].fallback);
  EXPECT_EQ(r.steps[10].status, SolveStatus::kFailure);
  EXPECT_FALSE(r.steps[13].fallback);
  // The fallback is feedback, not a replay: LQR about hover with θ̂ of step 10 tracks step 9's
  // plan at indices 1, 2, 3 from the estimate.
  ASSERT_EQ(solver.plans.count(9), 1u);
  const HoverLqr lqr(r.steps[10].th_est, c.timing.sample_time, c.vehicle.limits);
  for (int k : {1, 2, 3}) {
    const StepLog& l = r.steps[9 + k];
    EXPECT_EQ(l.input_source, "track") << k;
    EXPECT_EQ(l.u, lqr.track(l.x_est, solver.plans[9].x[k], solver.plans[9].u[k])) << k;
    EXPECT_NE(l.u, solver.plans[9].u[k]) << k;
  }
  // Three failures in a row: the solver is re-seeded (a cold solve) at step 13.
  EXPECT_TRUE(r.steps[13].reseeded);
  EXPECT_FALSE(r.steps[41].reseeded);
  EXPECT_EQ(r.reseeds, 1);
  EXPECT_EQ(r.steps[13].u, solver.plans[13].u[0]);
  // Each failed warm solve was retried cold from its primal point (and failed again); the
  // re-seeded step 13 was cold to begin with.
  for (int k : {10, 11, 12, 40}) EXPECT_TRUE(r.steps[k].cold_restart) << k;
  EXPECT_FALSE(r.steps[13].cold_restart);
  EXPECT_EQ(r.cold_restarts, 4);
  EXPECT_TRUE(r.verdict.success) << (r.verdict.failures.empty() ? "" : r.verdict.failures[0]);
}

TEST(ClosedLoop, AFailingFirstSolveHoldsTheStartPosition) {
  const Course c = bundledCourse("default");
  FailingSolver solver({0});
  const FlightResult r =
      flyClosedLoop(c, c.vehicle.params, astarGuess(c), ClosedLoopOptions{}, solver);
  EXPECT_TRUE(r.steps[0].fallback);
  EXPECT_EQ(r.steps[0].input_source, "hold");
  const HoverLqr lqr(r.steps[0].th_est, c.timing.sample_time, c.vehicle.limits);
  EXPECT_EQ(r.steps[0].u, lqr.hold(r.steps[0].x_est, r.steps[0].x_est.head<3>()));
  EXPECT_EQ(r.fallbacks, 1);
}

// The case: a solver that never finds a plan, in a forest of full-height pillars, on a
// vehicle 20 % lighter than the controller believes. The LQR hold keeps it in the box and out
// of every pillar for the whole flight: a safe failure.
TEST(ClosedLoop, ASolverThatAlwaysFailsEndsInASafeFailure) {
  Course c = bundledCourse("default");
  c.obstacles.clear();
  const Eigen::Vector3d lo = c.box.center() - 0.5 * c.box.size();
  for (int i = 0; i < 8; ++i)
    for (int k = 0; k < 5; ++k) {
      EllipticCylinder e;
      e.center = Eigen::Vector2d(lo.x() + 1.2 + 1.1 * i, lo.y() + 1.0 + 1.0 * k);
      e.semi_axes = Eigen::Vector2d(0.15, 0.15);
      e.top_z = lo.z() - 1.0;  // above the ceiling (NED): full height
      if ((Eigen::Vector2d(c.start.position.x(), c.start.position.y()) - e.center).norm() > 0.6)
        c.obstacles.push_back(e);
    }
  ASSERT_EQ(c.obstacles.size(), 40u);
  std::vector<int> all;
  for (int j = 0; j < c.timing.totalSteps(); ++j) all.push_back(j);
  FailingSolver never(all);
  Params light = c.vehicle.params;
  light[kMass] *= 0.8;
  const FlightResult r = flyClosedLoop(c, light, astarGuess(c), ClosedLoopOptions{}, never);
  EXPECT_FALSE(r.verdict.success);
  EXPECT_TRUE(r.verdict.clearance.collisionFree())
      << "min clearance " << r.verdict.clearance.min_clearance;
  EXPECT_TRUE(r.violation_input.empty());
  EXPECT_EQ(r.fallbacks, c.timing.totalSteps());
  const Eigen::Vector3d end = r.plant.x.back().head<3>();
  EXPECT_LT((end - c.start.position).norm(), 0.1) << "it held the start position";
}

// The default course due in 2.5 s instead of 8 (timed for full thrust), flown by `solver` (the
// Riccati solver unless given) against flightParams(c, 0.2, seed) with the noise of the same seed.
FlightResult flyTightDefault(std::uint64_t seed, ClosedLoopOptions opt,
                             OcpSolver* solver = nullptr) {
  Course c = bundledCourse("default");
  c.timing.target_time = 2.5;
  opt.seed = seed;
  RiccatiSolver riccati;
  return flyClosedLoop(c, flightParams(c, 0.2, false, seed), astarGuess(c), opt,
                       solver ? *solver : riccati);
}

// SQP's warm solves (every step after the first) start their QPs from the multipliers at hand,
// as RTI's do; the cold first solve's QPs start from scratch either way. The default course,
// seed 1: the same first step, far fewer QP iterations after it, both flights successful.
TEST(ClosedLoop, SqpsWarmSolvesWarmStartTheirQps) {
  const Course c = bundledCourse("default");
  ClosedLoopOptions o;
  o.seed = 1;
  SqpOptions cold_qps;
  cold_qps.warm_qps = false;
  SqpSolver warm, cold(cold_qps);
  const FlightResult a = flyClosedLoop(c, flightParams(c, 0.2, false, 1), astarGuess(c), o, warm);
  const FlightResult b = flyClosedLoop(c, flightParams(c, 0.2, false, 1), astarGuess(c), o, cold);
  EXPECT_TRUE(a.verdict.success);
  EXPECT_TRUE(b.verdict.success);
  EXPECT_EQ(a.steps[0].qp_iterations, b.steps[0].qp_iterations);
  int qa = 0, qb = 0;
  for (std::size_t j = 1; j < a.steps.size(); ++j) qa += a.steps[j].qp_iterations;
  for (std::size_t j = 1; j < b.steps.size(); ++j) qb += b.steps[j].qp_iterations;
  EXPECT_LT(qa, qb / 2) << qa << " against " << qb;
}

// SQP's first QPs there have no solution (the rows linearised at the A* guess's hover cannot
// all hold): solved in elastic mode the flight reaches and holds the target; without it every
// step failed and the vehicle held its start.
TEST(ClosedLoop, SqpFliesATightCourseWithElasticQps) {
  SqpSolver sqp;
  EXPECT_TRUE(flyTightDefault(1, ClosedLoopOptions{}, &sqp).verdict.success);
  SqpOptions hard;
  hard.qp_elastic_weight = 0.0;
  SqpSolver without(hard);
  const FlightResult r = flyTightDefault(1, ClosedLoopOptions{}, &without);
  EXPECT_FALSE(r.verdict.success);
  EXPECT_EQ(r.steps[0].solver_status, "line_search_failed");
}

// RTI's plans on that course are far from feasible (violations of 0.3–3.3, where the bundled
// courses' stay within 0.025): on seed 5 the vehicle tumbled into obstacle 3 while RTI steps
// kept being applied and then failed. With rti_max_violation such a step is the interior
// point's warm solve instead (and the next ones continue it while it is unfinished far from
// feasible): seed 5 succeeds, then RTI resumes.
TEST(ClosedLoop, RtiStepsFarFromFeasibleAreSolvedByTheInteriorPoint) {
  SqpOptions o;  // as `fly --solver rti`
  o.hessian = HessianApproximation::kGaussNewton;
  SqpOptions off = o;
  off.rti_max_violation = 0.0;
  RtiSolver unguarded(off);
  EXPECT_FALSE(flyTightDefault(5, ClosedLoopOptions{}, &unguarded).verdict.safe());
  RtiSolver rti(o);
  const FlightResult r = flyTightDefault(5, ClosedLoopOptions{}, &rti);
  EXPECT_TRUE(r.verdict.success) << r.verdict.failures[0];
  int replaced = 0, rti_steps = 0;
  for (const StepLog& l : r.steps) {
    replaced += l.solver_status.rfind("rti_infeasible+", 0) == 0;
    rti_steps += l.solver_status == "rti_step";
  }
  EXPECT_GE(replaced, 1);
  EXPECT_GT(rti_steps, static_cast<int>(r.steps.size()) / 2);  // RTI resumes after them
}

// Its first solve needs 58 iterations, and its capped iterate (violation 0.057) is applied and
// continued. With the bound at 1e-2 the vehicle held its start while the time ran out.
TEST(ClosedLoop, ATightCoursesCappedFirstPlanIsFlown) {
  const FlightResult r = flyTightDefault(1, ClosedLoopOptions{});
  EXPECT_TRUE(r.verdict.success) << r.verdict.failures[0];
  EXPECT_EQ(r.steps[0].status, SolveStatus::kIterationCap);
  EXPECT_FALSE(r.steps[0].fallback);
  EXPECT_GE(r.capped_applied, 1);
  ClosedLoopOptions strict;
  strict.capped_violation_max = 1e-2;
  const FlightResult held = flyTightDefault(1, strict);
  EXPECT_FALSE(held.verdict.success);
  EXPECT_TRUE(held.verdict.safe());
  EXPECT_EQ(held.fallbacks, static_cast<int>(held.steps.size()));
}

// Seed 5's vehicle turns out weaker than the plan made before the first measurement (with the
// presolve, a converged one): the warm solves that follow find no plan, and the fallback tracked
// the first one, which the vehicle could not follow — it tumbled and left the box through its
// floor, 55 m away. The fallback now stops tracking once the vehicle is too far off the plan,
// and brakes and holds.
TEST(ClosedLoop, TheFallbackStopsTrackingAPlanTheVehicleCannotFollow) {
  ClosedLoopOptions opt;
  opt.presolve_iterations = 150;
  ClosedLoopOptions as_before = opt;  // tracked for fallback_track_steps whatever the error
  as_before.fallback_track_position_error = as_before.fallback_track_tilt_error = 1e9;
  EXPECT_FALSE(flyTightDefault(5, as_before).verdict.safe());
  const FlightResult r = flyTightDefault(5, opt);
  EXPECT_FALSE(r.verdict.success);  // too little thrust for the timing: missed, but safely
  EXPECT_TRUE(r.verdict.safe()) << r.verdict.failures[0];
  int tracked_steps = 0, held = 0;
  for (const StepLog& l : r.steps) {
    tracked_steps += l.input_source == "track";
    held += l.input_source == "hold";
  }
  EXPECT_GT(tracked_steps, 0);
  EXPECT_GT(held, 0);
  const Eigen::Vector3d end = r.plant.x.back().head<3>();
  EXPECT_LT(r.plant.x.back().segment<3>(6).norm(), 0.1) << "it stopped, at " << end.transpose();
}

TEST(ClosedLoop, ACappedIterateWithLargeViolationFallsBack) {
  const Course c = bundledCourse("default");
  FailingSolver solver({20}, SolveStatus::kIterationCap);
  const FlightResult r =
      flyClosedLoop(c, c.vehicle.params, astarGuess(c), ClosedLoopOptions{}, solver);
  EXPECT_TRUE(r.steps[20].fallback);
  EXPECT_EQ(r.steps[20].status, SolveStatus::kIterationCap);
}

TEST(ClosedLoop, ANaNSolutionReportedAsSuccessIsNotApplied) {
  // A solver that claims success but returns NaN: the loop must not trust the status word.
  const Course c = bundledCourse("default");
  FailingSolver solver({15, 30}, SolveStatus::kSuccess, true);
  const FlightResult r =
      flyClosedLoop(c, c.vehicle.params, astarGuess(c), ClosedLoopOptions{}, solver);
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
  Course c = bundledCourse("default");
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
