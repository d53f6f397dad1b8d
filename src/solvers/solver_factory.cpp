#include "quadnav/solvers/solver_factory.hpp"

#include <stdexcept>
#include <utility>

namespace quadnav {

std::string defaultHessian(const std::string& solver) {
  return solver == "rti" ? "gauss-newton" : "exact";
}

bool takesRiccatiOptions(const std::string& solver) {
  return solver == "riccati" || solver == "rti";
}

std::unique_ptr<OcpSolver> makeOcpSolver(const std::string& solver, const std::string& hessian,
                                         RiccatiOptions riccati, SqpOptions sqp,
                                         IpoptSettings ipopt) {
  if (solver != "riccati" && solver != "ipopt" && solver != "sqp" && solver != "rti")
    throw std::invalid_argument("solver must be 'riccati', 'ipopt', 'sqp' or 'rti', got '" +
                                solver + "'");
  const std::string h = hessian.empty() ? defaultHessian(solver) : hessian;
  if (h != "exact" && h != "gauss-newton")
    throw std::invalid_argument("hessian must be 'exact' or 'gauss-newton', got '" + h + "'");
  if (solver == "ipopt") {
    if (h != "exact")
      throw std::invalid_argument("the " + h +
                                  " Hessian is for the riccati, sqp and rti solvers, not ipopt");
    return std::make_unique<IpoptSolver>(std::move(ipopt));
  }
  const HessianApproximation a =
      h == "gauss-newton" ? HessianApproximation::kGaussNewton : HessianApproximation::kExact;
  sqp.hessian = a;
  if (solver == "sqp") return std::make_unique<SqpSolver>(sqp);
  if (solver == "rti") {
    riccati.hessian = HessianApproximation::kExact;  // the full solves; `hessian` is the steps'
    return std::make_unique<RtiSolver>(sqp, riccati);
  }
  riccati.hessian = a;
  return std::make_unique<RiccatiSolver>(riccati);
}

}  // namespace quadnav
