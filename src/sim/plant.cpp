#include "quadnav/sim/plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "quadnav/model/discrete_model.hpp"

namespace quadnav {

Params perturbParams(const Params& nominal, double p, std::mt19937_64& rng, bool gravity) {
  if (!(p >= 0.0 && p <= 1.0))
    throw std::invalid_argument("perturbation must be in [0, 1], got " + std::to_string(p));
  Params th = nominal;
  std::uniform_real_distribution<double> U(1.0 - p, 1.0 + p);
  for (int i = 0; i < kNphysical; ++i) {
    if (i == kGravity && !gravity) continue;
    th[i] = nominal[i] * U(rng);
  }
  return th;
}

Params flightParams(const Course& c, double perturb, bool perturb_gravity, std::uint64_t seed) {
  if (perturb < 0.0) return c.true_vehicle.params;
  std::mt19937_64 rng(seed * 0x2545F4914F6CDD1DULL + 7);
  return perturbParams(c.vehicle.params, perturb, rng, perturb_gravity);
}

StateNoise measurementNoiseFrom(const std::string& s) {
  if (s == "none") return StateNoise{}.scaled(0.0);
  if (s == "default") return StateNoise{};
  try {
    std::size_t used = 0;
    const double k = std::stod(s, &used);
    if (used == s.size() && k >= 0.0 && std::isfinite(k)) return StateNoise{}.scaled(k);
  } catch (const std::exception&) {
  }
  throw std::invalid_argument(s + ": expected none, default or a scale factor >= 0");
}

std::vector<Eigen::Vector3d> PlantRecord::positions() const {
  std::vector<Eigen::Vector3d> p(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) p[i] = x[i].head<3>();
  return p;
}

Plant::Plant(const State& x0, const Params& theta, double dt, int substeps)
    : x_(x0), theta_(theta), dt_(dt), substeps_(substeps) {
  rec_.t.push_back(0.0);
  rec_.x.push_back(x0);
}

bool Plant::step(const Input& held, int held_substeps, const Input& u) {
  const double h = dt_ / substeps_;
  // Times from integer counts, so they do not drift by accumulated rounding.
  const auto time = [&](int s) {
    return (static_cast<double>(steps_) + static_cast<double>(s + 1) / substeps_) * dt_;
  };
  const std::size_t start = rec_.x.size();
  State x = x_;
  for (int s = 0; s < substeps_; ++s) {
    rec_.u.push_back(s < held_substeps ? held : u);
    x = discreteStep<double, double>(x, rec_.u.back(), theta_, h);
    if (!inModelDomain(x)) {
      tumbled_at_ = time(s);
      // Back to the period's start; the sample at t = 0 keeps the input applied after it
      // (plant.csv's convention).
      rec_.u.resize(std::max<std::size_t>(start - 1, 1));
      rec_.t.resize(start);
      rec_.x.resize(start);
      return false;
    }
    rec_.t.push_back(time(s));
    rec_.x.push_back(x);
  }
  x_ = x;
  t_ = rec_.t.back();
  ++steps_;
  return true;
}

State Sensor::measure(const State& x) {
  State y;
  for (int i = 0; i < kNx; ++i) y[i] = x[i] + std_[i] * normal_(rng_);
  return y;
}

}  // namespace quadnav
