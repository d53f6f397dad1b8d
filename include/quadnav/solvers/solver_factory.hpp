#pragma once
// The solvers by name, as the program's --solver and the Python module's solver= give them.
#include <memory>
#include <string>

#include "quadnav/solvers/ipopt_solver.hpp"
#include "quadnav/solvers/riccati_solver.hpp"
#include "quadnav/solvers/sqp_solver.hpp"

namespace quadnav {

/// The Hessian a solver uses unless one is named: "gauss-newton" for rti (its steps), else "exact".
std::string defaultHessian(const std::string& solver);

/// Whether `solver` runs the Riccati interior point and so takes RiccatiOptions: riccati, and
/// rti (its full solves).
bool takesRiccatiOptions(const std::string& solver);

/// The solver `solver` (riccati, ipopt, sqp or rti). `hessian` ("exact" or "gauss-newton"; empty
/// for defaultHessian) replaces the Hessian option of `riccati` for the Riccati solver and of `sqp`
/// for SQP and RTI's steps; RTI's full solves take `riccati` with the exact Hessian. Throws
/// std::invalid_argument naming a wrong solver or Hessian, or a Hessian IPOPT does not take.
std::unique_ptr<OcpSolver> makeOcpSolver(const std::string& solver, const std::string& hessian,
                                         RiccatiOptions riccati = {}, SqpOptions sqp = {},
                                         IpoptSettings ipopt = defaultIpoptSettings());

}  // namespace quadnav
