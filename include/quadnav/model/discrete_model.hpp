#pragma once
// The sampled vehicle model x⁺ = F(x, u, θ) = RK4 of spec/model.md over Ts, and its derivatives.
#include <Eigen/Core>

#include "quadnav/model/dynamics.hpp"
#include "quadnav/model/lanes.hpp"
#include "quadnav/model/rk4.hpp"

namespace quadnav {

/// x⁺ = RK4(f, x, u, θ, h): one step of the continuous model, any scalar types.
template <typename T, typename P>
StateT<T> discreteStep(const StateT<T>& x, const InputT<T>& u, const ParamsT<P>& th, double h) {
  auto f = [&th](const StateT<T>& xs, const InputT<T>& us) { return dynamics<T, P>(xs, us, th); };
  return rk4Step(f, x, u, h);
}

template <typename T>
using StateJacobianT = Eigen::Matrix<T, kNx, kNx + kNu>;
using StateJacobian = StateJacobianT<double>;               ///< ∂x⁺/∂(x, u), 12×16
using ParamJacobian = Eigen::Matrix<double, kNx, kNtheta>;  ///< ∂x⁺/∂θ, 12×9

/// x⁺ and its Jacobian ∂x⁺/∂[x; u] by forward-mode automatic differentiation.
State discreteStepJacobian(const State& x, const Input& u, const Params& th, double h,
                           StateJacobian& J);

/// x⁺ and the Jacobians with respect to [x; u] and θ (for the estimator), by forward-mode AD.
State discreteStepFullJacobian(const State& x, const Input& u, const Params& th, double h,
                               StateJacobian& Jxu, ParamJacobian& Jth);

/// Nonlinear variables of F: the angles, the rates and the inputs (positions and velocities
/// enter F linearly, so the Hessian of λᵀF is zero in their rows and columns).
inline constexpr int kNonlinearVars = 10;
/// Position of the nonlinear variables in [x; u] (0-based, into the 16-vector).
inline constexpr int kNonlinearIndex[kNonlinearVars] = {3, 4, 5, 9, 10, 11, 12, 13, 14, 15};

template <typename T>
using NonlinearHessianT = Eigen::Matrix<T, kNonlinearVars, kNonlinearVars>;
using NonlinearHessian = NonlinearHessianT<double>;

/// H = ∇²_{[x;u]} (λᵀ F(x, u, θ)) restricted to the nonlinear variables (10×10), by
/// second-order forward-mode AD through the whole RK4 step. Returns λᵀ F. The reference for
/// discreteStepDerivatives (tests, benchmarks).
double discreteStepLagrangianHessian(const State& x, const Input& u, const Params& th, double h,
                                     const State& lambda, NonlinearHessian& H);

/// x⁺ = F, its Jacobian J = ∂F/∂[x; u] and H = ∇²(λᵀF) on the nonlinear variables, in one
/// pass through RK4: the stage points y_j with their Jacobians Y_j = ∂y_j/∂(x, u), propagated
/// by the model's Jacobian ∂f/∂(x, u), then
///   H = Σ_j W_jᵀ ∇²(ν_jᵀ f)(y_j, u) W_j,
/// with ν_j the adjoint of RK4's stage j and W_j = ∂(y_j, u)/∂(x, u) on the nonlinear
/// variables (the attitude and the rates do not depend on position or velocity, so W_j is
/// 10×10). ∂f/∂(x, u) and ∇²(νᵀ f) are written out by hand, block by block of the model
/// (eulerRates, thrustAcceleration, angularAcceleration), from one evaluation of each stage
/// point's sines, cosines and tangent. F is discreteStep's, bit for bit; J and H equal the AD of
/// the whole step (discreteStepJacobian, discreteStepLagrangianHessian) to rounding, about 10×
/// faster than the latter (docs/benchmarks.md).
State discreteStepDerivatives(const State& x, const Input& u, const Params& th, double h,
                              const State& lambda, StateJacobian& J, NonlinearHessian& H);
/// The same for kLanes stages at once, one per lane (the solvers' evaluations): the same
/// arithmetic, but for sin and cos (std::experimental::simd's, within 2 ulp of libm's); F is
/// discreteStep<Lanes>'s, bit for bit.
StateT<Lanes> discreteStepDerivatives(const StateT<Lanes>& x, const InputT<Lanes>& u,
                                      const Params& th, double h, const StateT<Lanes>& lambda,
                                      StateJacobianT<Lanes>& J, NonlinearHessianT<Lanes>& H);

}  // namespace quadnav
