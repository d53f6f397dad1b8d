#pragma once
// Extended Kalman filter on the augmented state [x; θ]: the 12 vehicle states and the
// parameters of spec/model.md as a random walk. The 9 physical parameters are estimated; the 7
// operating conditions (rotor effectiveness, wind) too when asked, else they stay nominal and
// the filter is the 21-state filter.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <string>

#include "quadnav/model/parameters.hpp"

namespace quadnav {

inline constexpr int kNaug = kNx + kNtheta;  ///< 28 (21 while the conditions stay nominal)
using AugVector = Eigen::Matrix<double, kNaug, 1>;
using AugMatrix = Eigen::Matrix<double, kNaug, kNaug>;

/// Standard deviations per group of the state: of a measurement's noise (spec/model.md: the
/// whole state is measured every T_s with additive zero-mean Gaussian noise) or of the process
/// noise per step.
struct StateNoise {
  double position = 0.005;  ///< m
  double angle = 0.002;     ///< rad
  double velocity = 0.01;   ///< m/s
  double rate = 0.005;      ///< rad/s
  /// The 12 standard deviations in state order.
  State stddev() const;
  StateNoise scaled(double k) const;
};

struct EkfOptions {
  StateNoise measurement;  ///< what the filter assumes (R)
  /// Process noise per step on the vehicle states (Q_x), per group as in StateNoise.
  StateNoise process{1e-4, 1e-4, 2e-3, 5e-3};
  /// Standard deviation [N] of a disturbance on each rotor's thrust that the filter assumes,
  /// held over the step: process noise σ² B Bᵀ on the vehicle states (B = ∂x⁺/∂u). 0: none.
  double input_noise = 0.0;
  /// Random-walk standard deviation per step of each parameter, relative to its nominal value.
  double param_walk = 2e-3;
  /// Initial standard deviation of each parameter relative to nominal: ±20 % uniform has a
  /// standard deviation of 0.2/√3 ≈ 0.115.
  double param_initial = 0.2 / 1.7320508075688772;
  /// Whether gravity is estimated (it is not perturbed unless asked).
  bool estimate_gravity = false;
  /// Whether the rotors' effectiveness ε_1..4 is estimated (absorbs a weakened rotor).
  bool estimate_rotors = false;
  /// Initial and per-step random-walk standard deviations of each ε_i. The walk is slow so that
  /// ε̂ stays steady (its jitter moves the torques, and the NMPC's warm start with them); a
  /// sudden loss is taken by the fault hypothesis of update().
  double rotor_initial = 0.02;
  double rotor_walk = 0.002;
  /// Whether the wind w is estimated (absorbs a steady air flow through the drag term).
  bool estimate_wind = false;
  /// Initial and per-step random-walk standard deviations of w [m/s], horizontal and vertical.
  double wind_initial = 2.0;
  double wind_walk = 0.1;
  double wind_vertical_factor = 0.5;
  /// Bounds kept on the estimates of the conditions: ε_i ∈ [rotor_min, rotor_max], |w_i| ≤
  /// wind_max.
  /// Standard deviations of a sudden change of the conditions that the filter considers when a
  /// measurement fails the χ² gate (a fault hypothesis, see Ekf::update).
  double rotor_jump = 0.5;
  double wind_jump = 3.0;
  double rotor_min = 0.2;
  double rotor_max = 1.5;
  double wind_max = 20.0;
  /// Physical parameter estimates are kept within [min_ratio, max_ratio] × nominal.
  double min_ratio = 0.3;
  double max_ratio = 3.0;
  /// χ² gate on the normalised innovation squared (12 degrees of freedom; its 1 − 10⁻⁹ quantile
  /// is 58). Set far above it because under unmodelled wind or faults the filter is not
  /// consistent (median NIS 18–45 with 3 m/s of wind), while the outliers of --outliers give
  /// NIS of 10⁴ and more; 0 disables the gate.
  double gate = 1000.0;
  /// Rejections in a row after which the filter takes every measurement again, until one
  /// passes the gate, provided the last two rejected innovations agree (a persistent mismatch
  /// is the filter's error; a run of outliers points in random directions and stays rejected).
  int gate_patience = 3;
};

/// Turns on the estimates a comma-separated list names (`--estimate`): "rotors" (each rotor's
/// effectiveness), "wind" (the air's velocity); "" or "none" names none. Throws
/// std::invalid_argument naming another word.
void setEstimated(EkfOptions& options, const std::string& list);
/// The estimates turned on, as setEstimated() takes them: "rotors", "wind", "rotors,wind" or
/// "none" (summary.json's control.estimate).
std::string estimatedText(const EkfOptions& options);

/// EKF with discrete prediction through the RK4 step (its 21×21 Jacobian by forward-mode AD),
/// Joseph-form update and a symmetrised covariance. No allocation after construction.
class Ekf {
 public:
  /// x0, θ0: initial estimate (θ0 also the nominal for relative noise); dt: step [s].
  Ekf(const State& x0, const Params& theta0, const EkfOptions& options, double dt);

