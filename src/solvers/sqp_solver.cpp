#include "quadnav/solvers/sqp_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "option_text.hpp"
#include "quadnav/common/log.hpp"
#include "riccati_iterate.hpp"

namespace quadnav {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// IPOPT's filter constants (Wächter & Biegler 2006).
constexpr double kGammaTheta = 1e-5;
constexpr double kGammaPhi = 1e-8;
constexpr double kSTheta = 1.1;
constexpr double kSPhi = 2.3;
constexpr double kEtaPhi = 1e-4;
constexpr double kThetaMinFactor = 1e-4;
constexpr double kAlphaMin = 1e-8;
constexpr double kPush = 1e-8;  // the start pushed this far inside its bounds

bool converged(const riccati::Errors& e, const SqpOptions& o) {
  return e.scaled0 <= o.tol && e.primal <= o.constr_viol_tol && e.dual <= o.dual_inf_tol &&
         e.compl0 <= o.compl_inf_tol;
}

// The QP tolerances when SqpOptions::qp_tol is 0: RTI takes one QP step per sample, whose error
// at 1e-5 is far below its linearisation's (docs/ocp.md has the measurements).
constexpr double kSqpQpTol = 1e-6;
constexpr double kRtiQpTol = 1e-5;

// The QP options of SQP's QPs (cold) or of RTI's step (`rti`: warm, its own default tolerance).
// `error` is SQP's largest error at the iterate its QP is built at.
QpOptions qpOptions(const SqpOptions& o, bool rti, double error = 0.0) {
  QpOptions q;
  const double tol = o.qp_tol > 0.0 ? o.qp_tol : rti ? kRtiQpTol : kSqpQpTol;
  // The QP's complementarity becomes the NLP's at the step: keep it below the NLP's tolerance.
  const double floor = 0.1 * std::min(o.tol, o.compl_inf_tol);
  // SQP's own default tightens with the square of its error, down to that floor: its QPs are
  // the same at every NLP tolerance until the error falls below 1e-3, so a tighter tolerance
  // continues the path of the default one (to the same optimum) instead of taking another.
  // Held at the floor from the start, on the flyover it had reached another local optimum
  // (28.278 against 28.518 at the default tolerances and IPOPT's; docs/ocp.md).
  q.tol =
      o.qp_tol > 0.0 || rti ? std::min(tol, floor) : std::min(tol, std::max(floor, error * error));
  q.max_iterations = o.qp_max_iterations;
  q.warm = rti;
  return q;
}

// RTI's QPs leave rows out only beyond this multiple of the last step's largest |Δp| as well:
// its steps on the flyover reached 2 m, past the 1 m radius, and every such QP was solved twice
// (5-15 of a flight's steps; none with this; docs/ocp.md).
constexpr double kScreenStepFactor = 2.0;
// An RTI QP whose residual reaches no new low in this many iterations goes on without
// Mehrotra's corrector: one QP of the `--delay 1` batch cycled with period 4 to its 50-iteration
// cap (run 20; with this it takes 14; 8 took 24; docs/ocp.md).
constexpr int kRtiQpStallIterations = 4;
// ... and one whose residual grows past this multiple of its lowest (the maze, seed 1, step 37:
// 0.3 → 117 after one corrected step; 12 → 9 QP iterations; 10 was worse than 100).
constexpr double kRtiQpStallGrowth = 100.0;

// `q` warm started from the multipliers in the QP, its slacks as far inside as the last step
// reached (a small step leaves the active sides near their bounds, a large one needs room: with
// the floor fixed at qp_warm_floor the bundled courses' RTI QPs took 13 % more iterations;
// docs/ocp.md), with split steps and the corrector dropped when it stalls.
QpOptions warmQp(QpOptions q, const SqpOptions& o, double last_step) {
  const double f = o.qp_warm_floor;
  q.warm = true;
  q.warm_floor = o.qp_warm_step > 0.0 ? std::clamp(o.qp_warm_step * last_step, 0.1 * f, f) : f;
  q.warm_product = f * f;
  q.split_step = true;
  q.stall_iterations = kRtiQpStallIterations;
  q.stall_growth = kRtiQpStallGrowth;
  return q;
}

// The options of an RTI step's QP: warm, and rows left out within rti_screen, widened.
QpOptions rtiQpOptions(const SqpOptions& o, double last_step) {
  QpOptions q = warmQp(qpOptions(o, true), o, last_step);
  if (o.rti_screen > 0.0) q.screen_radius = std::max(o.rti_screen, kScreenStepFactor * last_step);
  return q;
}

double largestPositionStep(const std::vector<QpStage>& qp, int N) {
  double r = 0.0;
  for (int k = 0; k <= N; ++k) r = std::max(r, qp[k].dw.head<3>().norm());
  return r;
}

}  // namespace

