#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "quadnav/solvers/log_sum.hpp"

namespace quadnav {
namespace {

double sumOfLogs(const std::vector<double>& d) {
  double s = 0.0;
  for (double x : d) s += std::log(x);
  return s;
}

TEST(LogSum, EqualsTheSumOfLogsOverDistancesOfEveryScale) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> exponent(-300.0, 300.0);
  for (int n : {0, 1, 5, 60, 2000}) {
    std::vector<double> d(n);
    for (double& x : d) x = std::pow(10.0, exponent(rng));
    LogSum s;
    for (double x : d) s.add(x);
    const double ref = sumOfLogs(d);
    EXPECT_NEAR(s.value(), ref, 1e-13 * std::max(1.0, std::abs(ref))) << n << " terms";
  }
}

TEST(LogSum, ManyLargeTermsDoNotOverflow) {
  LogSum s;
  for (int i = 0; i < 5000; ++i) s.add(1.999999);  // mantissas near 2: the product's worst case
  EXPECT_NEAR(s.value(), 5000 * std::log(1.999999), 1e-9);
}

TEST(LogSum, NonPositiveAndNonFiniteTermsReachTheSum) {
  const double inf = std::numeric_limits<double>::infinity();
  auto with = [](double bad) {
    LogSum s;
    s.add(0.5);
    s.add(bad);
    s.add(3.0);
    return s.value();
  };
  EXPECT_TRUE(std::isnan(with(-1e-3)));
  EXPECT_TRUE(std::isnan(with(std::numeric_limits<double>::quiet_NaN())));
  EXPECT_EQ(with(0.0), -inf);
  EXPECT_EQ(with(-0.0), -inf);
  EXPECT_EQ(with(inf), inf);
  // A subnormal distance is a valid one: logged on its own.
  const double tiny = std::numeric_limits<double>::denorm_min();
  EXPECT_NEAR(with(tiny), std::log(0.5) + std::log(tiny) + std::log(3.0), 1e-12);
}

}  // namespace
}  // namespace quadnav
