// Multiple-shooting problem, IPOPT, Riccati and RTI solves (one core).
// Run: build/bench/bench_ocp --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "quadnav/course/course_reader.hpp"
#include "quadnav/estimation/ekf.hpp"
#include "quadnav/model/discrete_model.hpp"
#include "quadnav/ocp/multiple_shooting_problem.hpp"
#include "quadnav/ocp/open_loop.hpp"
#include "quadnav/planning/initial_guess.hpp"
#include "quadnav/planning/path.hpp"
#include "quadnav/solvers/ipopt_solver.hpp"
#include "quadnav/solvers/riccati_solver.hpp"
#include "quadnav/solvers/sqp_solver.hpp"
#include "tests/random_riccati_qp.hpp"

namespace {

using namespace quadnav;

Course course(const std::string& name) {
  return loadCourse(std::string(QUADNAV_SOURCE_DIR) + "/courses/" + name + ".json");
}

// The reach-and-hold guess along the course's A* path (the first guess of `solve` and `fly`).
Trajectory astarGuess(const Course& c) {
  return courseGuess(c, planCourse(c, PlannerOptions{}).path, OcpOptions{}.terminal_margin_steps);
}

void stats(benchmark::internal::Benchmark* b) {
  b->ComputeStatistics(
      "min", [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); });
  b->ComputeStatistics(
      "max", [](const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); });
}

struct Point {
  State x;
  Input u;
  State lambda;
  Point() {
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> U(-0.5, 0.5);
    for (int i = 0; i < kNx; ++i) x[i] = U(rng), lambda[i] = U(rng);
    for (int i = 0; i < kNu; ++i) u[i] = 0.47 + 0.2 * U(rng);
  }
};

void BM_Rk4Value(benchmark::State& state) {
  const Point p;
  const Params th = nominalParams();
  for (auto _ : state) benchmark::DoNotOptimize(discreteStep<double, double>(p.x, p.u, th, 0.1));
}
BENCHMARK(BM_Rk4Value)->Apply(stats)->Unit(benchmark::kMicrosecond);

