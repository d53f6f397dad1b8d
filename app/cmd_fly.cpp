// `quadnav fly [COURSE] [--perturb P] [--seed S] [--out DIR]`: the closed loop, end to end.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "commands.hpp"
#include "control_options.hpp"
#include "limits.hpp"
#include "quadnav/course/course_reader.hpp"
#include "quadnav/report/csv.hpp"
#include "quadnav/report/files.hpp"
#include "quadnav/report/flight_report.hpp"
#include "quadnav/sim/closed_loop.hpp"
#include "quadnav/sim/identification.hpp"

namespace quadnav::app {

namespace {

struct FlyArgs {
  std::string course;
  std::string out;
  double perturb = -1.0;  // < 0: the course's true_vehicle (or its vehicle)
  bool perturb_gravity = false;
  std::uint64_t seed = 1;
  std::string noise = "default";
  double input_noise = 0.0;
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

std::string stepsCsv(const FlightResult& r) {
  std::string s = "t";
  for (const char* pre : {"y_", "est_"})
    for (const auto& n : kStateNames) s += "," + std::string(pre) + std::string(n);
  for (const auto& n : kParamNames) s += ",th_" + std::string(n);
  s += ",u1,u2,u3,u4,status,iterations,solve_time_s,fallback";
  for (const auto& n : kParamNames) s += ",sd_" + std::string(n);
  s += ",horizon,solver_status,step_time_s,deadline_miss\n";
  for (const StepLog& l : r.steps) {
    s += formatNumber(l.t);
    for (int i = 0; i < kNx; ++i) s += "," + formatNumber(l.y[i]);
    for (int i = 0; i < kNx; ++i) s += "," + formatNumber(l.x_est[i]);
    for (int i = 0; i < kNtheta; ++i) s += "," + formatNumber(l.th_est[i]);
    for (int i = 0; i < kNu; ++i) s += "," + formatNumber(l.u[i]);
    s += "," + std::string(toString(l.status)) + "," + std::to_string(l.iterations) + "," +
         formatNumber(l.solve_time_s) + "," + (l.fallback ? "1" : "0");
    for (int i = 0; i < kNtheta; ++i) s += "," + formatNumber(l.th_std[i]);
    s += "," + std::to_string(l.horizon) + "," + l.solver_status + "," +
         formatNumber(l.step_time_s) + "," + (l.deadline_miss ? "1" : "0") + "\n";
  }
  return s;
}

nlohmann::json paramsJson(const Params& p) {
  nlohmann::json j = nlohmann::json::object();
  for (int i = 0; i < kNtheta; ++i) j[std::string(kParamNames[i])] = p[i];
  return j;
}

int runFly(FlyArgs a) {
  applyLogLevel(a.control);
  if (a.course.empty()) a.course = defaultCoursePath();
  const Course c = loadLimitedCourse(a.course);
  if (a.out.empty()) a.out = "quadnav-out/" + c.name;
  ClosedLoopOptions opt;
  applyControlOptions(a.control, opt);
  opt.noise = parseNoise(a.noise);
  opt.input_noise = a.input_noise;
  opt.seed = a.seed;
  opt.use_estimator = !a.no_estimator;
  if (a.perturb > 1.0) throw UsageError("--perturb must be in [0, 1]");
  const std::unique_ptr<OcpSolver> solver = makeSolver(a.control);
  prepareOutputDirectory(a.out);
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
  const FlightResult r = flyClosedLoop(c, truth, guess, opt, *solver);
  const double total_s = plan_s + r.compute_total_s;

  std::vector<double> step_times;
  for (const auto& s : r.steps) step_times.push_back(s.step_time_s);
  const FlightVerdict& v = r.verdict;
  const Params th_hat = r.steps.empty() ? c.vehicle.params : r.steps.back().th_est;

  // Console summary.
  std::printf("course   %s: %d control steps of %.3g s, perturbation %s, seed %llu, noise %s\n",
              c.name.c_str(), static_cast<int>(r.steps.size()), c.timing.sample_time,
              a.perturb >= 0
                  ? (std::to_string(static_cast<int>(a.perturb * 100 + 0.5)) + " %").c_str()
                  : (c.has_true_vehicle ? "course true_vehicle" : "none"),
              static_cast<unsigned long long>(a.seed), a.noise.c_str());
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
      "fallbacks %d, capped iterates applied %d\n",
      total_s, plan_s, 1e3 * percentile(step_times, 0.5), 1e3 * percentile(step_times, 0.99),
      1e3 * percentile(step_times, 1.0), r.fallbacks, r.capped_applied);
  std::printf("solver   %s%s, delay %s; deadline misses (step compute > T_s) %d of %d%s\n",
              a.control.solver.c_str(),
              a.control.solver == "riccati" ? (", " + a.control.hessian + " Hessian").c_str() : "",
              a.control.delay.c_str(), r.deadline_misses, static_cast<int>(r.steps.size()),
              opt.delay == DelayMode::kMeasured
                  ? " (measured delay: the flight depends on this machine's timing)"
                  : "");
  std::printf("params   %-12s %12s %12s %8s\n", "", "true", "estimated", "error");
  for (int i = 0; i < kNtheta; ++i)
    std::printf("         %-12s %12.6g %12.6g %+7.2f%%\n", std::string(kParamNames[i]).c_str(),
                truth[i], th_hat[i], 100.0 * (th_hat[i] / truth[i] - 1.0));
  // Identification judged by what matters: combinations that enter f, and prediction error
  // on the true trajectory at the control steps.
  const auto comb_true = identifiableCombinations(truth),
             comb_hat = identifiableCombinations(th_hat),
             comb_nom = identifiableCombinations(c.vehicle.params);
  nlohmann::json ident = nlohmann::json::object();
  std::printf("identifiable combinations     true    estimated  (nominal error)\n");
  for (std::size_t i = 0; i < comb_true.size(); ++i) {
    std::printf("         %-26s %10.5g %+7.2f%%  (%+7.2f%%)\n",
                std::string(kIdentifiableNames[i]).c_str(), comb_true[i],
                100.0 * (comb_hat[i] / comb_true[i] - 1.0),
                100.0 * (comb_nom[i] / comb_true[i] - 1.0));
    ident[std::string(kIdentifiableNames[i])] = {
        {"true", comb_true[i]}, {"estimated", comb_hat[i]}, {"nominal", comb_nom[i]}};
  }
  std::vector<State> xs;
  std::vector<Input> us;
  for (std::size_t k = 0; k < r.steps.size(); ++k) {
    xs.push_back(r.plant.x[k * opt.plant_substeps]);
    us.push_back(r.plant.u[k * opt.plant_substeps]);
  }
  xs.push_back(r.plant.x.back());
  const int one_second = std::max(1, static_cast<int>(std::lround(1.0 / c.timing.sample_time)));
  const double e1h = predictionError(xs, us, th_hat, c.timing.sample_time, 1),
               e1n = predictionError(xs, us, c.vehicle.params, c.timing.sample_time, 1),
               e10h = predictionError(xs, us, th_hat, c.timing.sample_time, one_second),
               e10n = predictionError(xs, us, c.vehicle.params, c.timing.sample_time, one_second);
  std::printf(
      "prediction error with estimated / nominal parameters: one step %.3g / %.3g, 1 s %.3g / "
      "%.3g\n",
      e1h, e1n, e10h, e10n);

