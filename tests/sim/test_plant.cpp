#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "quadnav/sim/plant.hpp"
#include "tests/bundled_courses.hpp"

namespace quadnav {
namespace {

using testing::bundledCourse;

TEST(Plant, APerturbationDrawsEachParameterWithinItsBand) {
  const Course c = bundledCourse("default");
  const Params& nominal = c.vehicle.params;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Params th = flightParams(c, 0.2, false, seed);
    for (int i = 0; i < kNphysical; ++i) {
      const double ratio = th[i] / nominal[i];
      if (i == kGravity) {
        EXPECT_EQ(th[i], nominal[i]);
      } else {
        EXPECT_GE(ratio, 0.8) << kParamNames[i];
        EXPECT_LE(ratio, 1.2) << kParamNames[i];
      }
    }
    const Params again = flightParams(c, 0.2, false, seed);
    EXPECT_TRUE((th.array() == again.array()).all());  // the same seed, the same vehicle
  }
  EXPECT_TRUE((flightParams(c, -1.0, false, 1).array() == c.true_vehicle.params.array()).all());
}

TEST(Plant, APerturbationOutsideZeroToOneIsRejected) {
  const Course c = bundledCourse("default");
  for (const double p :
       {std::numeric_limits<double>::quiet_NaN(), 1.5, std::numeric_limits<double>::infinity()})
    EXPECT_THROW(flightParams(c, p, false, 1), std::invalid_argument) << p;
  std::mt19937_64 rng(1);
  EXPECT_THROW(perturbParams(c.vehicle.params, -0.1, rng), std::invalid_argument);
  EXPECT_NO_THROW(perturbParams(c.vehicle.params, 1.0, rng));
}

}  // namespace
}  // namespace quadnav
