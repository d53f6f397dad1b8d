#include "quadnav/sim/identification.hpp"

#include "quadnav/model/discrete_model.hpp"

namespace quadnav {

double predictionError(const std::vector<State>& x, const std::vector<Input>& u, const Params& th,
                       double dt, int horizon) {
  double sum = 0.0;
  int n = 0;
  for (std::size_t k = 0; k + horizon < x.size() && k + horizon <= u.size(); ++k) {
    State p = x[k];
    for (int h = 0; h < horizon; ++h) p = discreteStep<double, double>(p, u[k + h], th, dt);
    sum += (p - x[k + horizon]).head<9>().norm();
    ++n;
  }
  return n > 0 ? sum / n : 0.0;
}

std::array<double, 6> identifiableCombinations(const Params& th) {
  const double eta = th[kThrustGain];
  return {eta / th[kMass],           th[kArm] * eta / th[kIxx],
          th[kArm] * eta / th[kIyy], th[kYawCoeff] * eta / th[kIzz],
          th[kDrag] / th[kMass],     th[kGravity]};
}

}  // namespace quadnav
