// `quadnav fly [COURSE] [--perturb P] [--seed S] [--out DIR]`: the closed loop, end to end.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "commands.hpp"
#include "control_options.hpp"
#include "limits.hpp"
#include "quadnav/common/log.hpp"
#include "quadnav/course/course_reader.hpp"
#include "quadnav/course/course_warnings.hpp"
#include "quadnav/report/csv.hpp"
#include "quadnav/report/files.hpp"
#include "quadnav/report/flight_report.hpp"
#include "quadnav/sim/closed_loop.hpp"
#include "quadnav/sim/flight_files.hpp"
#include "quadnav/sim/identification.hpp"
#include "validators.hpp"

namespace quadnav::app {

namespace {

struct FlyArgs {
  std::string course;
  std::string out;
  double perturb = -1.0;  // < 0: the course's true_vehicle (or its vehicle)
  bool perturb_gravity = false;
  std::uint64_t seed = 1;
  std::string noise = "default";
  bool no_estimator = false;
  bool no_report = false;
  ControlArgs control;
};

std::string defaultCoursePath() {
  // Next to the program (build/quadnav → courses/default.json), else the source tree.
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto p = exe.parent_path().parent_path() / "courses" / "default.json";
    if (std::filesystem::exists(p)) return p.string();
  }
  return std::string(QUADNAV_SOURCE_DIR) + "/courses/default.json";
}

// The closed loop's options from the arguments (a UsageError for a bad one).
ClosedLoopOptions flightOptions(const FlyArgs& a) {
  ClosedLoopOptions opt;
  applyControlOptions(a.control, opt);
  opt.noise = parseNoise(a.noise);
  opt.seed = a.seed;
  opt.use_estimator = !a.no_estimator;
  if (a.perturb > 1.0) throw UsageError("--perturb must be in [0, 1]");
  return opt;
}

// Progress on a terminal only (step k/N, elapsed, ETA), on one line rewritten in place.
std::function<void(int, int)> progressLine() {
  if (isatty(STDERR_FILENO) == 0) return {};
  const auto t0 = std::chrono::steady_clock::now();
  return [t0](int k, int n) {
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr, "\rflying   step %d/%d, %.1f s elapsed, ETA %.1f s   ", k, n, el,
                 el / k * (n - k));
    if (k == n) std::fprintf(stderr, "\r%70s\r", "");
  };
}

// What summary.json says about the run's set-up.
FlightSetup flightSetup(const FlyArgs& a, const ClosedLoopOptions& opt, const OcpSolver& solver,
                        double plan_s) {
  FlightSetup setup;
  setup.course_file = a.course;
  setup.perturb = a.perturb;
  setup.seed = a.seed;
  setup.noise = a.noise;
  setup.input_noise = opt.input_noise;
  setup.ekf_input_noise = opt.ekf.input_noise;
  setup.planner_s = plan_s;
  setup.plant_substeps = opt.plant_substeps;
  setup.riccati_threads = riccatiThreads(a.control);
  setup.control = {{"solver", a.control.solver},
                   {"hessian", a.control.solver != "ipopt" ? nlohmann::json(hessianFor(a.control))
                                                           : nlohmann::json(nullptr)},
                   {"delay", a.control.delay},
                   {"presolve", a.control.presolve},
                   {"rti_theta", rtiThetaJson(a.control.solver, solver)},
                   {"deterministic", opt.delay != DelayMode::kMeasured},
                   {"terminal_margin_steps", a.control.terminal_margin},
                   {"terminal_first_node", a.control.terminal_first_node},
                   {"terminal_scale", a.control.terminal_scale},
                   {"guess", a.control.guess},
                   {"horizon", a.control.horizon},
                   {"estimator", !a.no_estimator},
                   {"estimate", estimateText(a.control)},
                   {"faults", faultsJson(a.control)}};
  return setup;
}

