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
  const NlpDimensions d = nlp.dimensions();
  Eigen::VectorXd zl(d.variables), zu(d.variables), gl(d.constraints), gu(d.constraints),
      g(d.constraints);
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
