#pragma once
// Lanes: the doubles of one SIMD register (std::experimental::native_simd: 8 with AVX-512, 4 with
// AVX2, 2 with SSE2), a scalar type for the model's templates that evaluates that many stages at
// once, lane by lane: a lane's result does not depend on the other lanes' values (tested), so
// batches may be formed in any way.
#include <Eigen/Core>
#include <experimental/simd>

namespace quadnav {

using Lanes = std::experimental::native_simd<double>;
inline constexpr int kLanes = static_cast<int>(Lanes::size());

}  // namespace quadnav

namespace Eigen {
/// Eigen's traits of Lanes: a real scalar (not vectorised by Eigen itself: each of its
/// operations is already one SIMD operation over the lanes); double literals broadcast.
template <>
struct NumTraits<quadnav::Lanes> : GenericNumTraits<double> {
  using Real = quadnav::Lanes;
  using NonInteger = quadnav::Lanes;
  using Nested = quadnav::Lanes;
  using Literal = double;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 1,
    AddCost = 1,
    MulCost = 1
  };
};
template <typename Op>
struct ScalarBinaryOpTraits<quadnav::Lanes, double, Op> {
  using ReturnType = quadnav::Lanes;
};
template <typename Op>
struct ScalarBinaryOpTraits<double, quadnav::Lanes, Op> {
  using ReturnType = quadnav::Lanes;
};
}  // namespace Eigen