void setSqpOption(SqpOptions& o, const std::string& text) {
  namespace ot = option_text;
  const std::string flag = "--sqp";
  const ot::KeyValue kv = ot::split(flag, text);
  const std::string& key = kv.key;
  if (key == "rti_feedback") {
    if (kv.value != "sensitivity" && kv.value != "qp")
      throw std::invalid_argument(flag + " rti_feedback=" + kv.value +
                                  ": must be sensitivity or qp");
    o.rti_feedback = kv.value == "qp" ? RtiFeedback::kQp : RtiFeedback::kSensitivity;
    return;
  }
  if (key == "rti_theta") {
    if (kv.value != "prior" && kv.value != "updated")
      throw std::invalid_argument(flag + " rti_theta=" + kv.value + ": must be prior or updated");
    o.rti_prior_theta = kv.value == "prior";
    return;
  }
  if (key == "warm_qp") {
    if (kv.value != "on" && kv.value != "off")
      throw std::invalid_argument(flag + " warm_qp=" + kv.value + ": must be on or off");
    o.warm_qps = kv.value == "on";
    return;
  }
  if (key == "rti_warmup") {
    if (kv.value != "on" && kv.value != "off")
      throw std::invalid_argument(flag + " rti_warmup=" + kv.value + ": must be on or off");
    o.rti_warm_up = kv.value == "on";
    return;
  }
  auto number = [&](double& target) { target = ot::number(flag, kv, true); };
  if (key == "tol") return number(o.tol);
  if (key == "constr_viol_tol") return number(o.constr_viol_tol);
  if (key == "dual_inf_tol") return number(o.dual_inf_tol);
  if (key == "compl_inf_tol") return number(o.compl_inf_tol);
  if (key == "qp_tol") return number(o.qp_tol);
  if (key == "qp_warm_floor") return number(o.qp_warm_floor);
  if (key == "qp_elastic") {
    o.qp_elastic_weight = ot::number(flag, kv, false);
    return;
  }
  if (key == "rti_screen") {
    o.rti_screen = ot::number(flag, kv, false);
    return;
  }
  if (key == "rti_damping") {
    o.rti_damping = ot::number(flag, kv, false);
    return;
  }
  if (key == "rti_max_violation") {
    o.rti_max_violation = ot::number(flag, kv, false);
    return;
  }
  if (key == "qp_warm_step") {
    o.qp_warm_step = ot::number(flag, kv, false);
    return;
  }
  if (key == "qp_max_iter") {
    o.qp_max_iterations = ot::wholeNumber(flag, kv, 1);
    return;
  }
  throw std::invalid_argument(
      flag + " " + text + ": unknown option '" + key +
      "' (tol, constr_viol_tol, dual_inf_tol, compl_inf_tol, qp_tol, "
      "qp_max_iter, qp_elastic, qp_warm_floor, qp_warm_step, warm_qp, rti_feedback, rti_theta, "
      "rti_warmup, rti_screen, rti_damping, rti_max_violation)");
}

