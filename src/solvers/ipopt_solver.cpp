#include "quadnav/solvers/ipopt_solver.hpp"

#include <IpIpoptApplication.hpp>
#include <IpRegOptions.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "quadnav/common/log.hpp"

namespace quadnav {

namespace {

using Ipopt::Index;
using Ipopt::Number;

bool allFinite(const Number* v, Index n) {
  for (Index i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

// Presents a SparseNlp to IPOPT and records the final point.
class TnlpAdapter : public Ipopt::TNLP {
 public:
  TnlpAdapter(const SparseNlp& nlp, const PrimalDual& start, bool warm, SolveResult& out)
      : nlp_(nlp), start_(start), warm_(warm), out_(out), dims_(nlp.dimensions()) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = dims_.variables;
    m = dims_.constraints;
    nnz_jac = dims_.jacobian_nonzeros;
    nnz_h = dims_.hessian_nonzeros;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index, Number* xl, Number* xu, Index, Number* gl, Number* gu) override {
    nlp_.bounds(xl, xu, gl, gu);
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* zl, Number* zu,
                          Index m, bool init_lambda, Number* lambda) override {
    if (init_x) std::copy(start_.z.data(), start_.z.data() + n, x);
    if (init_z || init_lambda) {
      if (!warm_ || !start_.hasDuals()) return false;
      if (init_z) {
        std::copy(start_.lower_multipliers.data(), start_.lower_multipliers.data() + n, zl);
        std::copy(start_.upper_multipliers.data(), start_.upper_multipliers.data() + n, zu);
      }
      if (init_lambda) std::copy(start_.lambda.data(), start_.lambda.data() + m, lambda);
    }
    return true;
  }
  bool eval_f(Index n, const Number* x, bool, Number& f) override {
    f = nlp_.objective(x);
    return std::isfinite(f);
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* g) override {
    nlp_.gradient(x, g);
    return allFinite(g, n);
  }
  bool eval_g(Index, const Number* x, bool, Index m, Number* g) override {
    nlp_.constraints(x, g);
    return allFinite(g, m);
  }
  bool eval_jac_g(Index, const Number* x, bool, Index, Index nele, Index* rows, Index* cols,
                  Number* values) override {
    if (!values) {
      nlp_.jacobianStructure(rows, cols);
      return true;
    }
    nlp_.jacobianValues(x, values);
    return allFinite(values, nele);
  }
  bool eval_h(Index, const Number* x, bool, Number sigma, Index, const Number* lambda, bool,
              Index nele, Index* rows, Index* cols, Number* values) override {
    if (!values) {
      nlp_.hessianStructure(rows, cols);
      return true;
    }
    nlp_.hessianValues(x, sigma, lambda, values);
    return allFinite(values, nele);
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* zl,
                         const Number* zu, Index m, const Number*, const Number* lambda, Number obj,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    PrimalDual& s = out_.solution;
    s.z = Eigen::Map<const Eigen::VectorXd>(x, n);
    s.lower_multipliers = Eigen::Map<const Eigen::VectorXd>(zl, n);
    s.upper_multipliers = Eigen::Map<const Eigen::VectorXd>(zu, n);
    s.lambda = Eigen::Map<const Eigen::VectorXd>(lambda, m);
    out_.objective = obj;
    finalized_ = true;
  }
  bool finalized() const { return finalized_; }

 private:
  const SparseNlp& nlp_;
  const PrimalDual& start_;
  bool warm_;
  SolveResult& out_;
  NlpDimensions dims_;
  bool finalized_ = false;
};

SolveStatus mapStatus(Ipopt::ApplicationReturnStatus s) {
  using namespace Ipopt;
  switch (s) {
    case Solve_Succeeded:
      return SolveStatus::kSuccess;
    case Solved_To_Acceptable_Level:
      return SolveStatus::kAcceptable;
    case Maximum_Iterations_Exceeded:
    case Maximum_CpuTime_Exceeded:
      return SolveStatus::kIterationCap;
    case Infeasible_Problem_Detected:
      return SolveStatus::kInfeasible;
    default:
      return SolveStatus::kFailure;
  }
}

std::string statusName(Ipopt::ApplicationReturnStatus s) {
  using namespace Ipopt;
  switch (s) {
    case Solve_Succeeded:
      return "Solve_Succeeded";
    case Solved_To_Acceptable_Level:
      return "Solved_To_Acceptable_Level";
    case Infeasible_Problem_Detected:
      return "Infeasible_Problem_Detected";
    case Search_Direction_Becomes_Too_Small:
      return "Search_Direction_Becomes_Too_Small";
    case Diverging_Iterates:
      return "Diverging_Iterates";
    case User_Requested_Stop:
      return "User_Requested_Stop";
    case Feasible_Point_Found:
      return "Feasible_Point_Found";
    case Maximum_Iterations_Exceeded:
      return "Maximum_Iterations_Exceeded";
    case Restoration_Failed:
      return "Restoration_Failed";
    case Error_In_Step_Computation:
      return "Error_In_Step_Computation";
    case Maximum_CpuTime_Exceeded:
      return "Maximum_CpuTime_Exceeded";
    case Not_Enough_Degrees_Of_Freedom:
      return "Not_Enough_Degrees_Of_Freedom";
    case Invalid_Problem_Definition:
      return "Invalid_Problem_Definition";
    case Invalid_Option:
      return "Invalid_Option";
    case Invalid_Number_Detected:
      return "Invalid_Number_Detected";
    case Unrecoverable_Exception:
      return "Unrecoverable_Exception";
    case NonIpopt_Exception_Thrown:
      return "NonIpopt_Exception_Thrown";
    case Insufficient_Memory:
      return "Insufficient_Memory";
    case Internal_Error:
      return "Internal_Error";
  }
  return "Unknown_Status";
}

}  // namespace

struct IpoptSolver::Impl {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;

