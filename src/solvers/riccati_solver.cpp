#include "quadnav/solvers/riccati_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "option_text.hpp"
#include "quadnav/common/log.hpp"
#include "quadnav/solvers/stage_pool.hpp"
#include "riccati_iterate.hpp"

namespace quadnav {

namespace {

// IPOPT's constants (Wächter & Biegler 2006), under IPOPT's option names where it has them.
constexpr double kKappaEps = 10.0;  // barrier_tol_factor
constexpr double kKappaMu = 0.2;    // mu_linear_decrease_factor
constexpr double kThetaMu = 1.5;    // mu_superlinear_decrease_power
constexpr double kGammaTheta = 1e-5;
constexpr double kGammaPhi = 1e-8;
constexpr double kDeltaSwitch = 1.0;
constexpr double kSTheta = 1.1;
constexpr double kSPhi = 2.3;
constexpr double kEtaPhi = 1e-8;
constexpr double kGammaAlpha = 0.05;
constexpr double kKappaSoc = 0.99;      // kappa_soc
constexpr double kDeltaFirst = 1e-4;    // first_hessian_perturbation
constexpr double kDeltaMin = 1e-20;     // min_hessian_perturbation
constexpr double kDeltaMax = 1e40;      // max_hessian_perturbation
constexpr double kDeltaIncFirst = 100;  // perturb_inc_fact_first
constexpr double kDeltaInc = 8;         // perturb_inc_fact
constexpr double kDeltaDec = 1.0 / 3;   // perturb_dec_fact
constexpr double kRefineBelowMu = 1e-6;
constexpr double kScreenPoint = 0.5, kScreenStep = 0.25;  // of the screen radius
constexpr int kMaxThreads = 64;

struct FilterEntry {
  double theta, phi;
};

// IPOPT's monotone barrier update.
double monotoneDecrease(double mu, double mu_min) {
  return std::max(mu_min, std::min(kKappaMu * mu, std::pow(mu, kThetaMu)));
}

// The last barrier parameter above mu_min on the monotone rule's path from mu_init (1.5e-4 at
// the defaults: 0.1, 0.02, 2.8e-3, 1.5e-4, then 1e-4): where a converged monotone solve
// typically stops.
double lastMonotoneAboveFloor(double mu_init, double mu_min) {
  double mu = mu_init;
  while (mu > mu_min && monotoneDecrease(mu, mu_min) > mu_min) mu = monotoneDecrease(mu, mu_min);
  return mu;
}

bool acceptableToFilter(const std::vector<FilterEntry>& f, double theta, double phi) {
  for (const auto& e : f)
    if (theta >= e.theta && phi >= e.phi) return false;
  return true;
}

// Whether an option of scope s holds in a solve of `request`.
bool inScope(Scope s, const SolveRequest& request) {
  return s == Scope::kOn || (s == Scope::kInLoop && request.steps_follow) ||
         (s == Scope::kAlone && !request.steps_follow);
}

// A scope option's value: on, off, or `word` (loop or alone) for `partial`.
Scope scopeValue(const std::string& flag, const option_text::KeyValue& kv, const char* word,
                 Scope partial) {
  if (kv.value == "on") return Scope::kOn;
  if (kv.value == "off") return Scope::kOff;
  if (kv.value == word) return partial;
  throw std::invalid_argument(flag + " " + kv.key + "=" + kv.value + ": must be " + word +
                              ", on or off");
}

}  // namespace

void setRiccatiOption(RiccatiOptions& o, const std::string& text) {
  namespace ot = option_text;
  const std::string flag = "--riccati";
  const ot::KeyValue kv = ot::split(flag, text);
  const std::string& key = kv.key;
  auto number = [&](double& target) { target = ot::number(flag, kv, true); };
  if (key == "tol") return number(o.tol);
  if (key == "constr_viol_tol") return number(o.constr_viol_tol);
  if (key == "dual_inf_tol") return number(o.dual_inf_tol);
  if (key == "compl_inf_tol") return number(o.compl_inf_tol);
  if (key == "acceptable_tol") return number(o.acceptable_tol);
  if (key == "mu_init") return number(o.mu_init);
  if (key == "warm_mu_init") return number(o.warm_mu_init);
  if (key == "bound_push") return number(o.bound_push);
  if (key == "warm_bound_push") return number(o.warm_bound_push);
  if (key == "warm_max_infeasibility") return number(o.warm_max_infeasibility);
  if (key == "predictor_radius") return number(o.predictor_radius);
  if (key == "screen_radius") return number(o.screen_radius);
  if (key == "warm_predictor") {
    if (kv.value != "on" && kv.value != "off")
      throw std::invalid_argument(flag + " warm_predictor=" + kv.value + ": must be on or off");
    o.warm_predictor = kv.value == "on";
    return;
  }
  if (key == "slack_reset" || key == "screen") {
    (key == "screen" ? o.screen : o.slack_reset) = scopeValue(flag, kv, "loop", Scope::kInLoop);
    return;
  }
  if (key == "constr_mult_init") {
    o.constr_mult_init = scopeValue(flag, kv, "alone", Scope::kAlone);
    return;
  }
  if (key == "constr_mult_init_max") {
    o.constr_mult_init_max = ot::number(flag, kv, false);
    return;
  }
  if (key == "mu_strategy") {
    if (kv.value != "loop" && kv.value != "probing" && kv.value != "monotone")
      throw std::invalid_argument(flag + " mu_strategy=" + kv.value +
                                  ": must be loop, probing or monotone");
    o.mu_strategy = kv.value == "probing"    ? MuStrategy::kProbing
                    : kv.value == "monotone" ? MuStrategy::kMonotone
                                             : MuStrategy::kInLoop;
    return;
  }
  if (key == "acceptable_iter") {
    o.acceptable_iter = ot::wholeNumber(flag, kv, 0);
    return;
  }
  if (key == "max_soc") {
    o.max_soc = ot::wholeNumber(flag, kv, 0);
    return;
  }
  if (key == "cold_restarts") {
    o.cold_restarts = ot::wholeNumber(flag, kv, 0);
    return;
  }
  if (key == "threads") {
    o.threads = ot::wholeNumber(flag, kv, 1);
    if (o.threads > kMaxThreads)
      throw std::invalid_argument(flag + " " + text + ": at most " + std::to_string(kMaxThreads) +
                                  " threads");
    return;
  }
  throw std::invalid_argument(
      flag + " " + text + ": unknown option '" + key +
      "' (tol, constr_viol_tol, dual_inf_tol, compl_inf_tol, "
      "acceptable_tol, acceptable_iter, max_soc, cold_restarts, mu_init, warm_mu_init, "
      "bound_push, warm_bound_push, constr_mult_init, constr_mult_init_max, "
      "warm_max_infeasibility, warm_predictor, predictor_radius, "
      "screen, screen_radius, slack_reset, mu_strategy, "
      "threads)");
}

struct RiccatiSolver::Workspace {
  explicit Workspace(int threads) : pool(threads) {}
  riccati::Iterate it, backup;
  std::vector<RiccatiStage> kkt, residual;
  using Step = RiccatiStep;
  // A step kept aside: Mehrotra's probing's for the monotone rule's μ, or the full step while
  // second-order corrections are tried.
  std::vector<Step> step_at_mu;
  std::vector<Step> prediction;  // warm_predictor's step, stage by stage of the new horizon
  // The last solve's factorisation in kkt (its horizon; −1: none to predict from) and its
  // result's x_1, from which a shifted warm start is predicted.
  int factor_N = -1;
  State factor_x1 = State::Zero();
  std::vector<FilterEntry> filter;
  StagePool pool;
};

RiccatiSolver::RiccatiSolver(RiccatiOptions options)
    : options_(options),
      ws_(std::make_unique<Workspace>(std::clamp(options.threads, 1, kMaxThreads))) {}

RiccatiSolver::~RiccatiSolver() = default;

void RiccatiSolver::reserve(const MultipleShootingProblem& problem) {
  const StageOcp& ocp = problem.stages();
  const int N = ocp.horizon();
  Workspace& ws = *ws_;
  ws.it.reserve(N, ocp.rowCapacity());
  ws.it.setPool(&ws.pool);  // (a one-thread pool runs its loops inline)
  if (static_cast<int>(ws.kkt.size()) < N + 1) {
    ws.kkt.resize(N + 1);
    ws.residual.resize(N + 1);
    ws.step_at_mu.resize(N + 1);
    ws.prediction.resize(N + 1);
  }
}

SolveResult RiccatiSolver::solveOcp(const MultipleShootingProblem& problem, const PrimalDual& start,
                                    const SolveRequest& request) {
  using Clock = std::chrono::steady_clock;
  const auto t_start = Clock::now();
  const StageOcp& ocp = problem.stages();
  const RiccatiOptions& o = options_;
  const int N = ocp.horizon();
  Workspace& ws = *ws_;
  riccati::Iterate& it = ws.it;
  reserve(problem);
  stats_ = {};

  bool warm = request.warm_start && start.hasDuals();
  // A warm start resumes at the barrier parameter where the solve of its point stopped: far
  // above warm_mu_init when that solve was cut off at its cap.
  double mu = warm ? std::max(o.warm_mu_init, start.barrier) : o.mu_init;
  stats_.initial_mu = mu;
  const double mu_min = o.tol / 10.0;
  const bool reset = inScope(o.slack_reset, request);
  it.setSlackReset(reset);
  it.setScreen(inScope(o.screen, request) ? o.screen_radius : 0.0);
  const bool probe_cold = o.mu_strategy == MuStrategy::kProbing ||
                          (o.mu_strategy == MuStrategy::kInLoop && request.steps_follow);
  bool probing = !warm && probe_cold;
  // The tangential predictor: the previous solve's last Riccati gains carry x̂ − x_1 through
  // its stages 1, 2, …, which are this horizon's 0, 1, … (the shift). Not beyond
  // predictor_radius, where the linearisation misleads (docs/ocp.md).
  const int prev_N = ws.factor_N;
  ws.factor_N = -1;
  const bool debug = log::enabled(log::Level::kDebug);
  const int n_pred = std::min(N + 1, prev_N);
  const bool can_predict = o.warm_predictor && warm && request.shifted && prev_N >= 2 &&
                           (N == prev_N - 1 || N == prev_N);
  const State dx = ocp.initialState() - ws.factor_x1;
  const double departure = can_predict ? dx.cwiseAbs().maxCoeff() : 0.0;
  const bool predict = can_predict && departure <= o.predictor_radius;
  if (predict) riccatiSensitivity(ws.kkt, prev_N, 1, n_pred, dx, ws.prediction);
  it.initialise(ocp, start, warm, warm ? o.warm_bound_push : o.bound_push, mu);
  stats_.rows_left_out = it.rowsLeftOut();
  if (predict) {
    const double alpha = it.predict(ocp, ws.prediction, n_pred, o.warm_bound_push);
    stats_.predicted = true;
    if (debug)
      log::debug("riccati: warm start predicted from |x̂ − x_1| = " + std::to_string(departure) +
                 ", alpha = " + std::to_string(alpha));
  } else if (can_predict && debug) {
    log::debug("riccati: not predicted: |x̂ − x_1| = " + std::to_string(departure) +
               " beyond predictor_radius");
  }
  bool factorised = false;  // below: kkt holds a factorisation of this solve

  SolveResult out;
  bool restarted_cold = false;  // below: a warm start too far from feasible
  auto finish = [&](SolveStatus status, const char* word) {
    out = it.result(problem, status, word, out.iterations);
    out.restarted_cold = restarted_cold;
    // Where a warm start from this point resumes. A probed solve can end at mu_min, and the warm
    // steps after it then started below where they start after a monotone solve, and took
    // more iterations (step 1 of 120 random flights: +1 to +3 in most).
    out.solution.barrier = probing ? std::max(mu, lastMonotoneAboveFloor(o.mu_init, mu_min)) : mu;
    stats_.final_mu = mu;
    if (factorised && status != SolveStatus::kFailure && out.solution.z.allFinite()) {
      ws.factor_N = N;
      ws.factor_x1 = it.stateAt(1);
    }
    out.solve_time_s = std::chrono::duration<double>(Clock::now() - t_start).count();
    if (log::enabled(log::Level::kDebug))
      log::debug("riccati: " + std::string(word) + " after " + std::to_string(out.iterations) +
                 " iterations");
    return out;
  };
  if (!it.evaluate(ocp, o.hessian)) return finish(SolveStatus::kFailure, "invalid_number");
  // IPOPT's least-squares multipliers for a cold start; the Hessian again with them.
  if (!warm && inScope(o.constr_mult_init, request) &&
      it.leastSquaresMultipliers(ws.kkt, o.constr_mult_init_max) && !it.evaluate(ocp, o.hessian))
    return finish(SolveStatus::kFailure, "invalid_number");
  // A warm start far from feasible (after a large change of θ̂, say) is poorly centred for the
  // new problem: at its small μ the solve crawls, and its cold retry starts over. Solve it cold
  // from its primal point at once.
  if (const double inf_pr = warm ? it.errors(mu).primal : 0.0; inf_pr > o.warm_max_infeasibility) {
    if (log::enabled(log::Level::kDebug))
      log::debug("riccati: warm start's primal infeasibility " + std::to_string(inf_pr) +
                 " above warm_max_infeasibility: cold from its primal point");
    warm = false;
    restarted_cold = true;
    stats_.predicted = false;
    mu = o.mu_init;
    stats_.initial_mu = mu;
    probing = probe_cold;
    it.initialise(ocp, PrimalDual{start.z, {}, {}, {}}, false, o.bound_push, mu);
    stats_.rows_left_out = it.rowsLeftOut();
    if (!it.evaluate(ocp, o.hessian)) return finish(SolveStatus::kFailure, "invalid_number");
  }

  // Rows left out come back at the accepted points that are within kScreenPoint·R of them
  // (taken into the next step), and before a step that could come within kScreenStep·R (the
  // step computed again with them).
  auto admitNear = [&] {
    if (const int n = it.admitRows(ocp, 0.0, ws.kkt, mu, o.bound_push, kScreenPoint); n > 0) {
      stats_.rows_admitted += n;
      ws.filter.clear();
      if (debug) log::debug("riccati: " + std::to_string(n) + " rows put back at the new point");
    }
  };
  ws.filter.clear();
  double theta, phi;
  it.measures(mu, theta, phi);
  phi += it.objective(ocp);
  const double theta_max = 1e4 * std::max(1.0, theta);
  const double theta_min = 1e-4 * std::max(1.0, theta);
  double delta_last = 0.0;
  int acceptable_count = 0;
  if (debug)
    log::debug("riccati: N = " + std::to_string(N) + ", " + (warm ? "warm" : "cold") +
               " start, mu = " + std::to_string(mu) + (reset ? ", slack reset" : "") + ", " +
               std::to_string(stats_.rows_left_out) + " rows left out" +
               "\n iter    objective    inf_pr   inf_du lg(mu) lg(rg) alpha_du alpha_pr ls");
  double alpha_pr = 0.0, alpha_du = 0.0, delta = 0.0;
  int ls = 0;
  // The Newton step with inertia correction (regularised until every stage's R̄ is positive
  // definite), Mehrotra's probing and the refinement; false when no regularisation helps.
  const State dx0 = State::Zero();  // x_0 = x̂ holds from the start
  auto newtonStep = [&]() -> bool {
    it.condense(mu, ws.kkt);
    delta = 0.0;
    int bad = riccatiSolve(ws.kkt, N, dx0, 0.0, &ws.pool);
    if (bad >= 0) {
      delta = delta_last == 0.0 ? kDeltaFirst : std::max(kDeltaMin, kDeltaDec * delta_last);
      for (;;) {
        ++stats_.inertia_corrections;
        bad = riccatiSolve(ws.kkt, N, dx0, delta, &ws.pool);
        if (bad < 0) break;
        delta *= delta_last == 0.0 ? kDeltaIncFirst : kDeltaInc;
        if (delta > kDeltaMax) return false;
      }
      delta_last = delta;
    }
    factorised = true;
    // Mehrotra's probing (cold solves): the affine step (μ = 0) from the same factorisation
    // says how far complementarity can fall; μ goes to σ μ_avg, σ = (μ_aff / μ_avg)³, when that
    // is below the monotone rule's μ. The step is affine in μ, so the step for the new μ is
    // interpolated from the two. Not where the Hessian needed regularising: there the steps are
    // poor: probing there too took the flyover's solve to 66 iterations against 43.
    if (probing && delta == 0.0 && mu > mu_min) {
      for (int k = 0; k <= N; ++k) ws.step_at_mu[k] = {ws.kkt[k].dw, ws.kkt[k].lambda};
      it.condenseGradient(0.0, ws.kkt);
      riccatiResolve(ws.kkt, N, dx0);
      it.recoverStep(0.0, ws.kkt);
      const double mu_avg = it.meanComplementarity(0.0, 0.0, ws.kkt);
      const double mu_aff =
          it.meanComplementarity(it.maxPrimalStep(1.0, ws.kkt), it.maxDualStep(1.0), ws.kkt);
      const double probed =
          mu_avg > 0.0 ? std::max(mu_min, mu_avg * std::pow(mu_aff / mu_avg, 3)) : mu;
      const double f = probed / mu;  // of the way from the affine step to the monotone μ's
      for (int k = 0; k <= N; ++k) {
        RiccatiStage& q = ws.kkt[k];
        if (f < 1.0) {
          q.dw += f * (ws.step_at_mu[k].dw - q.dw);
          q.lambda += f * (ws.step_at_mu[k].lambda - q.lambda);
        } else {
          q.dw = ws.step_at_mu[k].dw;
          q.lambda = ws.step_at_mu[k].lambda;
        }
      }
      if (f < 1.0) {
        mu = probed;
        ws.filter.clear();
        ++stats_.probing_steps;
      }
      if (mu < kRefineBelowMu) it.condenseGradient(mu, ws.kkt);  // the refinement's residual
    }
    // Near a tight solution the condensed system is ill-conditioned (Σ = z/s grows like 1/μ):
    // one step of iterative refinement there, as IPOPT refines its steps. (At the default
    // tolerances μ stays above this and the refinement changes nothing measurable.)
    if (mu < kRefineBelowMu) riccatiRefine(ws.kkt, ws.residual, N, dx0, delta);
    it.recoverStep(mu, ws.kkt);
    return true;
  };

  for (int iter = 0;; ++iter) {
    riccati::Errors e = it.errors(mu);
    if (debug) {
      char line[160];
      std::snprintf(line, sizeof line, "%5d %13.7e %8.2e %8.2e %6.2f %6.2f %8.2e %8.2e %2d", iter,
                    it.objective(ocp), e.primal, e.dual, std::log10(mu),
                    delta > 0 ? std::log10(delta) : -99.0, alpha_du, alpha_pr, ls);
      log::debug(line);
    }
    out.iterations = iter;
    if (e.scaled0 <= o.tol && e.primal <= o.constr_viol_tol && e.dual <= o.dual_inf_tol &&
        e.compl0 <= o.compl_inf_tol)
      return finish(SolveStatus::kSuccess, "converged");
    const bool acceptable = e.scaled0 <= o.acceptable_tol && e.primal <= 1e-2 && e.compl0 <= 1e-2;
    acceptable_count = acceptable ? acceptable_count + 1 : 0;
    if (o.acceptable_iter > 0 && acceptable_count >= o.acceptable_iter)
      return finish(SolveStatus::kAcceptable, "acceptable");
    if (iter >= request.max_iterations) return finish(SolveStatus::kIterationCap, "iteration_cap");

    // Monotone barrier update (Fiacco–McCormick), possibly several times at once.
    bool mu_changed = false;
    while (e.scaledMu <= kKappaEps * mu && mu > mu_min) {
      mu = monotoneDecrease(mu, mu_min);
      e = it.errors(mu);
      mu_changed = true;
    }
    if (mu_changed) ws.filter.clear();

    // The Newton step, computed again when rows left out are put back for it.
    double tau = 0.0, alpha_max = 0.0;
    for (;;) {
      if (!newtonStep()) return finish(SolveStatus::kFailure, "regularisation_failed");
      tau = std::max(0.99, 1.0 - mu);
      alpha_max = it.maxPrimalStep(tau, ws.kkt);
      const int admitted = it.admitRows(ocp, alpha_max, ws.kkt, mu, o.bound_push, kScreenStep);
      if (admitted == 0) break;
      stats_.rows_admitted += admitted;
      ws.filter.clear();
      if (debug)
        log::debug("riccati: " + std::to_string(admitted) + " rows put back before the step");
    }
    // Filter line search (IPOPT's, with its second-order corrections; no restoration phase).
    alpha_du = it.maxDualStep(tau);
    it.measures(mu, theta, phi);
    phi += it.objective(ocp);
    const double slope = it.barrierSlope(mu, ws.kkt);
    double alpha = alpha_max;
    bool accepted = false;
    ls = 0;
    // Whether a trial point (θ_t, φ_t) of a step of length a is accepted; the filter grows
    // when it is accepted for its θ or φ rather than by the Armijo condition.
    auto acceptTrial = [&](bool finite, double theta_t, double phi_t, double a) {
      if (!finite || theta_t > theta_max || !acceptableToFilter(ws.filter, theta_t, phi_t))
        return false;
      const bool switching = slope < 0.0 && theta <= theta_min &&
                             a * std::pow(-slope, kSPhi) > kDeltaSwitch * std::pow(theta, kSTheta);
      if (switching) return phi_t <= phi + kEtaPhi * a * slope;  // Armijo on φ
      if (theta_t <= (1 - kGammaTheta) * theta || phi_t <= phi - kGammaPhi * theta) {
        ws.filter.push_back({(1 - kGammaTheta) * theta, phi - kGammaPhi * theta});
        return true;
      }
      return false;
    };
    // IPOPT's second-order correction of a rejected full step: the same KKT matrix with the
    // constraint values α c(w) + c(w_t), up to max_soc times while each lowers θ by κ_soc.
    // True with the corrected step in kkt and its lengths in alpha, alpha_du; otherwise the
    // step is as it was. (Not with rows left out: a corrected step has not been checked
    // against them.)
    auto secondOrderCorrection = [&](double alpha0, double theta_t) {
      if (o.max_soc == 0 || theta_t < theta || it.rowsLeftOut() > 0) return false;
      for (int k = 0; k <= N; ++k) ws.step_at_mu[k] = {ws.kkt[k].dw, ws.kkt[k].lambda};
      double theta_old = theta, a = alpha0;
      bool ok = false;
      for (int p = 0; p < o.max_soc && !ok; ++p) {
        it.correct(a, p == 0, ws.kkt);
        it.condenseGradient(mu, ws.kkt);
        riccatiResolve(ws.kkt, N, dx0);
        it.recoverStep(mu, ws.kkt);
        a = it.maxPrimalStep(tau, ws.kkt);
        ++ls;
        ++stats_.line_search_trials;
        ++stats_.second_order_corrections;
        double theta_s, phi_s;
        const bool finite = it.trial(ocp, a, mu, ws.kkt, theta_s, phi_s);
        ok = acceptTrial(finite, theta_s, phi_s, alpha0);
        if (!ok && !(finite && theta_s <= kKappaSoc * theta_old)) break;
        theta_old = theta_s;
      }
      it.endCorrection();
      if (ok) {
        alpha = a;
        alpha_du = it.maxDualStep(tau);
        return true;
      }
      for (int k = 0; k <= N; ++k) {
        ws.kkt[k].dw = ws.step_at_mu[k].dw;
        ws.kkt[k].lambda = ws.step_at_mu[k].lambda;
      }
      it.recoverStep(mu, ws.kkt);
      return false;
    };
    if (it.relativeStepSize(ws.kkt) < 10 * std::numeric_limits<double>::epsilon()) {
      accepted = true;
    } else {
      double alpha_min = kGammaTheta;
      if (slope < 0.0) {
        alpha_min = std::min(kGammaTheta, kGammaPhi * theta / -slope);
        if (theta <= theta_min)
          alpha_min = std::min(alpha_min,
                               kDeltaSwitch * std::pow(theta, kSTheta) / std::pow(-slope, kSPhi));
      }
      alpha_min *= kGammaAlpha;
      while (!accepted && alpha >= alpha_min) {
        const bool first = ls == 0;
        ++ls;
        ++stats_.line_search_trials;
        double theta_t, phi_t;
        const bool finite = it.trial(ocp, alpha, mu, ws.kkt, theta_t, phi_t);
        accepted = acceptTrial(finite, theta_t, phi_t, alpha);
        if (!accepted && first && finite) accepted = secondOrderCorrection(alpha, theta_t);
        if (!accepted) alpha *= 0.5;
      }
    }
    if (!accepted) {
      // IPOPT's soft restoration: take the step to the boundary fraction if it reduces the
      // primal-dual error of the barrier problem; otherwise give up on this point.
      ws.backup = it;
      it.accept(alpha_max, alpha_du, mu, ws.kkt);
      admitNear();
      const bool better =
          it.evaluate(ocp, o.hessian) && it.errors(mu).scaledMu <= (1.0 - 1e-4) * e.scaledMu;
      if (!better) {
        it = ws.backup;
        // Neither a step nor the soft restoration: the multipliers are what misleads (after
        // the least-squares ones of a cold start, the forest's Hessian needed δ up to 45 and
        // the steps shrank to 2e-5). Start cold again from the point.
        if (stats_.cold_restarts >= o.cold_restarts)
          return finish(SolveStatus::kFailure, "line_search_failed");
        ++stats_.cold_restarts;
        it.restartCold(ocp, mu, o.bound_push);
        if (!it.evaluate(ocp, o.hessian)) return finish(SolveStatus::kFailure, "invalid_number");
        ws.filter.clear();
        delta = delta_last = 0.0;
        alpha_pr = alpha_du = 0.0;  // (logged: no step)
        ls = 0;
        if (debug) log::debug("riccati: line search failed: restarted cold from the point");
        continue;
      }
      ++stats_.soft_restorations;
      ls = -ls;  // logged negative: a soft-restoration step
      alpha_pr = alpha_max;
      ws.filter.push_back({(1 - kGammaTheta) * theta, phi - kGammaPhi * theta});
      continue;
    }
    alpha_pr = alpha;
    it.accept(alpha, alpha_du, mu, ws.kkt);
    admitNear();
    if (!it.evaluate(ocp, o.hessian)) return finish(SolveStatus::kFailure, "invalid_number");
  }
}

}  // namespace quadnav
