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

/// Faults injected into the loop, each drawn from the flight seed's own streams
/// (docs/closed_loop.md).
struct FaultOptions {
  int rotor = -1;             ///< rotor 0..3 that loses thrust (−1: none)
  double rotor_factor = 1.0;  ///< it delivers this fraction of its command ...
  double rotor_time = 0.0;    ///< ... from this time on [s]; the EKF is not told
  double wind_speed = 0.0;    ///< mean horizontal wind [m/s], random direction, with gusts
  double outlier_prob = 0.0;  ///< a measurement is replaced by a gross outlier
  double dropout_prob = 0.0;  ///< a measurement is lost (the EKF predicts through it)
};

/// Parses "I:F@T" (rotor I of 1..4 at F × its command from time T, e.g. "2:0.8@3.0") into
/// `faults`; throws std::invalid_argument naming the text.
void setRotorFault(FaultOptions& faults, const std::string& text);

struct ClosedLoopOptions {
  NmpcOptions nmpc;
  EkfOptions ekf;
  StateNoise noise;          ///< what the sensor adds (the EKF assumes ekf.measurement)
  double input_noise = 0.0;  ///< std of an additive disturbance on each rotor thrust [N]
  int plant_substeps = 10;
  std::uint64_t seed = 1;  ///< sensor and input-disturbance noise
  /// A plan is applied only when it is finite, converged (or capped) and its constraint
  /// violation is at most this: the same check for converged plans and capped iterates.
  /// Otherwise the step falls back to the feedback law below. (1e-2 before 2026-12-23: a course
  /// timed near full thrust then held its start whenever the first solve stopped at its cap.)
  double capped_violation_max = 0.1;
  /// Fallback: for this many steps after the last applied plan was made, LQR about hover
  /// (with θ̂) tracks its states; after that, or without a plan, the same law brakes to and
  /// holds the last tracked point (or the position where the fallback began).
  int fallback_track_steps = 10;
  /// The tracking stops (and the law brakes to and holds the position where the vehicle is)
  /// once the state departs from the tracked plan by more than this in position (m, any axis)
  /// or in roll or pitch (rad): a hover LQR does not bring back a vehicle that cannot follow
  /// the plan (an aggressive one made before θ̂ learnt a weaker vehicle, say).
  double fallback_track_position_error = 0.5;  ///< m
  double fallback_track_tilt_error = 0.5;      ///< rad
  /// After this many failed steps in a row the solver is re-seeded: its warm start is dropped
  /// and the next solve starts cold from reseed_guess (0: never).
  int reseed_after = 3;
  /// The fresh guess of a re-seed for control step j from state x (empty: the first guess,
  /// shifted to step j).
  std::function<Trajectory(int j, const State& x)> reseed_guess;
  FaultOptions faults;
  bool use_estimator = true;  ///< false: the NMPC gets the measurement and nominal θ
  /// Before t = 0, with the vehicle waiting at its start, solve the first control step's
  /// problem cold with up to this many iterations (Nmpc::presolve): that step then starts warm.
  /// Its time counts in compute_total_s, not as a control step. 0: off (the first step is cold).
  int presolve_iterations = 0;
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
  /// The estimator's health: the normalised innovation squared of the update (NaN when there
  /// was none), the measurement lost (dropout), the sensor's outlier (ground truth).
  double nis = 0.0;
  bool dropped = false;
  bool outlier = false;
  /// What produced the input: "plan", "track" (LQR on the last plan) or "hold" (LQR hold).
  std::string input_source = "plan";
  bool reseeded = false;  ///< the solver was re-seeded before this step's solve
  /// The measurement failed the gate but fitted a sudden change of the estimated conditions.
  bool fault_detected = false;
  /// The warm start was given up and the step solved cold from its primal point: by the solver
  /// at once (too far from feasible) or after the warm solve failed (the loop's retry).
  bool cold_restart = false;
};

struct FlightResult {
  PlantRecord plant;
  std::vector<StepLog> steps;
  Trajectory first_plan;  ///< the open-loop plan of step 0
  FlightVerdict verdict;
  Params true_params;   ///< the plant's parameters at the start
  Params final_params;  ///< and at the end (the faults' rotor effectiveness and last wind)
  int fallbacks = 0;
  int capped_applied = 0;  ///< capped solves whose last iterate was applied
  int max_consecutive_fallbacks = 0;
  int deadline_misses = 0;  ///< control steps whose compute exceeded T_s
  int reseeds = 0;
  int cold_restarts = 0;                ///< steps with cold_restart
  int measurements_rejected = 0;        ///< by the EKF's χ² gate or as non-finite
  int faults_detected = 0;              ///< measurements taken as a sudden change of the conditions
  int estimator_reinitialisations = 0;  ///< the EKF restarted from a measurement after it was lost
  int outliers = 0, dropouts = 0;       ///< injected by the fault options
  double compute_total_s = 0.0;  ///< all control computation (the planner is added by the caller)
  /// The presolve (ClosedLoopOptions::presolve_iterations): its time (in compute_total_s),
  /// iterations and solver status; 0, 0 and "" without one.
  double presolve_s = 0.0;
  int presolve_iterations = 0;
  std::string presolve_status;
  /// What produced the input of the control period in which the flight first left the box or
  /// entered an obstacle (StepLog::input_source: "plan", or the fallback's "track", "hold",
  /// "hover"), else of the period in which it tumbled; empty when it did neither.
  std::string violation_input;
};

/// Flies the course: the plant starts at the course's start state with `true_params`, the
/// controller and the EKF from the course's vehicle parameters; `guess` seeds the first solve.
/// A failed solve falls back and is counted; the flight stops early only when the plant tumbles
/// out of the model (FlightVerdict::tumbled_at_s), after its last whole control period. No
/// non-finite input ever reaches the plant.
FlightResult flyClosedLoop(const Course& course, const Params& true_params, const Trajectory& guess,
                           const ClosedLoopOptions& options, OcpSolver& solver);

}  // namespace quadnav
