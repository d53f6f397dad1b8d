#pragma once
// The simulated true vehicle, its perturbed parameters and its sensors.
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "quadnav/course/course.hpp"
#include "quadnav/estimation/ekf.hpp"

namespace quadnav {

/// Parameters drawn as spec/model.md's "p % perturbation": each of parameters 1–8 uniformly in
/// nominal·[1 − p, 1 + p]; gravity too when `gravity` is set. Throws std::invalid_argument
/// unless 0 ≤ p ≤ 1 (NaN included).
Params perturbParams(const Params& nominal, double p, std::mt19937_64& rng, bool gravity = false);

/// The plant's parameters of a flight: the course's true_vehicle when perturb < 0, else
/// model.md's perturbation of its vehicle drawn from `seed` (a random stream of its own, so the
/// same seed gives the same vehicle whatever the noise settings); perturbParams' exception for a
/// perturb above 1 or NaN.
Params flightParams(const Course& c, double perturb, bool perturb_gravity, std::uint64_t seed);

/// "none", "default" or a scale factor K ≥ 0 of the default measurement noise; throws
/// std::invalid_argument naming the text otherwise.
StateNoise measurementNoiseFrom(const std::string& text);

/// Everything the plant recorded: the state at t = 0 and after every sub-step, and the input
/// applied on the interval that starts at each sample (spec/outputs.md, plant.csv).
struct PlantRecord {
  std::vector<double> t;
  std::vector<State> x;
  std::vector<Input> u;
  std::vector<Eigen::Vector3d> positions() const;
};

/// The true vehicle: integrates spec/model.md with its own parameters, `substeps` RK4 steps per
/// control period, the input held over the period. Its state must stay where the model holds:
/// finite, pitch strictly inside ±90° (the singularity of the ZYX Euler angles).
class Plant {
 public:
  Plant(const State& x0, const Params& theta, double dt, int substeps);
  /// Applies u for one control period and records every sub-step.
  bool step(const Input& u) { return step(u, 0, u); }
  /// Applies `held` for the first `held_substeps` sub-steps of the period, then u. Returns false,
  /// and leaves state and record at the period's start, when a sub-step leaves the model's
  /// domain (the vehicle tumbled: tumbledAt() is that sub-step's time; in the first period the
  /// record gets the input of the t = 0 sample).
  bool step(const Input& held, int held_substeps, const Input& u);
  /// When a sub-step left the model's domain (empty while it has not).
  std::optional<double> tumbledAt() const { return tumbled_at_; }
  int substeps() const { return substeps_; }
  const State& state() const { return x_; }
  double time() const { return t_; }
  const Params& params() const { return theta_; }
  const PlantRecord& record() const { return rec_; }
  /// The air's velocity (NED, m/s) from now on: drag acts on the velocity relative to it.
  void setWind(const Eigen::Vector3d& w) { theta_.segment<3>(kWindN) = w; }
  /// The rotors' effectiveness from now on: rotor i delivers ε_i × its command.
  void setRotors(const Eigen::Vector4d& e) { theta_.segment<4>(kRotor1) = e; }

 private:
  State x_;
  Params theta_;
  double dt_;
  int substeps_;
  double t_ = 0.0;
  int steps_ = 0;
  std::optional<double> tumbled_at_;
  PlantRecord rec_;
};

/// Full-state measurement with additive Gaussian noise (deterministic for a seed).
class Sensor {
 public:
  Sensor(const StateNoise& noise, std::uint64_t seed) : std_(noise.stddev()), rng_(seed) {}
  State measure(const State& x);

 private:
  State std_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace quadnav
