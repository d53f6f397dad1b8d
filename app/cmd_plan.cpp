// `quadnav plan COURSE [--resolution R] [--samples N] --out FILE.csv`: the A* path.
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "limits.hpp"
#include "quadnav/course/course_reader.hpp"
#include "quadnav/planning/path.hpp"
#include "quadnav/report/csv.hpp"
#include "quadnav/report/files.hpp"
#include "validators.hpp"

namespace quadnav::app {

namespace {
struct PlanArgs {
  std::string course;
  std::string out;
  double resolution = 0.1;
  int samples = 0;
  double deadline = 5.0;
};

int runPlan(const PlanArgs& a) {
  const Course c = loadLimitedCourse(a.course);
  PlannerOptions opt;
  opt.grid.resolution = a.resolution;
  opt.deadline_s = a.deadline;
  const PlanResult r = planWithinLimits(c, opt);
  std::printf("grid     %d cells at %.3g m, %d occupied (clearance %.3f m), built in %.1f ms\n",
              r.grid_cells, a.resolution, r.occupied_cells, c.inflation() + c.vehicle.limits.radius,
              1e3 * r.grid_time_s);
  std::printf("A*       %s: %d cells expanded in %.2f ms\n",
              std::string(toString(r.status)).c_str(), r.expanded, 1e3 * r.search_time_s);
  if (!r.solved()) {
    std::cerr << a.course << ": " << r.message << "\n";
    return kExitMissionFailed;
  }
  if (!r.collision.empty()) {
    std::cerr << a.course << ": the " << coarseGridMessage(r, a.resolution)
              << "; use a finer --resolution\n";
    return kExitMissionFailed;
  }
  const Polyline pts = a.samples > 0 ? resampleByArcLength(r.path, a.samples) : r.path;
  std::printf("path     %.3f m (grid path %.3f m, straight line %.3f m), %zu waypoints\n", r.length,
              r.grid_length, (c.target.position - c.start.position).norm(), pts.size());
  if (!a.out.empty()) {
    const std::string csv = pointsCsv(pts);
    const auto parent = std::filesystem::path(a.out).parent_path();
    try {
      if (!parent.empty()) ensureDirectory(parent.string());
      writeFileAtomic(a.out, csv);
    } catch (const std::runtime_error& e) {
      throw UsageError(e.what());
    }
    std::printf("wrote    %s\n", a.out.c_str());
  }
  return kExitOk;
}
}  // namespace

void addPlanCommand(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("plan", "Plan a collision-free 3D A* path through a course");
  auto a = std::make_shared<PlanArgs>();
  cmd->add_option("course", a->course, "Course file (quadnav-course/1 JSON)")->required();
  cmd->add_option("--out", a->out, "Write the waypoints as CSV (x,y,z), start first");
  cmd->add_option("--resolution", a->resolution, "Grid cell edge [m]")
      ->default_val(0.1)
      ->check(positive());
  cmd->add_option("--samples", a->samples,
                  "Resample the path into N+1 points equidistant by arc length (0: the "
                  "shortcut path's vertices)")
      ->default_val(0)
      ->check(nonNegative());
  cmd->add_option("--deadline", a->deadline, "A* time limit [s] (0: none)")
      ->default_val(5.0)
      ->check(nonNegative());
  cmd->callback([&action, a] { action = [a] { return runPlan(*a); }; });
}

}  // namespace quadnav::app
