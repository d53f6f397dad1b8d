#pragma once
// A sparse nonlinear program  min f(z)  s.t.  g_l ≤ g(z) ≤ g_u,  z_l ≤ z ≤ z_u,  and the
// interface of the solvers that take one. The core library knows no solver; backends (IPOPT)
// are separate targets implementing NlpSolver.
#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

namespace quadnav {

struct NlpDimensions {
  int variables = 0;
  int constraints = 0;
  int jacobian_nonzeros = 0;
  int hessian_nonzeros = 0;  ///< lower triangle of the Lagrangian Hessian
};

/// An NLP with a sparsity pattern fixed at construction; evaluations write values into it.
class SparseNlp {
 public:
  virtual ~SparseNlp() = default;
  virtual NlpDimensions dimensions() const = 0;
  /// Bounds on variables and constraints (±1e20 or ±inf mean none).
  virtual void bounds(double* z_lower, double* z_upper, double* g_lower, double* g_upper) const = 0;
  /// Row and column of every Jacobian non-zero (0-based), in the order of jacobianValues().
  virtual void jacobianStructure(int* rows, int* cols) const = 0;
  /// Row ≥ column of every non-zero of the Lagrangian Hessian's lower triangle.
  virtual void hessianStructure(int* rows, int* cols) const = 0;
  virtual double objective(const double* z) const = 0;
  virtual void gradient(const double* z, double* grad) const = 0;
  virtual void constraints(const double* z, double* g) const = 0;
  virtual void jacobianValues(const double* z, double* values) const = 0;
  /// Values of ∇²(σ f + λᵀ g) in the order of hessianStructure().
  virtual void hessianValues(const double* z, double sigma, const double* lambda,
                             double* values) const = 0;
};

/// A primal–dual point: variables, constraint multipliers, bound multipliers (≥ 0).
struct PrimalDual {
  Eigen::VectorXd z;                  ///< variables
  Eigen::VectorXd lambda;             ///< constraint multipliers (IPOPT's signs)
  Eigen::VectorXd lower_multipliers;  ///< of the variables' lower bounds (≥ 0)
  Eigen::VectorXd upper_multipliers;  ///< of the variables' upper bounds (≥ 0)
  /// The barrier parameter μ at which an interior-point solve stopped here (0: unknown); a warm
  /// start of the Riccati solver resumes at it when above warm_mu_init.
  double barrier = 0.0;
  /// Whether the multipliers are meaningful (a warm start needs them).
  bool hasDuals() const { return lambda.size() > 0; }
};

enum class SolveStatus {
  kSuccess,       ///< converged to the requested tolerances
  kAcceptable,    ///< converged to the solver's "acceptable" tolerances
  kIterationCap,  ///< stopped at the iteration or time limit; the last iterate is returned
  kInfeasible,    ///< the solver found the problem (locally) infeasible
  kFailure,       ///< anything else: numerical trouble, invalid values, an exception
};
std::string_view toString(SolveStatus s);

/// What a solve returns; never only printed.
struct SolveResult {
  SolveStatus status = SolveStatus::kFailure;
  std::string solver_status;  ///< the backend's own word (e.g. IPOPT's return code)
  int iterations = 0;
  double solve_time_s = 0.0;  ///< wall time of the solve
  /// Of solve_time_s, the part that needs no measurement (RTI's preparation phase, or its
  /// warm-up after a full solve; 0 for the solvers that run whole after it).
  double prepare_time_s = 0.0;
  /// Of prepare_time_s, the part after the input was known (RTI's warm-up).
  double warm_up_s = 0.0;
  int qp_iterations = 0;  ///< SQP and RTI: interior-point iterations of their QPs
  double objective = 0.0;
  double max_constraint_violation = 0.0;  ///< on the returned point, unscaled
  PrimalDual solution;                    ///< last iterate (even when not converged)
  /// A warm start too far from feasible, solved cold from its primal point instead (the
  /// Riccati solver's warm_max_infeasibility): a cold retry would repeat it.
  bool restarted_cold = false;
  bool converged() const {
    return status == SolveStatus::kSuccess || status == SolveStatus::kAcceptable;
  }
};

/// Settings that change from one solve to the next.
struct SolveRequest {
  int max_iterations = 45;
  bool warm_start = false;  ///< start from the given duals as well as the primal point
  /// Control steps follow that start from this solve (the closed loop): a solver may make
  /// ready for them after its result is known (RTI's warm-up) and take its closed-loop
  /// settings (the Riccati solver's slack reset and rows left out; docs/ocp.md).
  bool steps_follow = false;
  /// The start is the previous solve's result shifted by one stage, x_0 the new measurement
  /// (Nmpc's warm steps): a solver may move it along that solve's sensitivity to x_0.
  bool shifted = false;
};

class NlpSolver {
 public:
  virtual ~NlpSolver() = default;
  virtual std::string name() const = 0;
  virtual SolveResult solve(const SparseNlp& nlp, const PrimalDual& start,
                            const SolveRequest& request) = 0;
};

/// Largest violation of the variable and constraint bounds at z (0 when feasible).
double maxViolation(const SparseNlp& nlp, const Eigen::VectorXd& z);

/// The bounds and constraint values maxViolation() works on, kept between calls: no allocation
/// once they have held the largest problem (vectors shrink without giving their memory back).
struct ViolationScratch {
  std::vector<double> zl, zu, gl, gu, g;
};
/// maxViolation() on `scratch`'s storage.
double maxViolation(const SparseNlp& nlp, const Eigen::VectorXd& z, ViolationScratch& scratch);

}  // namespace quadnav
