#include "limits.hpp"

#include <signal.h>
#include <sys/time.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "commands.hpp"
#include "validators.hpp"

namespace quadnav::app {

namespace {

// Prepared before the alarm is armed: the handler may only call async-signal-safe functions.
char g_message[512];
std::size_t g_length = 0;
int g_code = kExitTimeLimit;

void onAlarm(int) {
  const ssize_t w = ::write(STDERR_FILENO, g_message, g_length);
  (void)w;
  ::_exit(g_code);
}

}  // namespace

RunLimits& runLimits() {
  static RunLimits limits = [] {
    RunLimits l;
    l.course.max_bytes_name = "--max-course-bytes";
    l.course.max_obstacles_name = "--max-obstacles";
    return l;
  }();
  return limits;
}

void addLimitOptions(CLI::App& app) {
  RunLimits& l = runLimits();
  app.add_option("--max-course-bytes", l.course.max_bytes, "Largest course file accepted [bytes]")
      ->check(nonNegative())
      ->capture_default_str();
  app.add_option("--max-obstacles", l.course.max_obstacles, "Most obstacles a course may have")
      ->check(nonNegative())
      ->capture_default_str();
  app.add_option("--max-grid-cells", l.max_grid_cells,
                 "Largest A* grid (memory bound, about 10 bytes a cell)")
      ->check(positive())
      ->capture_default_str();
  app.add_option("--time-limit", l.time_limit_s,
                 "Wall-clock limit of the whole command [s], 0: none (default 600 s; verify: none, "
                 "each run has --run-time-limit)")
      ->check(nonNegative());
  app.add_option("--run-time-limit", l.run_time_limit_s,
                 "Wall-clock limit of each verify run [s], 0: none")
      ->check(nonNegative())
      ->capture_default_str();
}

void armTimeLimit(double seconds, const std::string& what, int code) {
  itimerval t{};
  if (seconds > 0 && std::isfinite(seconds)) {
    std::snprintf(g_message, sizeof g_message,
                  "error: %s exceeded its time limit of %g s (set with --time-limit or "
                  "--run-time-limit; 0: none)\n",
                  what.c_str(), seconds);
    g_length = std::strlen(g_message);
    g_code = code;
    struct sigaction sa {};
    sa.sa_handler = onAlarm;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGALRM, &sa, nullptr);
    t.it_value.tv_sec = static_cast<time_t>(seconds);
    t.it_value.tv_usec = static_cast<suseconds_t>((seconds - std::floor(seconds)) * 1e6);
    if (t.it_value.tv_sec == 0 && t.it_value.tv_usec == 0) t.it_value.tv_usec = 1;
  }
  setitimer(ITIMER_REAL, &t, nullptr);
}

Course loadLimitedCourse(const std::string& path) { return loadCourse(path, runLimits().course); }

PlanResult planWithinLimits(const Course& course, PlannerOptions opt) {
  opt.grid.max_cells = runLimits().max_grid_cells;
  try {
    return planCourse(course, opt);
  } catch (const std::length_error& e) {
    throw UsageError(std::string(e.what()) + "; the limit is --max-grid-cells");
  }
}

}  // namespace quadnav::app
