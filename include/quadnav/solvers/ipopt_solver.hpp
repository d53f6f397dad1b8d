#pragma once
// The interior-point backend: IPOPT (Debian's 3.11 with MUMPS) behind NlpSolver.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "quadnav/ocp/ocp_solver.hpp"
#include "quadnav/solvers/nlp.hpp"

namespace quadnav {

/// IPOPT options as ordered key/value text; each value's type (integer, number, string) is
/// taken from IPOPT's own registry, so "tol=1e-8" and "max_iter=100" both work.
using IpoptOptionList = std::vector<std::pair<std::string, std::string>>;

struct IpoptSettings {
  /// Applied to every solve (the defaults of docs/ocp.md, then the user's overrides).
  IpoptOptionList options;
  /// Applied on top of `options` when a solve is warm started.
  IpoptOptionList warm_options;
};

/// Defaults from Table II of the design (tol = constr_viol_tol = compl_inf_tol = 1e-3, exact
/// Hessian, MUMPS with pivot order 6 and no scaling, silent) except monotone μ (measured faster
/// than the design's adaptive μ, docs/ocp.md); warm starts with multipliers, bound pushes 1e-6
/// and μ_init 1e-4.
IpoptSettings defaultIpoptSettings();

/// Parses "key=value" (as given to --ipopt); throws std::invalid_argument naming the text.
std::pair<std::string, std::string> parseIpoptOption(const std::string& text);

/// IPOPT on any SparseNlp, and on the flat view of the NMPC problem as an OcpSolver.
class IpoptSolver : public NlpSolver, public OcpSolver {
 public:
  /// Validates every option against IPOPT's registry; throws std::invalid_argument naming the
  /// first bad key or value.
  explicit IpoptSolver(IpoptSettings settings = defaultIpoptSettings());
  ~IpoptSolver() override;
  std::string name() const override { return "ipopt"; }
  SolveResult solve(const SparseNlp& nlp, const PrimalDual& start,
                    const SolveRequest& request) override;
  SolveResult solveOcp(const MultipleShootingProblem& problem, const PrimalDual& start,
                       const SolveRequest& request) override {
    return solve(problem, start, request);
  }
  const IpoptSettings& settings() const { return settings_; }

 private:
  struct Impl;
  IpoptSettings settings_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace quadnav
