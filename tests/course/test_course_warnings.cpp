#include <gtest/gtest.h>

#include <string>

#include "quadnav/course/course_warnings.hpp"
#include "quadnav/ocp/ocp_options.hpp"
#include "tests/bundled_courses.hpp"

namespace quadnav {
namespace {

using testing::bundledCourse;

// With the NMPC's window, five samples before the target time.
std::vector<std::string> warnings(const Course& c) {
  return timingWarnings(c, OcpOptions{}.terminal_margin_steps);
}

TEST(TimingWarnings, NoneForTheBundledCourses) {
  for (const char* name : {"default", "rotated", "flyover", "narrow10", "maze", "forest"})
    EXPECT_TRUE(warnings(bundledCourse(name)).empty()) << name;
}

// Due in 2.5 s, the default course's 8.9 m take 4.5 m/s on average: nodes 0.45 m apart, and
// obstacle 3 (0.4 × 1.0 m, the sharpest: curvature radius 0.23 m inflated) can be cut past its
// inflation; the round ones cannot at that spacing. Due in 2.2 s obstacle 0 too (where the
// flights with --presolve hit it, README "Tight timing").
TEST(TimingWarnings, ATightTimingNamesTheObstaclesAChordCanCut) {
  Course c = bundledCourse("default");
  c.timing.target_time = 2.5;
  std::vector<std::string> w = warnings(c);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("of obstacles [3] "), std::string::npos) << w[0];
  c.timing.target_time = 2.2;
  w = warnings(c);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("of obstacles [0], [3] "), std::string::npos) << w[0];
  c.obstacles.clear();
  EXPECT_TRUE(warnings(c).empty());
}

// A wall 6 cm thick is thinner than the nodes' spacing even at the default timing.
TEST(TimingWarnings, AThinWallIsNamedAtAnyTiming) {
  Course c = bundledCourse("default");
  c.obstacles.resize(1);
  c.obstacles[0].semi_axes = {0.03, 2.0};
  const std::vector<std::string> w = warnings(c);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("of obstacles [0] "), std::string::npos) << w[0];
}

// (Due in 0.5 s the window opens at 0: no speed to speak of.)
TEST(TimingWarnings, ATargetTimeBelowTheFastestTravelIsNamed) {
  Course c = bundledCourse("default");
  c.timing.target_time = 0.5;
  const std::vector<std::string> w = warnings(c);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("cannot be reached in time"), std::string::npos) << w[0];
}

}  // namespace
}  // namespace quadnav