// The console summary of a flight.
void printFlight(const Course& c, const FlyArgs& a, const ClosedLoopOptions& opt,
                 const FlightResult& r, const nlohmann::json& summary, double plan_s) {
  const nlohmann::json& cs = summary["compute"];
  const FlightVerdict& v = r.verdict;
  const Params th_hat = r.steps.empty() ? c.vehicle.params : r.steps.back().th_est;
  const Params& truth = r.final_params;

  if (v.success)
    std::printf("result   SUCCESS: reached at t = %.2f s, held through %.2f s\n", *v.reached_at_s,
                c.timing.target_time + c.timing.hold_time);
  else
    for (const auto& f : v.failures) std::printf("result   FAILED: %s\n", f.c_str());
  std::printf(
      "flight   min clearance %.4f m, max target error in window %.4f m, effort %.4g N^2, "
      "max total thrust %.3f N\n",
      v.clearance.min_clearance, v.max_target_error, v.effort, v.max_total_thrust);
  std::printf(
      "compute  total %.3f s (A* %.3f s), per step median %.1f ms, p99 %.1f ms, max %.1f ms; "
      "fallbacks %d, capped iterates applied %d, cold restarts %d\n",
      cs["total_s"].get<double>(), plan_s, 1e3 * cs["step_median_s"].get<double>(),
      1e3 * cs["step_p99_s"].get<double>(), 1e3 * cs["step_max_s"].get<double>(), r.fallbacks,
      r.capped_applied, r.cold_restarts);
  if (!r.presolve_status.empty())
    std::printf("presolve %d iterations, %.1f ms before t = 0 (%s); counted in the total\n",
                r.presolve_iterations, 1e3 * r.presolve_s, r.presolve_status.c_str());
  std::string detail;
  if (a.control.solver != "ipopt") detail = ", " + hessianFor(a.control) + " Hessian";
  if (const int t = riccatiThreads(a.control); t > 0)
    detail += ", " + std::to_string(t) + (t == 1 ? " thread" : " threads");
  std::printf("solver   %s%s, delay %s; deadline misses (step compute > T_s) %d of %d%s\n",
              a.control.solver.c_str(), detail.c_str(), a.control.delay.c_str(), r.deadline_misses,
              static_cast<int>(r.steps.size()),
              opt.delay == DelayMode::kMeasured
                  ? " (measured delay: the flight depends on this machine's timing)"
                  : "");
  if (a.control.solver == "rti" || a.control.solver == "sqp") {
    std::vector<double> prep, qp;
    int full = 0;  // RTI: steps after the first that the interior point solved (more than one
                   // iteration: a retry, or a plan beyond rti_max_violation; docs/ocp.md)
    for (std::size_t k = 0; k < r.steps.size(); ++k) {
      prep.push_back(r.steps[k].prepare_s);
      qp.push_back(r.steps[k].qp_iterations);
      full += k > 0 && r.steps[k].iterations > 1;
    }
    const std::string by_interior_point =
        a.control.solver == "rti"
            ? "; steps after the first solved by the interior point " + std::to_string(full)
            : "";
    const nlohmann::json& when = summary["control"]["rti_theta"];
    const char* prepared = when == "prior"     ? " (before the measurement: rti_theta=prior)"
                           : when == "updated" ? " (after the EKF update: rti_theta=updated)"
                                               : "";
    std::printf(
        "phases   feedback median %.2f ms, p99 %.2f ms, max %.2f ms; preparation median %.2f ms%s; "
        "QP iterations per step median %.0f, max %.0f%s\n",
        1e3 * cs["feedback_median_s"].get<double>(), 1e3 * cs["feedback_p99_s"].get<double>(),
        1e3 * cs["feedback_max_s"].get<double>(), 1e3 * percentile(prep, 0.5), prepared,
        percentile(qp, 0.5), percentile(qp, 1.0), by_interior_point.c_str());
  }
  std::printf("params   %-12s %12s %12s %8s\n", "", "true", "estimated", "error");
  for (int i = 0; i < kNphysical; ++i)
    std::printf("         %-12s %12.6g %12.6g %+7.2f%%\n", std::string(kParamNames[i]).c_str(),
                truth[i], th_hat[i], 100.0 * (th_hat[i] / truth[i] - 1.0));
  if (opt.ekf.estimate_rotors || opt.ekf.estimate_wind) {
    std::printf("conditions (at the end)   true    estimated\n");
    for (int i = kNphysical; i < kNtheta; ++i)
      if ((i < kWindN && opt.ekf.estimate_rotors) || (i >= kWindN && opt.ekf.estimate_wind))
        std::printf("         %-12s %12.4g %12.4g\n", std::string(kParamNames[i]).c_str(), truth[i],
                    th_hat[i]);
  }
  std::printf("identifiable combinations     true    estimated  (nominal error)\n");
  for (const auto& name : kIdentifiableNames) {
    const nlohmann::json& e = summary["identifiable"][std::string(name)];
    const double t = e["true"].get<double>();
    std::printf("         %-26s %10.5g %+7.2f%%  (%+7.2f%%)\n", std::string(name).c_str(), t,
                100.0 * (e["estimated"].get<double>() / t - 1.0),
                100.0 * (e["nominal"].get<double>() / t - 1.0));
  }
  const nlohmann::json& pe = summary["prediction_error"];
  std::printf(
      "prediction error with estimated / nominal parameters: one step %.3g / %.3g, 1 s %.3g / "
      "%.3g\n",
      pe["one_step"]["estimated"].get<double>(), pe["one_step"]["nominal"].get<double>(),
      pe["one_second"]["estimated"].get<double>(), pe["one_second"]["nominal"].get<double>());
}

