#pragma once
// The bundled courses and their A* guess, as the tests of the solvers and the closed loop use them.
#include <gtest/gtest.h>

#include <string>

#include "quadnav/course/course_reader.hpp"
#include "quadnav/ocp/ocp_options.hpp"
#include "quadnav/planning/initial_guess.hpp"
#include "quadnav/planning/path.hpp"

namespace quadnav::testing {

/// courses/NAME.json of the source tree.
inline Course bundledCourse(const std::string& name) {
  return loadCourse(std::string(QUADNAV_SOURCE_DIR) + "/courses/" + name + ".json");
}

/// The reach-and-hold guess along the course's A* path (the closed loop's first guess).
inline Trajectory astarGuess(const Course& c) {
  const PlanResult plan = planCourse(c, PlannerOptions{});
  EXPECT_TRUE(plan.solved()) << plan.message;
  return courseGuess(c, plan.path, OcpOptions{}.terminal_margin_steps);
}

}  // namespace quadnav::testing