// The iterate and the QP of SQP and RTI, sized for a horizon and a row count.
struct QpWorkspace {
  riccati::Iterate it;
  std::vector<QpStage> qp;
  StageQpSolver qp_solver;
  void reserve(const StageOcp& ocp) {
    const int N = ocp.horizon(), rows = ocp.rowCapacity();
    it.reserve(N, rows);
    if (static_cast<int>(qp.size()) < N + 1) qp.resize(N + 1);
    for (QpStage& q : qp)
      if (q.C.rows() != rows) {
        q.C.setZero(rows, kNw);
        for (Eigen::VectorXd* v : {&q.rl, &q.ru, &q.yl, &q.yu}) v->setZero(rows);
      }
    qp_solver.reserve(N, rows);
  }
};

struct SqpSolver::Workspace : QpWorkspace {
  double last_step = 0.0;  // the largest |Δp| of the last QP answer (the warm QPs' floor)
};

SqpSolver::SqpSolver(SqpOptions options) : options_(options), ws_(std::make_unique<Workspace>()) {}
SqpSolver::~SqpSolver() = default;

void SqpSolver::reserve(const MultipleShootingProblem& problem) { ws_->reserve(problem.stages()); }

SolveResult SqpSolver::solveOcp(const MultipleShootingProblem& problem, const PrimalDual& start,
                                const SolveRequest& request) {
  const auto t_start = Clock::now();
  const StageOcp& ocp = problem.stages();
  const SqpOptions& o = options_;
  const int N = ocp.horizon();
  Workspace& ws = *ws_;
  riccati::Iterate& it = ws.it;
  ws.reserve(ocp);
  stats_ = {};
  const bool exact = o.hessian == HessianApproximation::kExact;
  const bool warm = request.warm_start && start.hasDuals();
  // A warm solve's QPs start from the multipliers at hand, as RTI's do (SqpOptions::warm_qps);
  // a cold one's from scratch, the path of the open-loop solves to their optimum.
  const bool warm_qps = warm && o.warm_qps;
  it.initialise(ocp, start, warm, kPush, 0.0);
  auto finish = [&](SolveStatus status, const char* word, int iterations) {
    SolveResult out = it.result(problem, status, word, iterations);
    out.qp_iterations = stats_.qp_iterations;
    out.solve_time_s = since(t_start);
    return out;
  };
  if (!it.evaluate(ocp, o.hessian)) return finish(SolveStatus::kFailure, "invalid_number", 0);
  it.clipSlacks();
  double alpha_last = 0.0;
  int qp_last = 0;
  std::vector<std::pair<double, double>> filter;  // (θ, f) pairs the iterates must not enter
  double theta_ref, f_ref;
  it.merit(ocp, 0.0, ws.qp, theta_ref, f_ref);
  theta_ref = std::max(1.0, theta_ref);
  const double theta_max = 1e4 * theta_ref;
  if (log::enabled(log::Level::kDebug))
    log::debug("sqp: N = " + std::to_string(N) +
               "\n iter      objective   inf_pr   inf_du    compl    alpha  qp");
  for (int iter = 0;; ++iter) {
    const riccati::Errors e = it.errors(0.0);
    if (log::enabled(log::Level::kDebug)) {
      char line[160];
      std::snprintf(line, sizeof line, "sqp %4d %14.8e %8.2e %8.2e %8.2e %8.2e %3d", iter,
                    it.objective(ocp), e.primal, e.dual, e.compl0, alpha_last, qp_last);
      log::debug(line);
    }
    if (converged(e, o)) return finish(SolveStatus::kSuccess, "converged", iter);
    const double error = std::max({e.scaled0, e.primal, e.dual, e.compl0});
    if (iter >= request.max_iterations)
      return finish(SolveStatus::kIterationCap, "iteration_cap", iter);

    // The exact Hessian as it is when the QP is convex at its solution (the last Riccati
    // factorisation needed no regularisation; earlier ones may, before the barrier terms of the
    // active rows dominate): SQP's quadratic convergence near the solution. Otherwise the QP is
    // solved again with every stage's block projected onto the positive semidefinite cone.
    bool projected = false;
    auto solveQp = [&](bool project, bool elastic = false) {
      it.buildQp(ws.qp, project);
      projected = project;
      QpOptions qo = qpOptions(o, false, error);
      if (elastic)
        qo.elastic_weight = o.qp_elastic_weight;
      else if (warm_qps)
        qo = warmQp(qo, o, ws.last_step);
      const QpResult q = ws.qp_solver.solve(ws.qp, N, State::Zero(), qo);
      stats_.qp_iterations += q.iterations;
      qp_last = q.iterations;
      if (q.status != QpStatus::kFailure) ws.last_step = largestPositionStep(ws.qp, N);
      return q;
    };
    QpResult q = solveQp(false);
    if (exact && (q.last_regularised || q.status != QpStatus::kSolved)) {
      ++stats_.convexified;
      q = solveQp(true);
    }
    if (q.status != QpStatus::kSolved && o.qp_elastic_weight > 0.0) {
      // No solution: the linearised rows may not all hold together (a tight course's, around
      // the A* guess's hover). SNOPT's elastic mode: the QP again with the rows' violation
      // weighted in its cost; its step reduces that violation, the filter judges it.
      ++stats_.elastic;
      q = solveQp(projected, true);
      if (log::enabled(log::Level::kDebug))
        log::debug("sqp: elastic QP " + toString(q.status) + ", row violation " +
                   std::to_string(q.elastic_violation));
    }
    if (q.status == QpStatus::kFailure) {
      ++stats_.qp_failures;
      return finish(SolveStatus::kFailure, "qp_failed", iter);
    }
    // Filter line search on (θ, f) (Fletcher & Leyffer; the rules of IPOPT's filter with f in
    // place of the barrier function): a trial is taken when the filter accepts it and it reduces
    // θ or f enough, or, switching to f when θ is small and Δw descends, by Armijo on f.
    double theta0, f0;
    it.merit(ocp, 0.0, ws.qp, theta0, f0);
    double slope = it.costSlope(ws.qp);
    if (exact && !projected && theta0 <= kThetaMinFactor * theta_ref && slope > 0.0) {
      // Nearly feasible, and the unprojected QP's step does not descend: convexify.
      ++stats_.convexified;
      q = solveQp(true);
      if (q.status == QpStatus::kFailure) {
        ++stats_.qp_failures;
        return finish(SolveStatus::kFailure, "qp_failed", iter);
      }
      slope = it.costSlope(ws.qp);
    }
    const double theta_min = kThetaMinFactor * theta_ref;
    const double scale = std::max(1.0, std::abs(f0));
    double alpha = 1.0;
    bool accepted = false;
    for (; !accepted && alpha >= kAlphaMin; alpha *= 0.5) {
      ++stats_.line_search_trials;
      double theta, f;
      if (!it.merit(ocp, alpha, ws.qp, theta, f) || theta > theta_max) continue;
      bool in_filter = false;
      for (const auto& [ft, ff] : filter) in_filter = in_filter || (theta >= ft && f >= ff);
      if (in_filter) continue;
      const bool switching = slope < 0.0 && theta0 <= theta_min &&
                             alpha * std::pow(-slope, kSPhi) > std::pow(theta0, kSTheta);
      if (switching) {
        // Near the solution the decrease falls to the round-off of f: a trial that does not
        // raise f beyond it is taken too (else the search fails at the very end).
        accepted = f <= f0 + kEtaPhi * alpha * slope ||
                   (-slope <= 1e-9 * scale && f <= f0 + 1e-12 * scale);
      } else if (theta <= (1 - kGammaTheta) * theta0 || f <= f0 - kGammaPhi * theta0) {
        accepted = true;
        filter.push_back({(1 - kGammaTheta) * theta0, f0 - kGammaPhi * theta0});
      } else if (theta0 <= 1e-12 && theta <= 1e-12 && f <= f0 + 1e-12 * scale) {
        accepted = true;  // feasible to round-off, no worse: the end game
      }
      if (accepted) break;
    }
    if (!accepted) return finish(SolveStatus::kFailure, "line_search_failed", iter);
    alpha_last = alpha;
    it.applyQpStep(alpha, ws.qp);
    if (!it.evaluate(ocp, o.hessian)) return finish(SolveStatus::kFailure, "invalid_number", iter);
    it.clipSlacks();
  }
}

