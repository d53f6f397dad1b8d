#include "control_options.hpp"

#include <sched.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

#include "commands.hpp"
#include "limits.hpp"
#include "quadnav/common/log.hpp"
#include "quadnav/planning/initial_guess.hpp"
#include "quadnav/report/files.hpp"
#include "validators.hpp"

namespace quadnav::app {

void addControlOptions(CLI::App* cmd, ControlArgs& a, bool with_mpc) {
  cmd->add_option("--solver", a.solver,
                  "riccati (structure-exploiting interior point, the default), ipopt, sqp (SQP "
                  "to convergence on the Riccati QP core) or rti (one SQP step per control "
                  "step; docs/ocp.md says when to use which)")
      ->check(CLI::IsMember({"riccati", "ipopt", "sqp", "rti"}))
      ->capture_default_str();
  cmd->add_option("--hessian", a.hessian,
                  "Hessian of the riccati, sqp and rti solvers: exact or gauss-newton (no "
                  "curvature of the dynamics and the obstacles); default exact, for rti "
                  "gauss-newton")
      ->check(CLI::IsMember({"exact", "gauss-newton"}));
  cmd->add_option("--riccati", a.riccati,
                  "Riccati solver option key=value (repeatable), e.g. tol=1e-8 (docs/ocp.md)");
  cmd->add_option("--sqp", a.sqp,
                  "SQP/RTI option key=value (repeatable), e.g. qp_tol=1e-8 (docs/ocp.md)");
  cmd->add_option("--ipopt", a.ipopt, "IPOPT option key=value (repeatable), e.g. tol=1e-8");
  cmd->add_option("--effort-weight", a.effort_weight,
                  "Weight of the control effort in the cost [1/N^2] (0 allowed)")
      ->check(nonNegative())
      ->capture_default_str();
  cmd->add_option("--rate-weight", a.rate_weight, "Weight of the body-rate regularisation")
      ->check(nonNegative())
      ->capture_default_str();
  cmd->add_option("--sharpness", a.sharpness, "Sharpness of the obstacle smooth maximum [1/m]")
      ->check(positive())
      ->capture_default_str();
  cmd->add_option("--terminal-margin", a.terminal_margin,
                  "Terminal window starts this many steps before the target time")
      ->check(nonNegative())
      ->capture_default_str();
  cmd->add_option("--terminal-first-node", a.terminal_first_node,
                  "The terminal window binds from this node of each plan on (1: from the first "
                  "after the measured state)")
      ->check(positive())
      ->capture_default_str();
  cmd->add_option("--terminal-scale", a.terminal_scale,
                  "Half-width of the NMPC's terminal window as a fraction of the target "
                  "tolerance (the margin left to estimation error and disturbances)")
      ->check(between(0.01, 1.0))
      ->capture_default_str();
  cmd->add_option("--tilt-max", a.tilt_max, "Bound on |roll| and |pitch| [rad]")
      ->check(positive())
      ->capture_default_str();
  cmd->add_option("--guess", a.guess, "Initial guess: astar (the design) or straight")
      ->check(CLI::IsMember({"astar", "straight"}))
      ->capture_default_str();
  cmd->add_option("--resolution", a.resolution, "A* grid resolution [m]")
      ->check(positive())
      ->capture_default_str();
  cmd->add_option("--max-iter", a.cold_iterations, "Iteration cap of a cold solve")
      ->check(positive())
      ->capture_default_str();
  if (with_mpc) {
    cmd->add_option("--warm-iter", a.warm_iterations, "Iteration cap of a warm-started solve")
        ->check(positive())
        ->capture_default_str();
    cmd->add_option("--horizon", a.horizon, "shrinking (to T_t + T_e, the design) or receding")
        ->check(CLI::IsMember({"shrinking", "receding"}))
        ->capture_default_str();
    cmd->add_option("--horizon-length", a.horizon_length, "Intervals of the receding horizon")
        ->check(positive())
        ->capture_default_str();
    cmd->add_option("--min-horizon", a.min_horizon, "The shrinking horizon never gets shorter")
        ->check(positive())
        ->capture_default_str();
    cmd->add_option("--delay", a.delay,
                    "When a computed input reaches the rotors: none (at once), STEPS (that many "
                    "samples later, with the state predicted over them) or measured (after the "
                    "step's measured compute time; not deterministic)")
        ->capture_default_str();
    cmd->add_option("--rotor-fault", a.rotor_fault,
                    "Rotor I (1-4) delivers F x its command from time T on: I:F@T, e.g. "
                    "2:0.8@3.0 (the EKF is not told)");
    cmd->add_option("--wind", a.wind,
                    "Wind of this mean speed [m/s] in a random horizontal direction, with gusts "
                    "(acts through drag)")
        ->check(between(0.0, 20.0))
        ->capture_default_str();
    cmd->add_option("--outliers", a.outliers,
                    "Probability that a measurement is a gross outlier (the EKF's chi2 gate "
                    "rejects it)")
        ->check(between(0.0, 1.0))
        ->capture_default_str();
    cmd->add_option("--dropout", a.dropout,
                    "Probability that a measurement is lost (the EKF predicts through it)")
        ->check(between(0.0, 1.0))
        ->capture_default_str();
    cmd->add_option("--input-noise", a.input_noise, "Std of a disturbance on each rotor thrust [N]")
        ->check(nonNegative());
    cmd->add_option("--ekf-input-noise", a.ekf_input_noise,
                    "Std of the thrust disturbance the EKF assumes [N] (default: --input-noise)")
        ->check(nonNegative());
    cmd->add_option("--estimate", a.estimate,
                    "Operating conditions the EKF estimates beside the 9 physical parameters "
                    "(comma-separated): rotors (each rotor's effectiveness: absorbs a weakened "
                    "rotor), wind (the air's velocity: absorbs a steady wind); the NMPC plans with "
                    "the estimates")
        ->delimiter(',')
        ->check(CLI::IsMember({"rotors", "wind"}));
    cmd->add_option("--presolve", a.presolve,
                    "Solve the first step's problem before t = 0, the vehicle waiting at the "
                    "start, with up to this many iterations (0: no, the first step is a cold "
                    "solve); its time counts in the total, not as a control step")
        ->check(nonNegative())
        ->capture_default_str();
    cmd->add_flag("--no-warm-start", a.no_warm_start,
                  "Start every solve from the shifted primal only");
  }
  cmd->add_option("--log-level", a.log_level, "error, warning, info or debug")
      ->check(CLI::IsMember({"error", "warning", "info", "debug"}))
      ->capture_default_str();
}

std::string hessianFor(const ControlArgs& a) {
  return a.hessian.empty() ? defaultHessian(a.solver) : a.hessian;
}

void applyLogLevel(const ControlArgs& a) {
  log::Level l;
  if (!log::parseLevel(a.log_level, l)) throw UsageError("--log-level " + a.log_level);
  log::setLevel(l);
}

IpoptSettings ipoptSettings(const ControlArgs& a) {
  IpoptSettings s = defaultIpoptSettings();
  try {
    for (const auto& kv : a.ipopt) s.options.push_back(parseIpoptOption(kv));
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  return s;
}

namespace {
// The cores this process may run on: its affinity mask (taskset, a cgroup's cpuset), or the
// machine's count where the mask cannot be read.
int availableCores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

// The Riccati solver's options from --riccati, with the threads' default of riccatiThreads().
RiccatiOptions riccatiOptions(const ControlArgs& a) {
  RiccatiOptions o;
  o.threads = a.batch_run ? 1 : std::clamp(availableCores(), 1, 2);
  for (const auto& kv : a.riccati) setRiccatiOption(o, kv);
  return o;
}
}  // namespace

int riccatiThreads(const ControlArgs& a) {
  if (!takesRiccatiOptions(a.solver)) return 0;
  try {
    return riccatiOptions(a).threads;
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
}

nlohmann::json riccatiThreadsJson(const ControlArgs& a) {
  const int t = riccatiThreads(a);
  return t > 0 ? nlohmann::json(t) : nlohmann::json(nullptr);
}

std::unique_ptr<OcpSolver> makeSolver(const ControlArgs& a) {
  if (!a.riccati.empty() && !takesRiccatiOptions(a.solver))
    throw UsageError("--riccati applies to --solver riccati (and rti's first solve), not " +
                     a.solver);
  if (!a.ipopt.empty() && a.solver != "ipopt")
    throw UsageError("--ipopt applies to --solver ipopt, not " + a.solver);
  if (!a.sqp.empty() && a.solver != "sqp" && a.solver != "rti")
    throw UsageError("--sqp applies to --solver sqp or rti, not " + a.solver);
  if (a.solver == "ipopt" && hessianFor(a) != "exact")
    throw UsageError("--hessian " + a.hessian +
                     " applies to the riccati, sqp and rti solvers (IPOPT: --ipopt "
                     "hessian_approximation=limited-memory)");
  try {
    const RiccatiOptions o = riccatiOptions(a);
    SqpOptions q;
    for (const auto& kv : a.sqp) setSqpOption(q, kv);
    return makeOcpSolver(a.solver, hessianFor(a), o, q,
                         a.solver == "ipopt" ? ipoptSettings(a) : defaultIpoptSettings());
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
}

void prepareOutputDirectory(const std::string& dir, const std::vector<std::string>& run_files) {
  try {
    ensureDirectory(dir);
  } catch (const std::runtime_error& e) {
    throw UsageError(e.what());
  }
  // Found now, not after the flight: a directory the program cannot write into.
  const std::filesystem::path probe = std::filesystem::path(dir) / ".quadnav-write-test";
  {
    std::ofstream f(probe);
    if (!f) throw UsageError(dir + ": cannot write into this directory");
  }
  std::error_code ec;
  std::filesystem::remove(probe, ec);
  // The files an earlier run left go, so no report of another flight stays beside new logs.
  for (const auto& name : run_files) std::filesystem::remove(std::filesystem::path(dir) / name, ec);
}

NmpcOptions nmpcOptions(const ControlArgs& a) {
  NmpcOptions o;
  o.ocp.effort_weight = a.effort_weight;
  o.ocp.rate_weight = a.rate_weight;
  o.ocp.obstacle_sharpness = a.sharpness;
  o.ocp.terminal_margin_steps = a.terminal_margin;
  o.ocp.terminal_first_node = a.terminal_first_node;
  o.ocp.terminal_tolerance_scale = a.terminal_scale;
  o.ocp.tilt_max = a.tilt_max;
  o.cold_max_iterations = a.cold_iterations;
  o.warm_max_iterations = a.warm_iterations;
  o.horizon = a.horizon == "receding" ? HorizonMode::kReceding : HorizonMode::kShrinking;
  o.receding_length = a.horizon_length;
  o.min_horizon = a.min_horizon;
  o.warm_start = !a.no_warm_start;
  return o;
}

void applyControlOptions(const ControlArgs& a, ClosedLoopOptions& o) {
  o.nmpc = nmpcOptions(a);
  o.presolve_iterations = a.presolve;
  try {
    setDelay(o, a.delay);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--delay ") + e.what());
  }
  if (!a.rotor_fault.empty()) try {
      setRotorFault(o.faults, a.rotor_fault);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--rotor-fault ") + e.what());
    }
  o.faults.wind_speed = a.wind;
  o.faults.outlier_prob = a.outliers;
  o.faults.dropout_prob = a.dropout;
  o.input_noise = a.input_noise;
  o.ekf.input_noise = a.ekf_input_noise >= 0.0 ? a.ekf_input_noise : a.input_noise;
  for (const std::string& e : a.estimate) setEstimated(o.ekf, e);  // CLI11 checked the words
}

std::string estimateText(const ControlArgs& a) {
  EkfOptions e;
  for (const std::string& word : a.estimate) setEstimated(e, word);
  return estimatedText(e);
}

namespace {
// A value as a shell word: as it is when it needs no quoting (the options' values do not).
std::string shellWord(const std::string& s) {
  const bool plain = !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) ||
           std::string("_.=:@,+-/").find(c) != std::string::npos;
  });
  if (plain) return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
}  // namespace

std::string controlFlags(const ControlArgs& a) {
  const ControlArgs d;
  std::string f;
  auto word = [&](const char* flag, const std::string& v, const std::string& dv) {
    if (v != dv) f += std::string(" ") + flag + " " + shellWord(v);
  };
  auto number = [&](const char* flag, double v, double dv) {
    if (v != dv) f += std::string(" ") + flag + " " + formatNumber(v);  // reads back exactly
  };
  word("--guess", a.guess, d.guess);
  word("--solver", a.solver, d.solver);
  word("--hessian", a.hessian, d.hessian);
  for (const std::string& kv : a.riccati) f += " --riccati " + shellWord(kv);
  for (const std::string& kv : a.sqp) f += " --sqp " + shellWord(kv);
  for (const std::string& kv : a.ipopt) f += " --ipopt " + shellWord(kv);
  number("--effort-weight", a.effort_weight, d.effort_weight);
  number("--rate-weight", a.rate_weight, d.rate_weight);
  number("--sharpness", a.sharpness, d.sharpness);
  number("--terminal-margin", a.terminal_margin, d.terminal_margin);
  number("--terminal-first-node", a.terminal_first_node, d.terminal_first_node);
  number("--terminal-scale", a.terminal_scale, d.terminal_scale);
  number("--tilt-max", a.tilt_max, d.tilt_max);
  number("--resolution", a.resolution, d.resolution);
  number("--max-iter", a.cold_iterations, d.cold_iterations);
  number("--warm-iter", a.warm_iterations, d.warm_iterations);
  word("--horizon", a.horizon, d.horizon);
  number("--horizon-length", a.horizon_length, d.horizon_length);
  number("--min-horizon", a.min_horizon, d.min_horizon);
  if (a.no_warm_start) f += " --no-warm-start";
  number("--presolve", a.presolve, d.presolve);
  word("--delay", a.delay, d.delay);
  word("--rotor-fault", a.rotor_fault, d.rotor_fault);
  number("--wind", a.wind, d.wind);
  number("--outliers", a.outliers, d.outliers);
  number("--dropout", a.dropout, d.dropout);
  number("--input-noise", a.input_noise, d.input_noise);
  number("--ekf-input-noise", a.ekf_input_noise, d.ekf_input_noise);
  if (!a.estimate.empty()) f += " --estimate " + estimateText(a);
  return f;
}

nlohmann::json faultsJson(const ControlArgs& a) {
  return {{"rotor_fault",
           a.rotor_fault.empty() ? nlohmann::json(nullptr) : nlohmann::json(a.rotor_fault)},
          {"wind_mps", a.wind},
          {"outliers", a.outliers},
          {"dropout", a.dropout}};
}

bool firstGuess(const Course& c, const ControlArgs& a, PlanResult& plan, Trajectory& guess,
                std::string& why) {
  Polyline path;
  if (a.guess == "astar") {
    PlannerOptions po;
    po.grid.resolution = a.resolution;
    plan = planWithinLimits(c, po);
    if (!plan.solved()) {
      why = plan.message;
      return false;
    }
    path = plan.path;
    if (!plan.collision.empty())
      std::cerr << "warning: the A* " << coarseGridMessage(plan, a.resolution)
                << "; the first solve starts from it\n";
  }
  guess = courseGuess(c, path, a.terminal_margin);
  return true;
}

StateNoise parseNoise(const std::string& s) {
  try {
    return measurementNoiseFrom(s);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--noise ") + e.what());
  }
}

}  // namespace quadnav::app