void BM_Rk4Jacobian(benchmark::State& state) {
  const Point p;
  const Params th = nominalParams();
  StateJacobian J;
  for (auto _ : state) {
    benchmark::DoNotOptimize(discreteStepJacobian(p.x, p.u, th, 0.1, J));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Rk4Jacobian)->Apply(stats)->Unit(benchmark::kMicrosecond);

void BM_Rk4LagrangianHessian(benchmark::State& state) {
  const Point p;
  const Params th = nominalParams();
  NonlinearHessian H;
  for (auto _ : state) {
    benchmark::DoNotOptimize(discreteStepLagrangianHessian(p.x, p.u, th, 0.1, p.lambda, H));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Rk4LagrangianHessian)->Apply(stats)->Unit(benchmark::kMicrosecond);

// Value, Jacobian and Lagrangian Hessian in one pass (what the Riccati solver evaluates).
void BM_Rk4Derivatives(benchmark::State& state) {
  const Point p;
  const Params th = nominalParams();
  StateJacobian J;
  NonlinearHessian H;
  for (auto _ : state) {
    benchmark::DoNotOptimize(discreteStepDerivatives(p.x, p.u, th, 0.1, p.lambda, J, H));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Rk4Derivatives)->Apply(stats)->Unit(benchmark::kMicrosecond);

// The same for kLanes stages at once (Lanes), the solvers' evaluation; the time is per stage.
void BM_Rk4DerivativesLanes(benchmark::State& state) {
  const Point p;
  const Params th = nominalParams();
  StateT<Lanes> x, lambda;
  InputT<Lanes> u;
  for (int i = 0; i < kNx; ++i)
    x[i] = Lanes([&](auto l) { return p.x[i] * (1.0 + 0.01 * l); }),
    lambda[i] = Lanes([&](auto l) { return p.lambda[i] * (1.0 - 0.01 * l); });
  for (int i = 0; i < kNu; ++i) u[i] = Lanes(p.u[i]);
  StateJacobianT<Lanes> J;
  NonlinearHessianT<Lanes> H;
  for (auto _ : state) {
    benchmark::DoNotOptimize(discreteStepDerivatives(x, u, th, 0.1, lambda, J, H));
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kLanes);
  state.counters["us_per_stage"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * kLanes,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Rk4DerivativesLanes)->Apply(stats)->Unit(benchmark::kMicrosecond);

// One EKF cycle (update with a measurement, predict): arg 0 the default 21-state filter, 1 with
// the rotors' effectiveness and the wind estimated too (--estimate rotors,wind).
void BM_EkfCycle(benchmark::State& state) {
  const Point p;
  EkfOptions o;
  o.estimate_rotors = o.estimate_wind = state.range(0) == 1;
  o.gate = 0.0;  // the same measurement every cycle keeps the estimate near p.x
  Ekf ekf(p.x, nominalParams(), o, 0.1);
  for (auto _ : state) {
    benchmark::DoNotOptimize(ekf.update(p.x));
    ekf.predict(p.u);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_EkfCycle)->Arg(0)->Arg(1)->Apply(stats)->Unit(benchmark::kMicrosecond);

// One Riccati factorisation and solve (riccatiSolve) of N random positive definite stages:
// the Newton step of every interior-point iteration and of every QP iteration.
void BM_RiccatiRecursion(benchmark::State& state) {
  test_problems::RandomQp qp(static_cast<int>(state.range(0)), 1, 1.0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(riccatiSolve(qp.st, qp.N, qp.dx0, 0.0));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_RiccatiRecursion)
    ->Apply(stats)
    ->Arg(25)
    ->Arg(100)
    ->Arg(200)
    ->Unit(benchmark::kMicrosecond);

// A problem on the default course with N intervals and K obstacles (copies of the course's,
// shifted along x so that they all constrain), at the A* guess.
struct ProblemFixture {
  Course c;
  std::unique_ptr<MultipleShootingProblem> problem;
  Eigen::VectorXd z, lambda;
  ProblemFixture(int N, int K) : c(course("default")) {
    std::vector<EllipticCylinder> obs;
    for (int i = 0; i < K; ++i) {
      EllipticCylinder o = c.obstacles[i % c.obstacles.size()];
      o.semi_axes *= 0.2;
      o.center[0] = 1.0 + 8.0 * i / std::max(1, K);
      obs.push_back(o);
    }
    c.obstacles = obs;
    c.timing.target_time = 0.8 * N * c.timing.sample_time;
    c.timing.hold_time = N * c.timing.sample_time - c.timing.target_time;
    problem = std::make_unique<MultipleShootingProblem>(c, OcpOptions{});
    problem->configure(N, 0.0, c.start.state(), c.vehicle.params);
    z = problem->pack(courseGuess(c, {c.start.position, c.target.position}, 5));
    lambda = Eigen::VectorXd::Constant(problem->dimensions().constraints, 0.1);
  }
};

void BM_ProblemEvaluation(benchmark::State& state) {
  ProblemFixture f(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const NlpDimensions d = f.problem->dimensions();
  std::vector<double> g(d.constraints), jac(d.jacobian_nonzeros), hess(d.hessian_nonzeros),
      grad(d.variables);
  for (auto _ : state) {
    f.problem->constraints(f.z.data(), g.data());
    f.problem->gradient(f.z.data(), grad.data());
    f.problem->jacobianValues(f.z.data(), jac.data());
    f.problem->hessianValues(f.z.data(), 1.0, f.lambda.data(), hess.data());
    benchmark::ClobberMemory();
  }
  state.counters["variables"] = d.variables;
  state.counters["constraints"] = d.constraints;
}
BENCHMARK(BM_ProblemEvaluation)
    ->Apply(stats)
    ->Args({25, 4})
    ->Args({50, 4})
    ->Args({100, 4})
    ->Args({200, 4})
    ->Args({100, 0})
    ->Args({100, 10})
    ->Args({100, 20})
    ->Args({100, 40})
    ->Unit(benchmark::kMillisecond);

// Time per iteration: 10 iterations from the straight-line guess, for each solver
// (range(2): 0 IPOPT, 1 Riccati, 2 Riccati with far rows left out, as in the closed loop). The
// same problems, N intervals and K obstacles.
void BM_SolverIteration(benchmark::State& state) {
  ProblemFixture f(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  IpoptSolver ipopt;
  RiccatiOptions screened;
  setRiccatiOption(screened, "screen=on");
  RiccatiSolver riccati(state.range(2) == 2 ? screened : RiccatiOptions{});
  OcpSolver& solver = state.range(2) == 0 ? static_cast<OcpSolver&>(ipopt) : riccati;
  PrimalDual start;
  start.z = f.z;
  int iterations = 0;
  double seconds = 0.0;
  for (auto _ : state) {
    const SolveResult r = solver.solveOcp(*f.problem, start, SolveRequest{10, false});
    iterations += r.iterations;
    seconds += r.solve_time_s;
  }
  state.SetLabel(solver.name() + (state.range(2) == 2 ? " screen=on" : ""));
  state.counters["ms_per_iteration"] = 1e3 * seconds / std::max(1, iterations);
  state.counters["variables"] = f.problem->dimensions().variables;
}
void solverIterationArgs(benchmark::internal::Benchmark* b) {
  for (int solver : {0, 1}) {
    for (int N : {25, 50, 100, 200}) b->Args({N, 4, solver});
    for (int K : {0, 5, 10, 20, 40}) b->Args({100, K, solver});
  }
  for (int K : {0, 5, 10, 20, 40}) b->Args({100, K, 2});
}
BENCHMARK(BM_SolverIteration)
    ->Apply(stats)
    ->Apply(solverIterationArgs)
    ->Unit(benchmark::kMillisecond);

// The cold solve of `quadnav solve` on each bundled course from its A* guess, for each solver
// (range(1): 0 IPOPT, 1 Riccati).
void BM_ColdSolve(benchmark::State& state) {
  static const char* const names[] = {"default", "rotated", "flyover", "narrow10", "maze"};
  const Course c = course(names[state.range(0)]);
  const Trajectory guess = astarGuess(c);
  IpoptSolver ipopt;
  RiccatiSolver riccati;
  OcpSolver& solver = state.range(1) == 0 ? static_cast<OcpSolver&>(ipopt) : riccati;
  SolveResult r;
  for (auto _ : state) r = solveOpenLoop(c, OcpOptions{}, guess, solver, 200).result;
  state.SetLabel(std::string(names[state.range(0)]) + " " + solver.name());
  state.counters["iterations"] = r.iterations;
  state.counters["converged"] = r.converged();
}
BENCHMARK(BM_ColdSolve)
    ->Apply(stats)
    ->ArgsProduct({benchmark::CreateDenseRange(0, 4, 1), {0, 1}})
    ->Unit(benchmark::kMillisecond);

// One warm RTI step (preparation and feedback, as `fly --solver rti` takes them) on a bundled
// course at t = 0: from the converged first solve, with the measured state 1 cm off the plan's
// start, so that the feedback has a Δx_0 and the QP a few iterations. The fixed cost of a step
// at the course's longest horizon (range(0): default, maze).
void BM_RtiStep(benchmark::State& state) {
  static const char* const names[] = {"default", "maze"};
  const Course c = course(names[state.range(0)]);
  RiccatiSolver first;
  const SolveResult solved = solveOpenLoop(c, OcpOptions{}, astarGuess(c), first, 200).result;
  MultipleShootingProblem problem(c, OcpOptions{});
  const int N = c.timing.totalSteps();
  State x0 = c.start.state();
  x0[0] += 0.01;
  problem.configure(N, 0.0, x0, c.vehicle.params);
  SqpOptions o;
  o.hessian = HessianApproximation::kGaussNewton;
  RtiSolver rti(o);
  rti.reserve(problem);
  double prepare = 0.0, feedback = 0.0;
  int steps = 0, qp_iterations = 0;
  for (auto _ : state) {
    const SolveResult r = rti.solveOcp(problem, solved.solution, SolveRequest{1, true, true});
    prepare += r.prepare_time_s;
    feedback += r.solve_time_s - r.prepare_time_s;
    qp_iterations += r.qp_iterations;
    ++steps;
  }
  state.SetLabel(std::string(names[state.range(0)]) + ", N = " + std::to_string(N));
  state.counters["prepare_ms"] = 1e3 * prepare / std::max(1, steps);
  state.counters["feedback_ms"] = 1e3 * feedback / std::max(1, steps);
  state.counters["qp_iterations"] = static_cast<double>(qp_iterations) / std::max(1, steps);
  state.counters["first_converged"] = solved.converged();
}
BENCHMARK(BM_RtiStep)->Apply(stats)->DenseRange(0, 1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
