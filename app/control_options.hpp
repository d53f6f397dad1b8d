#pragma once
// Options shared by the subcommands that optimise (solve, fly): solver, cost, guess, logging.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "quadnav/course/course.hpp"
#include "quadnav/ocp/nmpc.hpp"
#include "quadnav/planning/path.hpp"
#include "quadnav/sim/closed_loop.hpp"
#include "quadnav/sim/flight_files.hpp"
#include "quadnav/sim/plant.hpp"
#include "quadnav/solvers/solver_factory.hpp"

namespace quadnav::app {

struct ControlArgs {
  std::string solver = "riccati";    ///< riccati (the default), ipopt, sqp or rti
  std::string hessian;               ///< exact or gauss-newton; empty: the solver's default
  std::vector<std::string> ipopt;    ///< key=value overrides
  std::vector<std::string> riccati;  ///< key=value overrides
  std::vector<std::string> sqp;      ///< key=value overrides (sqp, rti)
  double effort_weight = OcpOptions{}.effort_weight;
  double rate_weight = OcpOptions{}.rate_weight;
  double sharpness = OcpOptions{}.obstacle_sharpness;
  int terminal_margin = OcpOptions{}.terminal_margin_steps;
  int terminal_first_node = OcpOptions{}.terminal_first_node;
  double terminal_scale = OcpOptions{}.terminal_tolerance_scale;
  double tilt_max = OcpOptions{}.tilt_max;
  std::string guess = "astar";
  double resolution = 0.1;
  int cold_iterations = NmpcOptions{}.cold_max_iterations;
  int warm_iterations = NmpcOptions{}.warm_max_iterations;
  std::string horizon = "shrinking";
  int horizon_length = NmpcOptions{}.receding_length;
  int min_horizon = NmpcOptions{}.min_horizon;
  bool no_warm_start = false;
  int presolve = 0;                   ///< presolve's iteration cap, 0: none
  std::string delay = "none";         ///< none, STEPS (≥ 1) or measured
  std::string rotor_fault;            ///< I:F@T, empty: none
  double wind = 0.0;                  ///< mean wind speed [m/s]
  double outliers = 0.0;              ///< probability of a gross outlier per measurement
  double dropout = 0.0;               ///< probability of a lost measurement
  double input_noise = 0.0;           ///< std of a disturbance on each rotor's thrust [N]
  double ekf_input_noise = -1.0;      ///< what the EKF assumes of it (< 0: input_noise)
  std::vector<std::string> estimate;  ///< operating conditions the EKF estimates: rotors, wind
  std::string log_level = "warning";
  /// A batch's run (verify): one Riccati thread by default, as its jobs fill the cores (and a
  /// Slurm task's CPUs are not always its affinity mask).
  bool batch_run = false;
};

/// Registers the options on a subcommand (`with_mpc` adds the horizon and warm-start ones).
void addControlOptions(CLI::App* cmd, ControlArgs& a, bool with_mpc);
/// --hessian, or the solver's default: gauss-newton for rti (as acados' real-time iteration),
/// exact for the others.
std::string hessianFor(const ControlArgs& a);
/// Applies --log-level; throws UsageError on a bad value.
void applyLogLevel(const ControlArgs& a);
IpoptSettings ipoptSettings(const ControlArgs& a);
/// The Riccati solver's threads (its `threads` option, which RTI's first full solve takes too):
/// `--riccati threads=T` if given, otherwise 1 in a batch's run and, for solve and fly, the
/// cores this process may run on (its CPU affinity), at least 1 and at most 2 (docs/ocp.md); 0
/// for ipopt and sqp, which have none.
int riccatiThreads(const ControlArgs& a);
/// riccatiThreads() as summary.json and verify's lines record it (null for 0).
nlohmann::json riccatiThreadsJson(const ControlArgs& a);
/// The solver named by --solver with its defaults and overrides (--ipopt, --riccati,
/// --sqp, --hessian); a bad option is a UsageError.
std::unique_ptr<OcpSolver> makeSolver(const ControlArgs& a);
/// Creates an output directory and checks that it can be written into (a UsageError naming it
/// otherwise), then removes the files `run_files` an earlier run may have left there.
void prepareOutputDirectory(const std::string& dir, const std::vector<std::string>& run_files);
NmpcOptions nmpcOptions(const ControlArgs& a);
/// The closed loop's controller options: NMPC, delay, faults (a UsageError when malformed).
void applyControlOptions(const ControlArgs& a, ClosedLoopOptions& o);
/// The fault options as summary.json and verify's lines record them.
nlohmann::json faultsJson(const ControlArgs& a);
/// The conditions --estimate turns on, as estimatedText() names them ("rotors,wind", "none", …).
std::string estimateText(const ControlArgs& a);
/// The flags of `fly` that set up this controller (those that differ from the defaults, each
/// after a space; numbers exact): what a replay of a verify run needs. No --log-level.
std::string controlFlags(const ControlArgs& a);

/// Plans the course with A* (or nothing for --guess straight) and builds the first guess;
/// returns false with `why` set when A* finds no path.
bool firstGuess(const Course& c, const ControlArgs& a, PlanResult& plan, Trajectory& guess,
                std::string& why);

/// "none", "default" or a scale factor K ≥ 0 of the default measurement noise.
StateNoise parseNoise(const std::string& text);

}  // namespace quadnav::app
