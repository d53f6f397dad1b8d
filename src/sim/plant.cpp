#include "quadnav/sim/plant.hpp"

#include "quadnav/model/discrete_model.hpp"

namespace quadnav {

Params perturbParams(const Params& nominal, double p, std::mt19937_64& rng, bool gravity) {
  Params th = nominal;
  std::uniform_real_distribution<double> U(1.0 - p, 1.0 + p);
  for (int i = 0; i < kNtheta; ++i) {
    if (i == kGravity && !gravity) continue;
    th[i] = nominal[i] * U(rng);
  }
  return th;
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

void Plant::step(const Input& held, int held_substeps, const Input& u) {
  const double h = dt_ / substeps_;
  for (int s = 0; s < substeps_; ++s) {
    const Input& us = s < held_substeps ? held : u;
    rec_.u.push_back(us);
    x_ = discreteStep<double, double>(x_, us, theta_, h);
    // Times from integer counts, so they do not drift by accumulated rounding.
    t_ = (static_cast<double>(steps_) + static_cast<double>(s + 1) / substeps_) * dt_;
    rec_.t.push_back(t_);
    rec_.x.push_back(x_);
  }
  ++steps_;
}

State Sensor::measure(const State& x) {
  State y;
  for (int i = 0; i < kNx; ++i) y[i] = x[i] + std_[i] * normal_(rng_);
  return y;
}

}  // namespace quadnav
