#pragma once
// The closed loop: every T_s measure → EKF update → NMPC solve with θ̂ → apply u_0 to the plant.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "quadnav/estimation/ekf.hpp"
#include "quadnav/ocp/nmpc.hpp"
#include "quadnav/sim/flight_check.hpp"
#include "quadnav/sim/plant.hpp"

namespace quadnav {

/// When the input computed from the measurement at t_j reaches the rotors.
enum class DelayMode {
  kNone,      ///< at t_j, the instant the state is measured (compute time ignored)
  kSteps,     ///< at t_{j+d}: the controller predicts the state over the d steps from the inputs
              ///< already sent, and solves for t_{j+d} (standard delay compensation)
  kMeasured,  ///< after the step's measured compute time (the previous input held until then,
              ///< quantised to the plant's sub-step): not deterministic
};

struct ClosedLoopOptions {
  NmpcOptions nmpc;
  EkfOptions ekf;
  StateNoise noise;          ///< what the sensor adds (the EKF assumes ekf.measurement)
  double input_noise = 0.0;  ///< std of an additive disturbance on each rotor thrust [N]
  int plant_substeps = 10;
  std::uint64_t seed = 1;  ///< sensor and input-disturbance noise
  /// A capped solve's last iterate is applied when its constraint violation is at most this;
  /// otherwise the step falls back (shifted previous plan, or hover).
  double capped_violation_max = 1e-2;
  bool use_estimator = true;  ///< false: the NMPC gets the measurement and nominal θ
  DelayMode delay = DelayMode::kNone;
  int delay_steps = 1;  ///< d of DelayMode::kSteps (≥ 1)
  /// Called after every control step with (steps done, steps in all); outside the timed part.
  std::function<void(int, int)> progress;
};

/// Sets `options.delay` (and `delay_steps`) from "none", "measured" or a number of steps 1..100;
/// throws std::invalid_argument naming the text otherwise.
void setDelay(ClosedLoopOptions& options, const std::string& text);

/// One control step, as logged in steps.csv.
struct StepLog {
  double t = 0.0;
  State y;        ///< measurement
  State x_est;    ///< EKF estimate after the update
  Params th_est;  ///< parameter estimate
  Params th_std;  ///< its standard deviation
  Input u;        ///< applied input
  SolveStatus status = SolveStatus::kFailure;
  std::string solver_status;
  int iterations = 0;
  double solve_time_s = 0.0;
  double step_time_s = 0.0;  ///< EKF + NMPC + bookkeeping
  bool fallback = false;
  bool measurement_rejected = false;
  int horizon = 0;
  bool deadline_miss = false;  ///< step_time_s > T_s
  /// The part of solve_time_s that needs no measurement (RTI's preparation; 0 otherwise)
  /// and the rest (the feedback phase: for the other solvers the whole solve).
  double prepare_s = 0.0, feedback_s = 0.0;
  int qp_iterations = 0;  ///< SQP and RTI: QP interior-point iterations of the step
};

struct FlightResult {
  PlantRecord plant;
  std::vector<StepLog> steps;
  Trajectory first_plan;  ///< the open-loop plan of step 0
  FlightVerdict verdict;
  Params true_params;
  int fallbacks = 0;
  int capped_applied = 0;  ///< capped solves whose last iterate was applied
  int max_consecutive_fallbacks = 0;
  int deadline_misses = 0;       ///< control steps whose compute exceeded T_s
  double compute_total_s = 0.0;  ///< all control computation (the planner is added by the caller)
};

/// Flies the course: the plant starts at the course's start state with `true_params`, the
/// controller and the EKF from the course's vehicle parameters; `guess` seeds the first solve.
/// Never stops early: a failed solve falls back and is counted.
FlightResult flyClosedLoop(const Course& course, const Params& true_params, const Trajectory& guess,
                           const ClosedLoopOptions& options, OcpSolver& solver);

}  // namespace quadnav
