#include "quadnav/solvers/nlp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace quadnav {

std::string_view toString(SolveStatus s) {
  switch (s) {
    case SolveStatus::kSuccess:
      return "success";
    case SolveStatus::kAcceptable:
      return "acceptable";
    case SolveStatus::kIterationCap:
      return "iteration_cap";
    case SolveStatus::kInfeasible:
      return "infeasible";
    case SolveStatus::kFailure:
      return "failure";
  }
  return "unknown";
}

double maxViolation(const SparseNlp& nlp, const Eigen::VectorXd& z) {
  ViolationScratch scratch;
  return maxViolation(nlp, z, scratch);
}

double maxViolation(const SparseNlp& nlp, const Eigen::VectorXd& z, ViolationScratch& scratch) {
  const NlpDimensions d = nlp.dimensions();
  auto& [zl, zu, gl, gu, g] = scratch;
  for (std::vector<double>* v : {&zl, &zu}) v->resize(d.variables);
  for (std::vector<double>* v : {&gl, &gu, &g}) v->resize(d.constraints);
  nlp.bounds(zl.data(), zu.data(), gl.data(), gu.data());
  nlp.constraints(z.data(), g.data());
  double v = 0.0;
  auto upd = [&v](double x, double lo, double hi) {
    if (!std::isfinite(x)) v = std::numeric_limits<double>::infinity();
    v = std::max({v, lo - x, x - hi});
  };
  for (int i = 0; i < d.variables; ++i) upd(z[i], zl[i], zu[i]);
  for (int i = 0; i < d.constraints; ++i) upd(g[i], gl[i], gu[i]);
  return v;
}

}  // namespace quadnav
