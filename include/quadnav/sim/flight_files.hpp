#pragma once
// The files a flight writes (docs/spec/outputs.md): steps.csv and summary.json, built here once
// for the program (`quadnav fly`), the Python module and the report's reader.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "quadnav/course/course.hpp"
#include "quadnav/ocp/ocp_solver.hpp"
#include "quadnav/sim/closed_loop.hpp"

namespace quadnav {

/// How a flight was set up, as summary.json records it.
struct FlightSetup {
  std::string course_file;  ///< where the course came from ("" when not a file)
  double perturb = -1.0;    ///< < 0: the course's true_vehicle
  std::uint64_t seed = 1;
  std::string noise = "default";
  double input_noise = 0.0;
  double ekf_input_noise = 0.0;  ///< what the EKF assumes of it (EkfOptions::input_noise)
  double planner_s = 0.0;        ///< A* time, added to the compute total
  nlohmann::json control;        ///< the controller's settings (solver, hessian, delay, …)
  int plant_substeps = 10;
  int riccati_threads = 0;  ///< the Riccati solver's threads, compute.riccati_threads (0: null)
};

/// summary.json's control.rti_theta: "prior" or "updated" for `--solver rti` (the θ̂ its
/// preparation takes, from `solver`), null for the other solvers.
nlohmann::json rtiThetaJson(const std::string& solver_name, const OcpSolver& solver);

/// The columns of steps.csv, in order.
std::vector<std::string> stepsColumns();
/// steps.csv of a flight: one row per control step.
std::string stepsCsv(const FlightResult& r);
/// summary.json of a flight (every key of docs/spec/outputs.md).
nlohmann::json flightSummary(const Course& course, const FlightResult& r, const FlightSetup& setup);
/// The q-quantile (0..1) by linear interpolation; 0 for an empty sample.
double percentile(std::vector<double> v, double q);

}  // namespace quadnav
