#include "quadnav/sim/flight_files.hpp"

#include <algorithm>
#include <cmath>

#include "quadnav/report/files.hpp"
#include "quadnav/sim/identification.hpp"

namespace quadnav {

namespace {

nlohmann::json paramsJson(const Params& p) {
  nlohmann::json j = nlohmann::json::object();
  for (int i = 0; i < kNtheta; ++i) j[std::string(kParamNames[i])] = p[i];
  return j;
}

}  // namespace

nlohmann::json rtiThetaJson(const std::string& solver_name, const OcpSolver& solver) {
  if (solver_name != "rti") return nullptr;
  return solver.preparesBeforeMeasurement() ? "prior" : "updated";
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(pos);
  const double f = pos - i;
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

std::vector<std::string> stepsColumns() {
  std::vector<std::string> c{"t"};
  for (const char* pre : {"y_", "est_"})
    for (const auto& n : kStateNames) c.push_back(pre + std::string(n));
  auto params = [&c](const char* prefix, int from, int to) {
    for (int i = from; i < to; ++i) c.push_back(prefix + std::string(kParamNames[i]));
  };
  params("th_", 0, kNphysical);
  for (const char* n : {"u1", "u2", "u3", "u4", "status", "iterations", "solve_time_s", "fallback"})
    c.push_back(n);
  params("sd_", 0, kNphysical);
  for (const char* n : {"horizon", "solver_status", "step_time_s", "deadline_miss", "prepare_s",
                        "feedback_s", "qp_iterations", "nis", "measurement_rejected", "dropped",
                        "outlier", "input_source", "reseeded"})
    c.push_back(n);
  // The operating conditions came later (outputs.md: new columns go after the existing ones).
  params("th_", kNphysical, kNtheta);
  params("sd_", kNphysical, kNtheta);
  c.push_back("fault_detected");
  c.push_back("cold_restart");
  return c;
}

std::string stepsCsv(const FlightResult& r) {
  std::string s;
  for (const auto& c : stepsColumns()) s += (s.empty() ? "" : ",") + c;
  s += "\n";
  for (const StepLog& l : r.steps) {
    s += formatNumber(l.t);
    for (int i = 0; i < kNx; ++i) s += "," + formatNumber(l.y[i]);
    for (int i = 0; i < kNx; ++i) s += "," + formatNumber(l.x_est[i]);
    for (int i = 0; i < kNphysical; ++i) s += "," + formatNumber(l.th_est[i]);
    for (int i = 0; i < kNu; ++i) s += "," + formatNumber(l.u[i]);
    s += "," + std::string(toString(l.status)) + "," + std::to_string(l.iterations) + "," +
         formatNumber(l.solve_time_s) + "," + (l.fallback ? "1" : "0");
    for (int i = 0; i < kNphysical; ++i) s += "," + formatNumber(l.th_std[i]);
    s += "," + std::to_string(l.horizon) + "," + l.solver_status + "," +
         formatNumber(l.step_time_s) + "," + (l.deadline_miss ? "1" : "0") + "," +
         formatNumber(l.prepare_s) + "," + formatNumber(l.feedback_s) + "," +
         std::to_string(l.qp_iterations) + "," + formatNumber(l.nis) + "," +
         (l.measurement_rejected ? "1" : "0") + "," + (l.dropped ? "1" : "0") + "," +
         (l.outlier ? "1" : "0") + "," + l.input_source + "," + (l.reseeded ? "1" : "0");
    for (int i = kNphysical; i < kNtheta; ++i) s += "," + formatNumber(l.th_est[i]);
    for (int i = kNphysical; i < kNtheta; ++i) s += "," + formatNumber(l.th_std[i]);
    s += std::string(",") + (l.fault_detected ? "1" : "0") + "," + (l.cold_restart ? "1" : "0") +
         "\n";
  }
  return s;
}

nlohmann::json flightSummary(const Course& c, const FlightResult& r, const FlightSetup& setup) {
  using nlohmann::json;
  const FlightVerdict& v = r.verdict;
  const Params& truth = r.final_params;  // physical parameters constant, conditions at the end
  const Params th_hat = r.steps.empty() ? c.vehicle.params : r.steps.back().th_est;
  std::vector<double> step_times, feedback_times, nis;
  for (const auto& s : r.steps) {
    step_times.push_back(s.step_time_s);
    feedback_times.push_back(s.feedback_s);
    if (std::isfinite(s.nis)) nis.push_back(s.nis);
  }
  // Identification judged by what matters: the combinations that enter f, and the prediction
  // error on the true trajectory at the control steps.
  const auto comb_true = identifiableCombinations(truth),
             comb_hat = identifiableCombinations(th_hat),
             comb_nom = identifiableCombinations(c.vehicle.params);
  json ident = json::object();
  for (std::size_t i = 0; i < comb_true.size(); ++i)
    ident[std::string(kIdentifiableNames[i])] = {
        {"true", comb_true[i]}, {"estimated", comb_hat[i]}, {"nominal", comb_nom[i]}};
  std::vector<State> xs;
  std::vector<Input> us;
  for (std::size_t k = 0; k < r.steps.size(); ++k) {
    xs.push_back(r.plant.x[k * setup.plant_substeps]);
    us.push_back(r.plant.u[k * setup.plant_substeps]);
  }
  xs.push_back(r.plant.x.back());
  const double dt = c.timing.sample_time;
  const int one_second = std::max(1, static_cast<int>(std::lround(1.0 / dt)));
  json failures = json::array();
  for (const auto& f : v.failures) failures.push_back(f);
  return json{
      {"success", v.success},
      {"failures", failures},
      {"reached_at_s", v.reached_at_s ? json(*v.reached_at_s) : json(nullptr)},
      {"min_clearance_m", v.clearance.min_clearance},
      {"min_obstacle_clearance_m",
       c.obstacles.empty() ? json(nullptr) : json(v.clearance.min_obstacle_clearance)},
      {"min_wall_clearance_m", v.clearance.min_wall_clearance},
      {"max_target_error_m", v.max_target_error},
      {"effort", v.effort},
      {"max_total_thrust", v.max_total_thrust},
      {"total_thrust_limit", c.vehicle.limits.total_thrust_max},
      {"total_thrust_excess", v.total_thrust_excess},
      {"total_thrust_limit_steps", v.thrust_limit_steps},
      {"compute",
       {{"total_s", setup.planner_s + r.compute_total_s},
        {"planner_s", setup.planner_s},
        {"step_median_s", percentile(step_times, 0.5)},
        {"step_p99_s", percentile(step_times, 0.99)},
        {"step_max_s", percentile(step_times, 1.0)},
        {"feedback_median_s", percentile(feedback_times, 0.5)},
        {"feedback_p99_s", percentile(feedback_times, 0.99)},
        {"feedback_max_s", percentile(feedback_times, 1.0)},
        {"fallbacks", r.fallbacks},
        {"deadline_misses", r.deadline_misses},
        {"max_consecutive_fallbacks", r.max_consecutive_fallbacks},
        {"reseeds", r.reseeds},
        {"cold_restarts", r.cold_restarts},
        {"capped_iterates_applied", r.capped_applied},
        {"presolve_s", r.presolve_s},
        {"presolve_iterations", r.presolve_iterations},
        {"presolve_status", r.presolve_status.empty() ? json(nullptr) : json(r.presolve_status)},
        {"riccati_threads",
         setup.riccati_threads > 0 ? json(setup.riccati_threads) : json(nullptr)}}},
      {"safe", v.safe()},
      {"tumbled_at_s", v.tumbled_at_s ? json(*v.tumbled_at_s) : json(nullptr)},
      {"violation_input", r.violation_input.empty() ? json(nullptr) : json(r.violation_input)},
      {"estimator",
       {{"measurements_rejected", r.measurements_rejected},
        {"faults_detected", r.faults_detected},
        {"reinitialisations", r.estimator_reinitialisations},
        {"outliers_injected", r.outliers},
        {"dropouts", r.dropouts},
        {"nis_median", percentile(nis, 0.5)},
        {"nis_p99", percentile(nis, 0.99)},
        {"input_noise", setup.ekf_input_noise}}},
      {"params_true", paramsJson(truth)},
      {"params_estimated", paramsJson(th_hat)},
      {"identifiable", ident},
      {"prediction_error",
       {{"one_step",
         {{"estimated", predictionError(xs, us, th_hat, dt, 1)},
          {"nominal", predictionError(xs, us, c.vehicle.params, dt, 1)}}},
        {"one_second",
         {{"estimated", predictionError(xs, us, th_hat, dt, one_second)},
          {"nominal", predictionError(xs, us, c.vehicle.params, dt, one_second)}}}}},
      {"control", setup.control},
      {"seed", setup.seed},
      {"perturb", setup.perturb >= 0 ? json(setup.perturb) : json(nullptr)},
      {"noise", setup.noise},
      {"input_noise", setup.input_noise},
      {"course", c.name},
      {"course_file", setup.course_file},
      {"steps", r.steps.size()}};
}

}  // namespace quadnav
