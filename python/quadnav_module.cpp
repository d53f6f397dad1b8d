// The Python module `quadnav` (pybind11): load courses, plan, solve and fly, with numpy arrays.
// The same library calls as the program, so fly() gives the plant trajectory of `quadnav fly`
// with the same arguments, bit for bit. The GIL is released while a solve or a flight runs.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "quadnav/course/course_reader.hpp"
#include "quadnav/ocp/open_loop.hpp"
#include "quadnav/planning/initial_guess.hpp"
#include "quadnav/planning/path.hpp"
#include "quadnav/sim/flight_files.hpp"
#include "quadnav/solvers/solver_factory.hpp"

namespace py = pybind11;

namespace quadnav {
namespace {

py::object toPython(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

Course loadOrRaise(const std::function<Course()>& load) {
  try {
    return load();
  } catch (const CourseError& e) {
    throw py::value_error(e.what());
  }
}

// "" is the solver's default, as the program's --hessian: gauss-newton for rti, else exact.
std::string hessianFor(const std::string& solver, const std::string& hessian) {
  return hessian.empty() ? defaultHessian(solver) : hessian;
}

/// A solver's options as `--riccati`, `--sqp` and `--ipopt` take them: {key: value} dicts, each
/// value as Python writes it (1e-08, 3, "on"), checked by the same parsers.
struct SolverOptions {
  py::dict riccati, sqp, ipopt;
};

std::vector<std::string> keyValues(const py::dict& d) {
  std::vector<std::string> out;
  for (const auto& [k, v] : d)
    out.push_back(py::str(k).cast<std::string>() + "=" + py::str(v).cast<std::string>());
  return out;
}

/// A solver made from its options, and the threads its Riccati loops take (0 for IPOPT and
/// SQP), as summary.json says.
struct Solver {
  std::unique_ptr<OcpSolver> solver;
  int riccati_threads = 0;
};

Solver makeSolver(const std::string& solver, const std::string& hessian, const SolverOptions& o) {
  if (!o.riccati.empty() && !takesRiccatiOptions(solver))
    throw py::value_error(
        "riccati options apply to solver 'riccati' (and rti's first solve), not '" + solver + "'");
  if (!o.sqp.empty() && solver != "sqp" && solver != "rti")
    throw py::value_error("sqp options apply to solver 'sqp' or 'rti', not '" + solver + "'");
  if (!o.ipopt.empty() && solver != "ipopt")
    throw py::value_error("ipopt options apply to solver 'ipopt', not '" + solver + "'");
  try {
    RiccatiOptions r;  // one thread unless told: the module's callers run flights side by side
    for (const std::string& kv : keyValues(o.riccati)) setRiccatiOption(r, kv);
    SqpOptions q;
    for (const std::string& kv : keyValues(o.sqp)) setSqpOption(q, kv);
    IpoptSettings i = defaultIpoptSettings();
    for (const std::string& kv : keyValues(o.ipopt)) i.options.push_back(parseIpoptOption(kv));
    return {makeOcpSolver(solver, hessian, r, q, i), takesRiccatiOptions(solver) ? r.threads : 0};
  } catch (const std::invalid_argument& e) {
    throw py::value_error(e.what());
  }
}

PlanResult planOrRaise(const Course& c, double resolution) {
  if (!(resolution > 0.0 && std::isfinite(resolution)))
    throw py::value_error("resolution must be a finite number > 0");
  PlannerOptions po;
  po.grid.resolution = resolution;
  PlanResult plan;
  {
    py::gil_scoped_release release;
    plan = planCourse(c, po);
  }
  if (!plan.solved()) throw std::runtime_error("no path: " + plan.message);
  return plan;
}

py::array_t<double> rows(const std::vector<Eigen::VectorXd>& v, int cols) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), static_cast<py::ssize_t>(cols)});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int j = 0; j < cols; ++j) m(i, j) = v[i][j];
  return a;
}

template <typename V>
std::vector<Eigen::VectorXd> asRows(const std::vector<V>& v) {
  return std::vector<Eigen::VectorXd>(v.begin(), v.end());
}

struct SolveOutcome {
  bool success = false;
  py::array_t<double> states, inputs;
  py::object summary;
};

struct FlightOutcome {
  bool success = false;
  py::array_t<double> plant;
  std::vector<std::string> plant_columns;
  py::dict steps;
  py::object summary;
};