struct RtiSolver::Workspace : QpWorkspace {
  bool prepared = false;
  QpResult qp_result;      // kSensitivity: the QP solved in the preparation
  bool invalid = false;    // the linearisation was not finite
  double last_step = 0.0;  // the largest |Δp| of the last step's QP answer (feedback())
};

RtiSolver::RtiSolver(SqpOptions options, RiccatiOptions first)
    : options_(options), first_(first), ws_(std::make_unique<Workspace>()) {}
RtiSolver::~RtiSolver() = default;

void RtiSolver::reserve(const MultipleShootingProblem& problem) {
  first_.reserve(problem);
  ws_->reserve(problem.stages());
}

bool RtiSolver::beyondMaxViolation(const SolveResult& r) const {
  return options_.rti_max_violation > 0.0 &&
         !(r.max_constraint_violation <= options_.rti_max_violation);
}

SolveResult RtiSolver::fullSolve(const MultipleShootingProblem& problem, const PrimalDual& start,
                                 const SolveRequest& request) {
  SolveResult out = first_.solveOcp(problem, start, request);
  full_unfinished_ = !out.converged() && beyondMaxViolation(out);
  return out;
}

SolveResult RtiSolver::solveOcp(const MultipleShootingProblem& problem, const PrimalDual& start,
                                const SolveRequest& request) {
  stats_ = {};
  if (!request.warm_start || !start.hasDuals()) {
    SolveResult out = fullSolve(problem, start, request);
    // The RTI steps' workspaces are allocated here, with the full solve, not in the next step
    // (unless reserve() did it already).
    const auto t0 = Clock::now();
    ws_->reserve(problem.stages());
    const double reserve_s = since(t0);
    // The warm-up: the first RTI step after a full solve found the QP's code and workspaces out
    // of the caches and took 0.2-0.5 ms longer than the next (docs/benchmarks.md). It runs after
    // the input is known and is this step's preparation time; nothing of it reaches a result.
    if (request.steps_follow && options_.rti_warm_up && out.solution.hasDuals() &&
        out.solution.z.allFinite()) {
      prepare(problem, out.solution);
      ws_->prepared = false;
      out.prepare_time_s = out.warm_up_s = stats_.prepare_s;
      stats_ = {};
    }
    out.solve_time_s += reserve_s + out.prepare_time_s;
    stats_.prepare_s = out.prepare_time_s;
    stats_.feedback_s = out.solve_time_s - out.prepare_time_s;
    return out;
  }
  // A full solve stopped at its cap beyond rti_max_violation is continued by the interior
  // point's warm solve, as the Riccati solver continues it: an RTI step from a point that far
  // from feasible lands no nearer.
  if (full_unfinished_) {
    SolveResult out = fullSolve(problem, start, request);
    stats_.feedback_s = out.solve_time_s;
    return out;
  }
  prepare(problem, start);
  SolveResult out = feedback(problem);
  // One step is an iterate, not a solution: a plan that violates the constraints by more than
  // rti_max_violation is not applied; the step is the interior point's warm solve from the same
  // start instead, within the request's cap, as the Riccati solver's step would be (docs/ocp.md).
  if (out.status == SolveStatus::kSuccess && beyondMaxViolation(out)) {
    // (Not predicted along the interior point's last factorisation: the previous step was RTI's,
    // and that factorisation may be many steps old. A continuation, above, follows its own.)
    SolveRequest unpredicted = request;
    unpredicted.shifted = false;
    SolveResult full = fullSolve(problem, start, unpredicted);
    full.solve_time_s += out.solve_time_s;
    full.prepare_time_s = out.prepare_time_s;
    full.qp_iterations = out.qp_iterations;
    full.iterations += 1;
    full.solver_status = "rti_infeasible+" + full.solver_status;
    stats_.feedback_s = full.solve_time_s - full.prepare_time_s;  // the input waits for it
    return full;
  }
  return out;
}