  // Files.
  nlohmann::json failures = nlohmann::json::array();
  for (const auto& f : v.failures) failures.push_back(f);
  nlohmann::json summary{
      {"success", v.success},
      {"failures", failures},
      {"reached_at_s", v.reached_at_s ? nlohmann::json(*v.reached_at_s) : nlohmann::json(nullptr)},
      {"min_clearance_m", v.clearance.min_clearance},
      {"min_obstacle_clearance_m", c.obstacles.empty()
                                       ? nlohmann::json(nullptr)
                                       : nlohmann::json(v.clearance.min_obstacle_clearance)},
      {"min_wall_clearance_m", v.clearance.min_wall_clearance},
      {"max_target_error_m", v.max_target_error},
      {"effort", v.effort},
      {"max_total_thrust", v.max_total_thrust},
      {"total_thrust_limit", c.vehicle.limits.total_thrust_max},
      {"total_thrust_excess", v.total_thrust_excess},
      {"total_thrust_limit_steps", v.thrust_limit_steps},
      {"compute",
       {{"total_s", total_s},
        {"planner_s", plan_s},
        {"step_median_s", percentile(step_times, 0.5)},
        {"step_p99_s", percentile(step_times, 0.99)},
        {"step_max_s", percentile(step_times, 1.0)},
        {"fallbacks", r.fallbacks},
        {"deadline_misses", r.deadline_misses},
        {"max_consecutive_fallbacks", r.max_consecutive_fallbacks},
        {"capped_iterates_applied", r.capped_applied}}},
      {"params_true", paramsJson(truth)},
      {"params_estimated", paramsJson(th_hat)},
      {"identifiable", ident},
      {"prediction_error",
       {{"one_step", {{"estimated", e1h}, {"nominal", e1n}}},
        {"one_second", {{"estimated", e10h}, {"nominal", e10n}}}}},
      {"control",
       {{"solver", a.control.solver},
        {"hessian", a.control.solver == "riccati" ? nlohmann::json(a.control.hessian)
                                                  : nlohmann::json(nullptr)},
        {"delay", a.control.delay},
        {"deterministic", opt.delay != DelayMode::kMeasured},
        {"terminal_margin_steps", a.control.terminal_margin},
        {"guess", a.control.guess},
        {"horizon", a.control.horizon},
        {"estimator", !a.no_estimator}}},
      {"seed", a.seed},
      {"perturb", a.perturb >= 0 ? nlohmann::json(a.perturb) : nlohmann::json(nullptr)},
      {"noise", a.noise},
      {"input_noise", a.input_noise},
      {"course", c.name},
      {"course_file", a.course},
      {"steps", r.steps.size()}};
  std::vector<double> tp(r.first_plan.x.size());
  for (std::size_t k = 0; k < tp.size(); ++k) tp[k] = k * r.first_plan.dt;
  writeFileAtomic(a.out + "/plant.csv", stateInputCsv(r.plant.t, r.plant.x, r.plant.u));
  writeFileAtomic(a.out + "/steps.csv", stepsCsv(r));
  writeFileAtomic(a.out + "/plan0.csv", stateInputCsv(tp, r.first_plan.x, r.first_plan.u));
  writeFileAtomic(a.out + "/path.csv", pointsCsv(plan.path));
  writeFileAtomic(a.out + "/course.json", courseToJson(c).dump(2) + "\n");
  writeFileAtomic(a.out + "/summary.json", summary.dump(2) + "\n");
  std::printf(
      "wrote    %s/{plant.csv, steps.csv, summary.json, path.csv, plan0.csv, course.json}\n",
      a.out.c_str());
  if (assets) {
    writeFlightReport(a.out, *assets);
    std::printf("report   %s/report.html (overview image %s/overview.svg)\n", a.out.c_str(),
                a.out.c_str());
  }
  return v.success ? kExitOk : kExitMissionFailed;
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
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_flag("--perturb-gravity", a->perturb_gravity, "Perturb gravity too");
  cmd->add_option("--seed", a->seed, "Seed of the perturbation and the noise")
      ->capture_default_str();
  cmd->add_option("--noise", a->noise, "Measurement noise: none, default, or a scale factor K")
      ->capture_default_str();
  cmd->add_option("--input-noise", a->input_noise, "Std of a disturbance on each rotor thrust [N]")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--no-report", a->no_report, "Do not write report.html and overview.svg");
  cmd->add_flag("--no-estimator", a->no_estimator,
                "Feed the NMPC the raw measurement and nominal parameters (no EKF)");
  addControlOptions(cmd, a->control, true);
  cmd->callback([&action, a] { action = [a] { return runFly(*a); }; });
}

}  // namespace quadnav::app
