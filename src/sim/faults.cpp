#include "quadnav/sim/faults.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace quadnav {

namespace {
constexpr double kGustTau = 2.0;  // s
// Gust standard deviation per axis as a fraction of the mean wind speed.
const Eigen::Vector3d kGustSigma(0.2, 0.2, 0.1);
}  // namespace

void setRotorFault(FaultOptions& f, const std::string& text) {
  const auto colon = text.find(':'), at = text.find('@');
  bool ok = colon != std::string::npos && at != std::string::npos && colon < at;
  int rotor = 0;
  double factor = 0.0, time = 0.0;
  if (ok) try {
      std::size_t u1 = 0, u2 = 0, u3 = 0;
      const std::string a = text.substr(0, colon), b = text.substr(colon + 1, at - colon - 1),
                        c = text.substr(at + 1);
      rotor = std::stoi(a, &u1);
      factor = std::stod(b, &u2);
      time = std::stod(c, &u3);
      ok = u1 == a.size() && u2 == b.size() && u3 == c.size();
    } catch (const std::exception&) {
      ok = false;
    }
  if (!ok || rotor < 1 || rotor > 4 || !(factor >= 0.0 && factor <= 1.0) ||
      !(time >= 0.0 && std::isfinite(time)))
    throw std::invalid_argument(text +
                                ": expected I:F@T, rotor I in 1..4, factor F in [0, 1], time "
                                "T >= 0 s (e.g. 2:0.8@3.0)");
  f.rotor = rotor - 1;
  f.rotor_factor = factor;
  f.rotor_time = time;
}

FaultInjector::FaultInjector(const FaultOptions& faults, std::uint64_t seed, double dt)
    : f_(faults),
      a_(std::exp(-dt / kGustTau)),
      sensor_rng_(seed * 0x9E3779B97F4A7C15ULL + 0x51),
      wind_rng_(seed * 0xBF58476D1CE4E5B9ULL + 0x77) {
  if (f_.wind_speed > 0.0) {
    const double heading = 2.0 * std::numbers::pi * unit_(wind_rng_);
    mean_ = f_.wind_speed * Eigen::Vector3d(std::cos(heading), std::sin(heading), 0.0);
    for (int i = 0; i < 3; ++i) gust_[i] = kGustSigma[i] * f_.wind_speed * normal_(wind_rng_);
  }
}

bool FaultInjector::deliver(State& y, bool& outlier) {
  outlier = false;
  if (f_.dropout_prob > 0.0 && unit_(sensor_rng_) < f_.dropout_prob) return false;
  if (f_.outlier_prob > 0.0 && unit_(sensor_rng_) < f_.outlier_prob) {
    outlier = true;
    Eigen::Vector3d dir(normal_(sensor_rng_), normal_(sensor_rng_), normal_(sensor_rng_));
    dir.normalize();
    y.segment<3>(kPx) += (0.5 + 0.5 * unit_(sensor_rng_)) * dir;
    for (int i = kRoll; i <= kYaw; ++i)
      y[i] += (unit_(sensor_rng_) < 0.5 ? -1.0 : 1.0) * (0.3 + 0.3 * unit_(sensor_rng_));
  }
  return true;
}

Eigen::Vector3d FaultInjector::wind() {
  if (f_.wind_speed <= 0.0) return Eigen::Vector3d::Zero();
  const double b = std::sqrt(1.0 - a_ * a_);
  for (int i = 0; i < 3; ++i)
    gust_[i] = a_ * gust_[i] + b * kGustSigma[i] * f_.wind_speed * normal_(wind_rng_);
  return mean_ + gust_;
}

Eigen::Vector4d FaultInjector::rotors(double t) const {
  Eigen::Vector4d e = Eigen::Vector4d::Ones();
  if (f_.rotor >= 0 && t >= f_.rotor_time) e[f_.rotor] = f_.rotor_factor;
  return e;
}

}  // namespace quadnav