  /// x⁻ = RK4(x, u, θ), θ⁻ = θ; P⁻ = F P Fᵀ + Q. A prediction that leaves the model's domain
  /// (inModelDomain) or makes P non-finite is not taken: the filter is lost() until update().
  void predict(const Input& u);
  /// Measurement update with the full-state measurement y; returns false, changing nothing,
  /// when y has a non-finite entry or fails the χ² gate (the measurement is rejected). When the
  /// conditions are estimated, a measurement that fails the gate but passes it under a sudden
  /// change of them during the last step (covariance + G Σ Gᵀ, Σ from rotor_jump, wind_jump)
  /// is taken with that covariance: a fault detected (faultsDetected()).
  /// A lost filter restarts from the next finite y in the model's domain: x = y with the
  /// measurement covariance, θ and its covariance kept (a re-initialisation, counted). An
  /// update whose result is non-finite is undone, and the filter is lost.
  bool update(const State& y);
  /// Whether the estimate is not to be used: a prediction or update failed since the last
  /// re-initialisation (the estimate is then the last good one).
  bool lost() const { return lost_; }
  int reinitialisations() const { return reinitialisations_; }
  /// The normalised innovation squared of the last update (NaN if y was not finite).
  double lastNis() const { return nis_; }

  State state() const { return s_.head<kNx>(); }
  Params params() const { return s_.tail<kNtheta>(); }
  const AugMatrix& covariance() const { return P_; }
  /// Standard deviations of the parameter estimates.
  Params paramStddev() const;
  int rejected() const { return rejected_; }
  /// Measurements that failed the gate and were taken as a sudden change of the conditions.
  int faultsDetected() const { return faults_detected_; }

 private:
  struct Spread {
    double initial = 0.0, walk = 0.0;  // standard deviations: initial, random walk per step
  };
  Spread spread(int i) const;  // of θ's entry i
  void clampParams();
  bool faultExplains(const State& innovation, Eigen::LLT<Eigen::Matrix<double, kNx, kNx>>& llt);

  EkfOptions opt_;
  double dt_;
  Params nominal_;
  AugVector s_;
  AugMatrix P_;
  AugMatrix Q_;
  Eigen::Matrix<double, kNx, kNx> R_;
  Eigen::Matrix<double, kNx, kNtheta> Jth_ = Eigen::Matrix<double, kNx, kNtheta>::Zero();
  int rejected_ = 0;
  int faults_detected_ = 0;
  State last_rejected_ = State::Zero();  // innovation of the last rejected measurement
  Eigen::Matrix<double, kNconditions, 1> fault_sigma_;  // of the fault hypothesis, per condition
  int gated_in_a_row_ = 0;
  bool lost_ = false;
  int reinitialisations_ = 0;
  bool resync_ = false;  // taking every measurement after gate_patience rejections
  double nis_ = 0.0;
};

}  // namespace quadnav
