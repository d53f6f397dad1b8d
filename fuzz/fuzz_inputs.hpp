#pragma once
// The bodies of the fuzz targets, shared with the regression test (tests/regressions/): each
// accepts any bytes, may reject them only with CourseError (or the planner's limit errors), and
// aborts on a broken promise, which libFuzzer and the test both report.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "quadnav/course/course_reader.hpp"
#include "quadnav/planning/path.hpp"

namespace quadnav::fuzz {

inline void require(bool ok) {
  if (!ok) std::abort();
}

/// Course reader + validator: either a course that passes its own invariants or a CourseError
/// with at least one message.
inline void courseParserInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const Course c = parseCourse(text, "<fuzz>");
    require(c.timing.sample_time > 0 && std::isfinite(c.timing.target_time));
    require(c.target.tolerance > 0 && c.box.size().allFinite());
    require(std::isfinite(c.inflation()) && c.inflation() >= 0);
    // What the program writes back must read again.
    (void)parseCourse(courseToJson(c).dump(), "<fuzz round trip>");
  } catch (const CourseError& e) {
    require(!e.problems().empty());
  }
}

/// The planner on whatever parses, on a coarse grid with a small cell cap and deadline: either a
/// path from the start to the target or a status with a message.
inline void plannerInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  Course c;
  try {
    c = parseCourse(text, "<fuzz>");
  } catch (const CourseError&) {
    return;
  }
  PlannerOptions opt;
  opt.grid.resolution = 0.25;
  opt.grid.max_cells = 200'000;
  opt.deadline_s = 2.0;
  try {
    const PlanResult r = planCourse(c, opt);
    if (r.solved()) {
      require(r.path.size() >= 2);
      require((r.path.front() - c.start.position).norm() < 1e-9);
      require((r.path.back() - c.target.position).norm() < 1e-9);
      for (const auto& p : r.path) require(p.allFinite());
    } else {
      require(!r.message.empty());
    }
  } catch (const std::length_error&) {
    // The grid would exceed max_cells: the configured memory bound, said with its size.
  }
}

}  // namespace quadnav::fuzz
