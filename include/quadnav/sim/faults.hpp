#pragma once
// The faults of FaultOptions as the loop meets them: a weakened rotor, wind with gusts, sensor
// outliers and dropouts, each from its own random stream of the flight seed (reproducible).
#include <Eigen/Core>
#include <cstdint>
#include <random>

#include "quadnav/sim/closed_loop.hpp"

namespace quadnav {

class FaultInjector {
 public:
  FaultInjector(const FaultOptions& faults, std::uint64_t seed, double dt);
  /// The measurement as the sensor delivers it: unchanged, replaced by a gross outlier
  /// (`outlier` set: position off by 0.5–1 m, each angle by 0.3–0.6 rad, in random directions),
  /// or lost (returns false).
  bool deliver(State& y, bool& outlier);
  /// The wind over the next control period [m/s, NED]: the mean in its random horizontal
  /// direction plus a first-order Gauss–Markov gust (τ = 2 s; σ = 0.2·S horizontally, 0.1·S
  /// vertically), the discrete form of a Dryden-like spectrum.
  Eigen::Vector3d wind();
  /// The rotors' effectiveness ε_1..4 over the period starting at time t (each delivers
  /// ε_i × its command).
  Eigen::Vector4d rotors(double t) const;

 private:
  FaultOptions f_;
  double a_;  // gust correlation per period exp(−dt/τ)
  Eigen::Vector3d mean_ = Eigen::Vector3d::Zero(), gust_ = Eigen::Vector3d::Zero();
  std::mt19937_64 sensor_rng_, wind_rng_;
  std::uniform_real_distribution<double> unit_{0.0, 1.0};
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace quadnav