void RtiSolver::prepare(const MultipleShootingProblem& problem, const PrimalDual& start) {
  const auto t0 = Clock::now();
  const StageOcp& ocp = problem.stages();
  const int N = ocp.horizon();
  Workspace& ws = *ws_;
  stats_ = {};
  ws.reserve(ocp);
  ws.it.initialise(ocp, start, start.hasDuals(), kPush, 0.0, /*start_x0=*/true);
  ws.invalid = !ws.it.evaluate(ocp, options_.hessian);
  if (!ws.invalid) {
    ws.it.clipSlacks();
    // Always convex: one QP step, no line search, no second try within the sample. (Trying the
    // exact Hessian unprojected first, as SQP does, was measured to cost steps of 40-60 ms when
    // that QP failed and had to be solved again.)
    ws.it.buildQp(ws.qp, options_.hessian == HessianApproximation::kExact, options_.rti_damping);
    if (options_.rti_feedback == RtiFeedback::kSensitivity) {
      ws.qp_result =
          ws.qp_solver.solve(ws.qp, N, State::Zero(), rtiQpOptions(options_, ws.last_step));
      stats_.qp_iterations = ws.qp_result.iterations;
      // The predictor needs the factors at the solution; a capped QP keeps its status.
      if (ws.qp_result.status != QpStatus::kFailure && !ws.qp_solver.factoriseAtSolution(ws.qp, N))
        ws.qp_result.status = QpStatus::kFailure;
    }
  }
  ws.prepared = true;
  stats_.prepare_s = since(t0);
}