// The run's files (docs/spec/outputs.md), each written whole.
void writeFlightFiles(const std::string& out, const Course& c, const FlightResult& r,
                      const PlanResult& plan, const nlohmann::json& summary) {
  std::vector<double> tp(r.first_plan.x.size());
  for (std::size_t k = 0; k < tp.size(); ++k) tp[k] = k * r.first_plan.dt;
  writeFileAtomic(out + "/plant.csv", stateInputCsv(r.plant.t, r.plant.x, r.plant.u));
  writeFileAtomic(out + "/steps.csv", stepsCsv(r));
  writeFileAtomic(out + "/plan0.csv", stateInputCsv(tp, r.first_plan.x, r.first_plan.u));
  writeFileAtomic(out + "/path.csv", pointsCsv(plan.path));
  writeFileAtomic(out + "/course.json", courseToJson(c).dump(2) + "\n");
  writeFileAtomic(out + "/summary.json", summary.dump(2) + "\n");
  std::printf(
      "wrote    %s/{plant.csv, steps.csv, summary.json, path.csv, plan0.csv, course.json}\n",
      out.c_str());
}

int runFly(FlyArgs a) {
  applyLogLevel(a.control);
  if (a.course.empty()) a.course = defaultCoursePath();
  const Course c = loadLimitedCourse(a.course);
  if (a.out.empty()) a.out = "quadnav-out/" + c.name;
  ClosedLoopOptions opt = flightOptions(a);
  const std::unique_ptr<OcpSolver> solver = makeSolver(a.control);
  // Looked up before flying, so a missing installation is said at once; the flight still runs.
  std::optional<ReportAssets> assets;
  if (!a.no_report) try {
      assets = loadReportAssets();
    } catch (const std::runtime_error& e) {
      std::cerr << "warning: no report will be written: " << e.what() << "\n";
    }
  const Params truth = flightParams(c, a.perturb, a.perturb_gravity, a.seed);

  const auto t0 = std::chrono::steady_clock::now();
  PlanResult plan;
  Trajectory guess;
  std::string why;
  if (!firstGuess(c, a.control, plan, guess, why)) {
    std::cerr << a.course << ": " << why << "\n";
    return kExitMissionFailed;
  }
  const double plan_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // After planning (a grid over --max-grid-cells is bad input, which writes nothing), before
  // the flight.
  prepareOutputDirectory(a.out, {"plant.csv", "steps.csv", "summary.json", "path.csv", "plan0.csv",
                                 "course.json", "report.html", "overview.svg"});
  std::printf("course   %s: %d control steps of %.3g s, perturbation %s, seed %llu, noise %s\n",
              c.name.c_str(), c.timing.totalSteps(), c.timing.sample_time,
              a.perturb >= 0
                  ? (std::to_string(static_cast<int>(a.perturb * 100 + 0.5)) + " %").c_str()
                  : (c.has_true_vehicle ? "course true_vehicle" : "none"),
              static_cast<unsigned long long>(a.seed), a.noise.c_str());
  for (const std::string& w : timingWarnings(c, opt.nmpc.ocp.terminal_margin_steps))
    log::warning(w);
  if (opt.input_noise > 0.0 || opt.ekf.input_noise > 0.0)
    std::printf("         input noise %.3g N per rotor, the EKF assumes %.3g N\n", opt.input_noise,
                opt.ekf.input_noise);
  std::fflush(stdout);
  opt.progress = progressLine();
  const FlightResult r = flyClosedLoop(c, truth, guess, opt, *solver);
  const nlohmann::json summary = flightSummary(c, r, flightSetup(a, opt, *solver, plan_s));
  printFlight(c, a, opt, r, summary, plan_s);
  writeFlightFiles(a.out, c, r, plan, summary);
  if (assets && r.steps.empty()) {
    std::printf("report   none: the flight ended before its first control period did\n");
  } else if (assets) {
    writeFlightReport(a.out, *assets);
    std::printf("report   %s/report.html (overview image %s/overview.svg)\n", a.out.c_str(),
                a.out.c_str());
  }
  return r.verdict.success ? kExitOk : kExitMissionFailed;
}

}  // namespace

void addFlyCommand(CLI::App& app, Action& action) {
  auto* cmd =
      app.add_subcommand("fly", "Fly the closed loop (NMPC + EKF) against a perturbed plant");
  auto a = std::make_shared<FlyArgs>();
  cmd->add_option("course", a->course, "Course file (default: the bundled courses/default.json)");
  cmd->add_option("--out", a->out, "Output directory (default: quadnav-out/<course name>)");
  cmd->add_option("--perturb", a->perturb,
                  "Draw the plant's parameters 1-8 uniformly within +-P of nominal (e.g. 0.2)")
      ->check(between(0.0, 1.0));
  cmd->add_flag("--perturb-gravity", a->perturb_gravity, "Perturb gravity too");
  cmd->add_option("--seed", a->seed, "Seed of the perturbation and the noise")
      ->capture_default_str();
  cmd->add_option("--noise", a->noise, "Measurement noise: none, default, or a scale factor K")
      ->capture_default_str();
  cmd->add_flag("--no-report", a->no_report, "Do not write report.html and overview.svg");
  cmd->add_flag("--no-estimator", a->no_estimator,
                "Feed the NMPC the raw measurement and nominal parameters (no EKF)");
  addControlOptions(cmd, a->control, true);
  cmd->callback([&action, a] { action = [a] { return runFly(*a); }; });
}

}  // namespace quadnav::app