SolveOutcome solve(const Course& c, const std::string& solver, const std::string& hessian,
                   double resolution, int max_iter, const py::dict& riccati, const py::dict& sqp,
                   const py::dict& ipopt) {
  const SolverOptions so{riccati, sqp, ipopt};
  if (max_iter <= 0) throw py::value_error("max_iter must be > 0");
  const PlanResult plan = planOrRaise(c, resolution);
  const Solver made = makeSolver(solver, hessian, so);
  OcpSolver& s = *made.solver;
  OpenLoopSolution ol;
  SolutionCheck chk;
  {
    py::gil_scoped_release release;
    const Trajectory guess = courseGuess(c, plan.path, OcpOptions{}.terminal_margin_steps);
    ol = solveOpenLoop(c, OcpOptions{}, guess, s, max_iter);
    chk = checkSolution(c, ol.trajectory, c.vehicle.params, 0.0);
  }
  SolveSetup setup;
  setup.solver = solver;
  setup.hessian = hessianFor(solver, hessian);
  setup.riccati_threads = made.riccati_threads;
  setup.plan = &plan;
  const nlohmann::json summary = solveSummary(c, ol, chk, setup);
  SolveOutcome out;
  out.success = summary["success"].get<bool>();
  out.states = rows(asRows(ol.trajectory.x), kNx);
  out.inputs = rows(asRows(ol.trajectory.u), kNu);
  out.summary = toPython(summary);
  return out;
}

FlightOutcome fly(const Course& c, double perturb, std::uint64_t seed, const std::string& noise,
                  const std::string& solver, const std::string& hessian, const std::string& delay,
                  double input_noise, bool estimator, double resolution, int presolve,
                  std::optional<double> ekf_input_noise, const std::string& rotor_fault,
                  double wind, double outliers, double dropout, const std::string& estimate,
                  const py::dict& riccati, const py::dict& sqp, const py::dict& ipopt) {
  const SolverOptions so{riccati, sqp, ipopt};
  if (std::isnan(perturb) || perturb > 1.0)
    throw py::value_error("perturb must be in [0, 1] (or < 0: true_vehicle)");
  if (presolve < 0) throw py::value_error("presolve must be >= 0 (iterations; 0: none)");
  ClosedLoopOptions opt;
  opt.presolve_iterations = presolve;
  try {
    opt.noise = measurementNoiseFrom(noise);
  } catch (const std::invalid_argument& e) {
    throw py::value_error(std::string("noise ") + e.what());
  }
  try {
    setDelay(opt, delay);
  } catch (const std::invalid_argument& e) {
    throw py::value_error(std::string("delay ") + e.what());
  }
  if (!(input_noise >= 0.0)) throw py::value_error("input_noise must be >= 0");
  opt.input_noise = input_noise;
  if (ekf_input_noise && !(*ekf_input_noise >= 0.0))
    throw py::value_error("ekf_input_noise must be >= 0 (or None: input_noise)");
  opt.ekf.input_noise = ekf_input_noise ? *ekf_input_noise : input_noise;
  // The faults and the estimated conditions, checked as the program's options are.
  if (!rotor_fault.empty()) try {
      setRotorFault(opt.faults, rotor_fault);
    } catch (const std::invalid_argument& e) {
      throw py::value_error(std::string("rotor_fault ") + e.what());
    }
  if (!(wind >= 0.0 && wind <= 20.0)) throw py::value_error("wind must be in [0, 20] m/s");
  if (!(outliers >= 0.0 && outliers <= 1.0)) throw py::value_error("outliers must be in [0, 1]");
  if (!(dropout >= 0.0 && dropout <= 1.0)) throw py::value_error("dropout must be in [0, 1]");
  opt.faults.wind_speed = wind;
  opt.faults.outlier_prob = outliers;
  opt.faults.dropout_prob = dropout;
  try {
    setEstimated(opt.ekf, estimate);
  } catch (const std::invalid_argument& e) {
    throw py::value_error(std::string("estimate ") + e.what());
  }
  opt.seed = seed;
  opt.use_estimator = estimator;
  const Solver made = makeSolver(solver, hessian, so);
  OcpSolver& s = *made.solver;
  const Params truth = flightParams(c, perturb, false, seed);
  const auto t0 = std::chrono::steady_clock::now();
  const PlanResult plan = planOrRaise(c, resolution);
  const double plan_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  FlightResult r;
  {
    py::gil_scoped_release release;
    const Trajectory guess = courseGuess(c, plan.path, opt.nmpc.ocp.terminal_margin_steps);
    r = flyClosedLoop(c, truth, guess, opt, s);
  }
  FlightSetup setup;
  setup.perturb = perturb;
  setup.seed = seed;
  setup.noise = noise;
  setup.input_noise = input_noise;
  setup.ekf_input_noise = opt.ekf.input_noise;
  setup.planner_s = plan_s;
  setup.plant_substeps = opt.plant_substeps;
  setup.riccati_threads = made.riccati_threads;
  setup.control = {{"solver", solver},
                   {"hessian", solver != "ipopt" ? nlohmann::json(hessianFor(solver, hessian))
                                                 : nlohmann::json()},
                   {"delay", delay},
                   {"presolve", presolve},
                   {"rti_theta", rtiThetaJson(solver, s)},
                   {"deterministic", opt.delay != DelayMode::kMeasured},
                   {"terminal_margin_steps", opt.nmpc.ocp.terminal_margin_steps},
                   {"terminal_first_node", opt.nmpc.ocp.terminal_first_node},
                   {"terminal_scale", opt.nmpc.ocp.terminal_tolerance_scale},
                   {"guess", "astar"},
                   {"horizon", "shrinking"},
                   {"estimator", estimator},
                   {"estimate", estimatedText(opt.ekf)},
                   {"faults",
                    {{"rotor_fault",
                      rotor_fault.empty() ? nlohmann::json(nullptr) : nlohmann::json(rotor_fault)},
                     {"wind_mps", wind},
                     {"outliers", outliers},
                     {"dropout", dropout}}}};
  FlightOutcome out;
  out.success = r.verdict.success;
  std::vector<Eigen::VectorXd> plant(r.plant.t.size());
  for (std::size_t i = 0; i < plant.size(); ++i) {
    plant[i].resize(1 + kNx + kNu);
    plant[i][0] = r.plant.t[i];
    plant[i].segment<kNx>(1) = r.plant.x[i];
    // The last sample has no interval after it: it repeats the last input (as plant.csv).
    plant[i].tail<kNu>() = r.plant.u[std::min(i, r.plant.u.size() - 1)];
  }
  out.plant = rows(plant, 1 + kNx + kNu);
  out.plant_columns = {"t"};
  for (const auto& n : kStateNames) out.plant_columns.emplace_back(n);
  for (const char* n : {"u1", "u2", "u3", "u4"}) out.plant_columns.emplace_back(n);
  // steps.csv's columns: numbers as float arrays, words as lists of str.
  const std::string csv = stepsCsv(r);
  const std::vector<std::string> cols = stepsColumns();
  std::vector<std::vector<std::string>> cells(cols.size());
  std::size_t pos = csv.find('\n') + 1;
  while (pos < csv.size()) {
    const std::size_t end = csv.find('\n', pos);
    std::size_t col = 0, start = pos;
    for (std::size_t k = pos; k <= end; ++k)
      if (k == end || csv[k] == ',') {
        cells[col++].push_back(csv.substr(start, k - start));
        start = k + 1;
      }
    pos = end + 1;
  }
  for (std::size_t col = 0; col < cols.size(); ++col) {
    if (cols[col] == "status" || cols[col] == "solver_status" || cols[col] == "input_source") {
      out.steps[py::str(cols[col])] = cells[col];
    } else {
      py::array_t<double> a(static_cast<py::ssize_t>(cells[col].size()));
      auto m = a.mutable_unchecked<1>();
      for (std::size_t i = 0; i < cells[col].size(); ++i) m(i) = std::stod(cells[col][i]);
      out.steps[py::str(cols[col])] = a;
    }
  }
  out.summary = toPython(flightSummary(c, r, setup));
  return out;
}

}  // namespace
}  // namespace quadnav