  // Sets one option with the type IPOPT registered for it; false with a reason otherwise.
  bool set(const std::string& key, const std::string& value, std::string& why) {
    Ipopt::SmartPtr<const Ipopt::RegisteredOption> opt = app->RegOptions()->GetOption(key);
    if (!Ipopt::IsValid(opt)) {
      why = "unknown IPOPT option '" + key + "'";
      return false;
    }
    bool ok = false;
    try {
      std::size_t used = 0;
      switch (opt->Type()) {
        case Ipopt::OT_Number: {
          const double v = std::stod(value, &used);
          ok = used == value.size() && std::isfinite(v) && app->Options()->SetNumericValue(key, v);
          break;
        }
        case Ipopt::OT_Integer: {
          const long v = std::stol(value, &used);
          ok = used == value.size() && app->Options()->SetIntegerValue(key, static_cast<int>(v));
          break;
        }
        default:
          ok = app->Options()->SetStringValue(key, value);
          break;
      }
    } catch (const std::exception&) {
      ok = false;
    }
    if (!ok) why = "invalid value '" + value + "' for IPOPT option '" + key + "'";
    return ok;
  }
  void applyAll(const IpoptOptionList& list) {
    std::string why;
    for (const auto& [k, v] : list)
      if (!set(k, v, why)) throw std::invalid_argument(why);
  }
};

IpoptSettings defaultIpoptSettings() {
  IpoptSettings s;
  s.options = {
      {"tol", "1e-3"},
      {"constr_viol_tol", "1e-3"},
      {"compl_inf_tol", "1e-3"},
      {"dual_inf_tol", "1e-3"},
      {"acceptable_tol", "1e-2"},
      {"acceptable_iter", "5"},
      {"mu_strategy", "monotone"},
      {"hessian_approximation", "exact"},
      {"linear_solver", "mumps"},
      {"mumps_pivot_order", "6"},
      {"mumps_permuting_scaling", "0"},
      {"mumps_scaling", "0"},
      {"print_level", "0"},
      {"sb", "yes"},
  };
  s.warm_options = {
      {"warm_start_init_point", "yes"},
      {"warm_start_bound_push", "1e-6"},
      {"warm_start_bound_frac", "1e-6"},
      {"warm_start_slack_bound_push", "1e-6"},
      {"warm_start_slack_bound_frac", "1e-6"},
      {"warm_start_mult_bound_push", "1e-6"},
      {"mu_init", "1e-4"},
  };
  return s;
}

std::pair<std::string, std::string> parseIpoptOption(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw std::invalid_argument("--ipopt " + text + ": expected key=value");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

IpoptSolver::IpoptSolver(IpoptSettings settings)
    : settings_(std::move(settings)), impl_(std::make_unique<Impl>()) {
  impl_->app = IpoptApplicationFactory();
  impl_->app->Options()->SetIntegerValue("print_level", 0);
  impl_->app->Options()->SetStringValue("sb", "yes");
  // From an empty stream: Initialize() would read an "ipopt.opt" in the working directory,
  // a hidden input.
  std::istringstream no_options;
  if (impl_->app->Initialize(no_options) != Ipopt::Solve_Succeeded)
    throw std::runtime_error("IPOPT failed to initialise");
  // Validate every option once, so a bad --ipopt value is an input error before any solve.
  impl_->applyAll(settings_.options);
  impl_->applyAll(settings_.warm_options);
  impl_->applyAll(settings_.options);
  if (log::enabled(log::Level::kDebug)) {
    std::string s = "IPOPT options:";
    for (const auto& [k, v] : settings_.options) s += " " + k + "=" + v;
    s += "; on warm starts:";
    for (const auto& [k, v] : settings_.warm_options) s += " " + k + "=" + v;
    log::debug(s);
  }
}

IpoptSolver::~IpoptSolver() = default;

SolveResult IpoptSolver::solve(const SparseNlp& nlp, const PrimalDual& start,
                               const SolveRequest& request) {
  SolveResult out;
  out.solution = start;
  const bool warm = request.warm_start && start.hasDuals();
  auto& opts = *impl_->app->Options();
  // Reset the warm-start options to IPOPT's own defaults for cold solves.
  if (warm) {
    impl_->applyAll(settings_.warm_options);
  } else {
    opts.SetStringValue("warm_start_init_point", "no");
    opts.SetNumericValue("mu_init", 0.1);
  }
  impl_->applyAll(settings_.options);  // the user's overrides win
  opts.SetIntegerValue("max_iter", request.max_iterations);

  Ipopt::SmartPtr<TnlpAdapter> tnlp = new TnlpAdapter(nlp, start, warm, out);
  const auto t0 = std::chrono::steady_clock::now();
  Ipopt::ApplicationReturnStatus st;
  try {
    st = impl_->app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(Ipopt::GetRawPtr(tnlp)));
  } catch (const std::exception& e) {
    st = Ipopt::NonIpopt_Exception_Thrown;
    log::warning(std::string("IPOPT: exception: ") + e.what());
  }
  out.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.status = mapStatus(st);
  out.solver_status = statusName(st);
  Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = impl_->app->Statistics();
  if (Ipopt::IsValid(stats)) out.iterations = stats->IterationCount();
  if (!tnlp->finalized()) out.status = SolveStatus::kFailure;
  if (!out.solution.z.allFinite()) out.status = SolveStatus::kFailure;
  out.max_constraint_violation = out.solution.z.allFinite()
                                     ? maxViolation(nlp, out.solution.z)
                                     : std::numeric_limits<double>::infinity();
  return out;
}

}  // namespace quadnav
