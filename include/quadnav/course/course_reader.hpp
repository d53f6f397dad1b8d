#pragma once
// Reading and validating `quadnav-course/1` files (spec/course-format.md).
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "quadnav/course/course.hpp"

namespace quadnav {

/// A course that could not be read: one message per problem, each naming the JSON path
/// (e.g. "obstacles[2].semi_axes[1]: must be > 0, got -0.2").
class CourseError : public std::runtime_error {
 public:
  CourseError(std::string source, std::vector<std::string> problems);
  const std::vector<std::string>& problems() const { return problems_; }
  const std::string& source() const { return source_; }

 private:
  std::string source_;
  std::vector<std::string> problems_;
};

/// Bounds on what a course may ask for, so a hostile file cannot exhaust memory.
struct CourseLimits {
  std::size_t max_bytes = 16u << 20;  ///< largest course text [bytes]
  std::size_t max_obstacles = 1000;   ///< most obstacles
  /// How messages name each limit, so a caller can say where it is set (e.g. its option).
  std::string max_bytes_name = "max_bytes";
  std::string max_obstacles_name = "max_obstacles";
};

/// Parses and validates course text; `source` names it in messages. Throws CourseError (also
/// when the text or its obstacle list exceeds `limits`).
Course parseCourse(const std::string& text, const std::string& source = "<course>",
                   const CourseLimits& limits = {});

/// Reads and validates the course file at `path` (its size checked before reading). Throws
/// CourseError.
Course loadCourse(const std::string& path, const CourseLimits& limits = {});

/// The course as a `quadnav-course/1` JSON object (all keys written out, angles in degrees);
/// parseCourse(courseToJson(c).dump()) reproduces c.
nlohmann::json courseToJson(const Course& course);

}  // namespace quadnav
