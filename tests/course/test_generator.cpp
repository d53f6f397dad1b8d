#include <gtest/gtest.h>

#include "quadnav/course/course_reader.hpp"
#include "quadnav/course/generator.hpp"

namespace quadnav {
namespace {

constexpr std::uint64_t kPinnedSeed731 = 7016724744020928401ULL;  // deriveSeed(7, 3, 1)

class Generated : public ::testing::TestWithParam<int> {};

TEST_P(Generated, CoursesAreValidDeterministicAndSpaced) {
  for (bool rotate : {false, true}) {
    GeneratorOptions opt;
    opt.obstacles = GetParam();
    opt.rotate_box = rotate;
    int placed = 0;
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
      const Course c = generateCourse(seed, opt);
      // Valid by the reader's own rules, and the same course twice.
      const std::string text = courseToJson(c).dump();
      ASSERT_NO_THROW(parseCourse(text)) << text;
      EXPECT_EQ(text, courseToJson(generateCourse(seed, opt)).dump());
      EXPECT_LE(static_cast<int>(c.obstacles.size()), GetParam());
      placed += static_cast<int>(c.obstacles.size());
      for (std::size_t i = 0; i < c.obstacles.size(); ++i) {
        EXPECT_GE(c.obstacles[i].signedDistance(c.start.position), 0.5);
        EXPECT_GE(c.obstacles[i].signedDistance(c.target.position), 0.5);
        for (std::size_t j = i + 1; j < c.obstacles.size(); ++j)
          EXPECT_GE(ellipseGap(c.obstacles[i], c.obstacles[j]), opt.min_gap - 1e-9);
      }
      const double speed = (c.target.position - c.start.position).norm() / c.timing.target_time;
      EXPECT_LT(speed, 1.0);
    }
    // Most of the requested obstacles fit (the generator says when fewer do).
    EXPECT_GE(placed, 8 * GetParam()) << "rotate " << rotate;
  }
}

INSTANTIATE_TEST_SUITE_P(ObstacleCounts, Generated, ::testing::Values(0, 1, 5, 10));

TEST(Generator, DerivedSeedsDiffer) {
  EXPECT_NE(deriveSeed(1, 0, 0), deriveSeed(1, 1, 0));
  EXPECT_NE(deriveSeed(1, 0, 0), deriveSeed(1, 0, 1));
  EXPECT_NE(deriveSeed(1, 0, 0), deriveSeed(2, 0, 0));
  // Pinned: the replay commands in results files depend on these values.
  EXPECT_EQ(deriveSeed(7, 3, 1), kPinnedSeed731);
}

}  // namespace
}  // namespace quadnav