SolveResult RtiSolver::feedback(const MultipleShootingProblem& problem) {
  const auto t0 = Clock::now();
  Workspace& ws = *ws_;
  if (!ws.prepared) throw std::logic_error("RtiSolver::feedback before prepare");
  ws.prepared = false;
  const StageOcp& ocp = problem.stages();
  const int N = ocp.horizon();
  SolveStatus status = SolveStatus::kFailure;
  const char* word = "invalid_number";
  if (!ws.invalid) {
    // The measured state enters only here: Δx_0 = x̂ − x_0 of the linearisation point.
    const State dx0 = ocp.initialState() - ws.it.firstState();
    QpResult q = ws.qp_result;
    const bool solve_qp = options_.rti_feedback == RtiFeedback::kQp;
    if (solve_qp) {
      q = ws.qp_solver.solve(ws.qp, N, dx0, rtiQpOptions(options_, ws.last_step));
      stats_.qp_iterations = q.iterations;
    }
    // The step that widens the next QP's screen: this QP's answer (before the predictor moves
    // it), recorded here, where a step is taken, so that the warm-up's preparation leaves it.
    ws.last_step = largestPositionStep(ws.qp, N);
    if (!solve_qp && q.status != QpStatus::kFailure) ws.qp_solver.sensitivity(ws.qp, N, dx0);
    if (q.status == QpStatus::kFailure) {
      ++stats_.qp_failures;
      word = "qp_failed";
    } else {
      ws.it.applyQpStep(1.0, ws.qp);
      status = q.status == QpStatus::kSolved ? SolveStatus::kSuccess : SolveStatus::kIterationCap;
      word = q.status == QpStatus::kSolved ? "rti_step" : "qp_iteration_cap";
    }
  }
  stats_.feedback_s = since(t0);  // u_0 is known from here on
  SolveResult out = ws.it.result(problem, status, word, 1);
  out.qp_iterations = stats_.qp_iterations;
  out.solve_time_s = stats_.prepare_s + since(t0);
  out.prepare_time_s = out.solve_time_s - stats_.feedback_s;
  return out;
}

}  // namespace quadnav
