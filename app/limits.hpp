#pragma once
// Bounds every subcommand honours, so no input can exhaust memory or run forever. They are
// options of the program, given before or after the subcommand (`quadnav fly C --time-limit 60`).
#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

#include "quadnav/course/course_reader.hpp"
#include "quadnav/planning/path.hpp"

namespace quadnav::app {

struct RunLimits {
  CourseLimits course;                       ///< file size and obstacle count
  std::int64_t max_grid_cells = 20'000'000;  ///< A* grid (about 10 bytes a cell)
  double time_limit_s = -1.0;                ///< whole command; < 0: the command's default
  double run_time_limit_s = 300.0;           ///< each run of `verify`
};

/// The limits set on the command line (defaults until main() has parsed it).
RunLimits& runLimits();

/// Registers --max-course-bytes, --max-obstacles, --max-grid-cells, --time-limit and
/// --run-time-limit on the program.
void addLimitOptions(CLI::App& app);

/// Exit code and message when a time limit strikes (spec/outputs.md has no code of its own for
/// it: the run did not accomplish its mission, so 1).
inline constexpr int kExitTimeLimit = 1;
/// The code a `verify` run's process ends with when its own limit strikes (told apart by verify).
inline constexpr int kExitRunTimeLimit = 124;

/// Arms a wall-clock alarm: after `seconds` (> 0) the process prints "error: <what> exceeded its
/// time limit of S s (...)" and exits with `code`. Outputs are renamed into place whole, so none is
/// left half-written. seconds ≤ 0 disarms.
void armTimeLimit(double seconds, const std::string& what, int code);

/// Loads a course within runLimits().course.
Course loadLimitedCourse(const std::string& path);

/// planCourse with the grid bounded by runLimits().max_grid_cells; a grid over it is a
/// UsageError (exit 2) naming the option.
PlanResult planWithinLimits(const Course& course, PlannerOptions opt);

}  // namespace quadnav::app