PYBIND11_MODULE(quadnav, m) {
  using namespace quadnav;
  m.doc() =
      "quadnav: NMPC + EKF quadrotor flight through obstacle courses, seeded by 3D A*.\n"
      "load_course / course_from_json read a course (docs/spec/course-format.md); plan, solve\n"
      "and fly work on it. Frame NED (z down).";
  py::class_<Course>(m, "Course", "A validated course (quadnav-course/1).")
      .def_property_readonly("name", [](const Course& c) { return c.name; })
      .def_property_readonly(
          "obstacles", [](const Course& c) { return static_cast<int>(c.obstacles.size()); },
          "Number of obstacles.")
      .def_property_readonly(
          "steps", [](const Course& c) { return c.timing.totalSteps(); },
          "Control steps of a flight: (T_t + T_e) / T_s.")
      .def(
          "to_json", [](const Course& c) { return courseToJson(c).dump(2); },
          "The course as quadnav-course/1 JSON text, every default written out.")
      .def("__repr__", [](const Course& c) {
        return "<quadnav.Course '" + c.name + "', " + std::to_string(c.obstacles.size()) +
               " obstacles>";
      });
  m.def(
      "load_course",
      [](const std::string& path) { return loadOrRaise([&] { return loadCourse(path); }); },
      py::arg("path"),
      "Reads and validates a course file. A bad course raises ValueError listing every problem.");
  m.def(
      "course_from_json",
      [](const std::string& text) {
        return loadOrRaise([&] { return parseCourse(text, "<json>"); });
      },
      py::arg("text"), "Parses and validates course JSON text; ValueError as load_course.");
  m.def(
      "plan",
      [](const Course& c, double resolution) {
        const PlanResult p = planOrRaise(c, resolution);
        if (!p.collision.empty())
          throw std::runtime_error("the " + coarseGridMessage(p, resolution));
        std::vector<Eigen::VectorXd> pts(p.path.begin(), p.path.end());
        return rows(pts, 3);
      },
      py::arg("course"), py::arg("resolution") = 0.1,
      "3D A* on an occupancy grid (resolution in m), shortcut: an (M, 3) array of waypoints,\n"
      "start first. RuntimeError when there is no path, or when the path crosses an obstacle\n"
      "that a coarse grid missed (as `quadnav plan`).");
  py::class_<SolveOutcome>(m, "SolveResult", "An open-loop solve.")
      .def_readonly("success", &SolveOutcome::success,
                    "Converged and collision-free when re-simulated between the nodes.")
      .def_readonly("states", &SolveOutcome::states, "(N+1, 12) states at the nodes.")
      .def_readonly("inputs", &SolveOutcome::inputs, "(N, 4) rotor thrusts [N].")
      .def_readonly("summary", &SolveOutcome::summary, "dict: summary.json of quadnav solve.");
  m.def("solve", &solve, py::arg("course"), py::arg("solver") = "riccati", py::arg("hessian") = "",
        py::arg("resolution") = 0.1, py::arg("max_iter") = 200, py::arg("riccati") = py::dict(),
        py::arg("sqp") = py::dict(), py::arg("ipopt") = py::dict(),
        "One open-loop optimisation of the whole course from its start, seeded by A*\n"
        "(as `quadnav solve`). solver: 'riccati', 'ipopt', 'sqp' or 'rti'; hessian: 'exact' or\n"
        "'gauss-newton' ('': the solver's default, gauss-newton for rti, else exact). riccati,\n"
        "sqp, ipopt: the solver's options as dicts, e.g. riccati={'tol': 1e-8}, as\n"
        "`--riccati tol=1e-8`.");
  py::class_<FlightOutcome>(m, "FlightResult", "A closed-loop flight.")
      .def_readonly("success", &FlightOutcome::success)
      .def_readonly("plant", &FlightOutcome::plant,
                    "(T, 17) array: the columns of plant.csv (plant_columns).")
      .def_readonly("plant_columns", &FlightOutcome::plant_columns)
      .def_readonly("steps", &FlightOutcome::steps,
                    "dict of steps.csv's columns: numpy arrays (lists of str for the words).")
      .def_readonly("summary", &FlightOutcome::summary, "dict: what summary.json holds.");
  m.def("fly", &fly, py::arg("course"), py::arg("perturb") = 0.2, py::arg("seed") = 1,
        py::arg("noise") = "default", py::arg("solver") = "riccati", py::arg("hessian") = "",
        py::arg("delay") = "none", py::arg("input_noise") = 0.0, py::arg("estimator") = true,
        py::arg("resolution") = 0.1, py::arg("presolve") = 0,
        py::arg("ekf_input_noise") = py::none(), py::arg("rotor_fault") = "", py::arg("wind") = 0.0,
        py::arg("outliers") = 0.0, py::arg("dropout") = 0.0, py::arg("estimate") = "",
        py::arg("riccati") = py::dict(), py::arg("sqp") = py::dict(), py::arg("ipopt") = py::dict(),
        "Flies the closed loop (EKF + NMPC) against a plant perturbed by `perturb` (< 0: the\n"
        "course's true_vehicle) with the seed's noise, as `quadnav fly` with the same arguments\n"
        "(the same plant trajectory, bit for bit). delay: 'none', 'measured' or a number of\n"
        "steps as a string. presolve: the first step's problem solved before t = 0 with up to\n"
        "this many iterations (0: none), as `--presolve`. ekf_input_noise: the thrust\n"
        "disturbance the EKF assumes (None: input_noise), as `--ekf-input-noise`. rotor_fault\n"
        "('I:F@T'), wind [m/s], outliers and dropout (probabilities) inject the faults of\n"
        "`--rotor-fault`, `--wind`, `--outliers`, `--dropout`; estimate ('rotors', 'wind',\n"
        "'rotors,wind') is `--estimate`. riccati, sqp, ipopt: the solver's options as dicts,\n"
        "as `--riccati`, `--sqp`, `--ipopt` key=value.");
}
