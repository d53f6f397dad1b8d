#include "quadnav/estimation/ekf.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

#include "quadnav/model/discrete_model.hpp"

namespace quadnav {

void setEstimated(EkfOptions& options, const std::string& list) {
  if (list.empty() || list == "none") return;
  for (std::size_t pos = 0; pos <= list.size();) {
    const std::size_t end = std::min(list.find(',', pos), list.size());
    const std::string name = list.substr(pos, end - pos);
    if (name == "rotors")
      options.estimate_rotors = true;
    else if (name == "wind")
      options.estimate_wind = true;
    else
      throw std::invalid_argument("'" + name + "' in '" + list + "': expected rotors or wind");
    pos = end + 1;
  }
}

std::string estimatedText(const EkfOptions& options) {
  if (options.estimate_rotors && options.estimate_wind) return "rotors,wind";
  if (options.estimate_rotors) return "rotors";
  return options.estimate_wind ? "wind" : "none";
}

namespace {
// Two rejected innovations agree when their difference, in the metric of S, is below this
// fraction of the newer one's NIS (its length below half of the newer one's).
constexpr double kPersistent = 0.25;
}  // namespace

State StateNoise::stddev() const {
  State s;
  s << Eigen::Vector3d::Constant(position), Eigen::Vector3d::Constant(angle),
      Eigen::Vector3d::Constant(velocity), Eigen::Vector3d::Constant(rate);
  return s;
}

StateNoise StateNoise::scaled(double k) const {
  return {position * k, angle * k, velocity * k, rate * k};
}

Ekf::Ekf(const State& x0, const Params& theta0, const EkfOptions& options, double dt)
    : opt_(options), dt_(dt), nominal_(theta0) {
  s_ << x0, theta0;
  P_.setZero();
  Q_.setZero();
  const State r = opt_.measurement.stddev(), q = opt_.process.stddev();
  R_ = r.cwiseProduct(r).asDiagonal();
  P_.topLeftCorner<kNx, kNx>() = R_;
  Q_.topLeftCorner<kNx, kNx>() = q.cwiseProduct(q).asDiagonal();
  for (int i = 0; i < kNtheta; ++i) {
    const Spread sp = spread(i);
    P_(kNx + i, kNx + i) = sp.initial * sp.initial;
    Q_(kNx + i, kNx + i) = sp.walk * sp.walk;
  }
  fault_sigma_.setZero();
  if (opt_.estimate_rotors) fault_sigma_.head<4>().setConstant(opt_.rotor_jump);
  if (opt_.estimate_wind) fault_sigma_.tail<3>().setConstant(opt_.wind_jump);
}

Ekf::Spread Ekf::spread(int i) const {
  const double nominal = nominal_[i];
  // A condition not estimated has no variance: it stays exactly nominal.
  if (i >= kRotor1 && i <= kRotor4)
    return opt_.estimate_rotors ? Spread{opt_.rotor_initial, opt_.rotor_walk} : Spread{};
  if (i >= kWindN) {
    const double k = i == kWindD ? opt_.wind_vertical_factor : 1.0;
    return opt_.estimate_wind ? Spread{k * opt_.wind_initial, k * opt_.wind_walk} : Spread{};
  }
  // A tiny floor keeps P positive definite when a physical parameter is held fixed.
  if (i == kGravity && !opt_.estimate_gravity) return {1e-9 * nominal, 0.0};
  return {opt_.param_initial * nominal, opt_.param_walk * nominal};
}

void Ekf::predict(const Input& u) {
  if (lost_) return;  // nothing to predict from until a measurement restarts the filter
  StateJacobian Jxu;
  ParamJacobian Jth;
  const State x = s_.head<kNx>();
  const Params th = s_.tail<kNtheta>();
  const State xn = discreteStepFullJacobian(x, u, th, dt_, Jxu, Jth);
  AugMatrix F = AugMatrix::Identity();
  F.topLeftCorner<kNx, kNx>() = Jxu.leftCols<kNx>();
  F.topRightCorner<kNx, kNtheta>() = Jth;
  AugMatrix P = F * P_ * F.transpose() + Q_;
  if (opt_.input_noise > 0.0) {
    const auto B = Jxu.rightCols<kNu>();
    P.topLeftCorner<kNx, kNx>().noalias() +=
        (opt_.input_noise * opt_.input_noise) * B * B.transpose();
  }
  if (!inModelDomain(xn) || !P.allFinite()) {
    lost_ = true;
    return;
  }
  Jth_ = Jth;
  s_.head<kNx>() = xn;
  P_ = 0.5 * (P + P.transpose());
}

bool Ekf::update(const State& y) {
  nis_ = std::numeric_limits<double>::quiet_NaN();
  if (!y.allFinite()) {
    ++rejected_;
    return false;
  }
  if (lost_) {
    if (!inModelDomain(y)) {
      ++rejected_;
      return false;
    }
    s_.head<kNx>() = y;
    P_.topLeftCorner<kNx, kNx>() = R_;
    P_.topRightCorner<kNx, kNtheta>().setZero();
    P_.bottomLeftCorner<kNtheta, kNx>().setZero();
    lost_ = false;
    gated_in_a_row_ = 0;
    resync_ = false;
    ++reinitialisations_;
    return true;
  }
  // H = [I 0]: S = P_xx + R, K = P H^T S^-1 (28×12).
  Eigen::LLT<Eigen::Matrix<double, kNx, kNx>> llt(P_.topLeftCorner<kNx, kNx>() + R_);
  if (llt.info() != Eigen::Success) {
    ++rejected_;
    return false;
  }
  const State innovation = y - s_.head<kNx>();
  nis_ = innovation.dot(llt.solve(innovation));
  // A fault in the estimated conditions (a rotor weakened, a gust) during the last step: if that
  // explains a measurement the gate would reject, the filter takes it with the covariance of
  // the fault hypothesis, so the estimate jumps with the fault instead of going blind.
  if (opt_.gate > 0.0 && nis_ > opt_.gate && faultExplains(innovation, llt)) ++faults_detected_;
  // χ² gate: a measurement this unlikely under the filter's own covariance is an outlier. After
  // gate_patience rejections in a row whose innovations agree with each other (a persistent
  // mismatch: the filter is wrong, not the sensor; independent outliers point anywhere) it takes
  // every measurement again until one passes the gate.
  if (opt_.gate > 0.0 && nis_ > opt_.gate && !resync_) {
    const State change = innovation - last_rejected_;
    const bool persistent =
        gated_in_a_row_ > 0 && change.dot(llt.solve(change)) < kPersistent * nis_;
    last_rejected_ = innovation;
    if (++gated_in_a_row_ <= opt_.gate_patience || !persistent) {
      ++rejected_;
      return false;
    }
    resync_ = true;
  }
  if (nis_ <= opt_.gate) resync_ = false;
  gated_in_a_row_ = 0;
  const Eigen::Matrix<double, kNaug, kNx> PHt = P_.leftCols<kNx>();
  const Eigen::Matrix<double, kNaug, kNx> K = llt.solve(PHt.transpose()).transpose();
  const AugVector s = s_ + K * innovation;
  // Joseph form: P = (I − K H) P (I − K H)ᵀ + K R Kᵀ.
  AugMatrix IKH = AugMatrix::Identity();
  IKH.leftCols<kNx>() -= K;
  const AugMatrix P = IKH * P_ * IKH.transpose() + K * R_ * K.transpose();
  if (!s.allFinite() || !P.allFinite()) {
    lost_ = true;
    ++rejected_;
    return false;
  }
  s_ = s;
  P_ = 0.5 * (P + P.transpose());
  clampParams();
  return true;
}

bool Ekf::faultExplains(const State& innovation, Eigen::LLT<Eigen::Matrix<double, kNx, kNx>>& llt) {
  // P_fault = P + G Σ Gᵀ: the conditions as if they had jumped by Σ^½ during the last
  // prediction, G = ∂[x⁺; θ]/∂θ_conditions = [J_θ; I].
  const auto& sigma = fault_sigma_;
  if (sigma.isZero()) return false;
  Eigen::Matrix<double, kNaug, kNconditions> G = Eigen::Matrix<double, kNaug, kNconditions>::Zero();
  G.topRows<kNx>() = Jth_.rightCols<kNconditions>() * sigma.asDiagonal();
  G.bottomRows<kNconditions>() = sigma.asDiagonal();
  const AugMatrix P_fault = P_ + G * G.transpose();
  const Eigen::LLT<Eigen::Matrix<double, kNx, kNx>> fault(P_fault.topLeftCorner<kNx, kNx>() + R_);
  if (fault.info() != Eigen::Success) return false;
  const double nis = innovation.dot(fault.solve(innovation));
  if (!(nis <= opt_.gate)) return false;
  P_ = P_fault;
  llt = fault;
  nis_ = nis;
  return true;
}

Params Ekf::paramStddev() const { return P_.diagonal().tail<kNtheta>().cwiseSqrt(); }

void Ekf::clampParams() {
  for (int i = 0; i < kNphysical; ++i)
    s_[kNx + i] =
        std::clamp(s_[kNx + i], opt_.min_ratio * nominal_[i], opt_.max_ratio * nominal_[i]);
  for (int i = kRotor1; i <= kRotor4; ++i)
    s_[kNx + i] = std::clamp(s_[kNx + i], opt_.rotor_min, opt_.rotor_max);
  for (int i = kWindN; i <= kWindD; ++i)
    s_[kNx + i] = std::clamp(s_[kNx + i], -opt_.wind_max, opt_.wind_max);
}

}  // namespace quadnav
