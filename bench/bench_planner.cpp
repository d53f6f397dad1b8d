// A* and grid construction on every bundled course at 0.1 m and 0.05 m (one core).
// Run: build/bench/bench_planner --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <string>
#include <vector>

#include "quadnav/course/course_reader.hpp"
#include "quadnav/planning/path.hpp"

namespace {

using namespace quadnav;

const char* const kCourses[] = {"default", "rotated", "flyover", "narrow10", "maze"};

Course course(int i) {
  return loadCourse(std::string(QUADNAV_SOURCE_DIR) + "/courses/" + kCourses[i] + ".json");
}

void BM_AStar(benchmark::State& state) {
  const Course c = course(static_cast<int>(state.range(0)));
  GridOptions opt;
  opt.resolution = state.range(1) / 1000.0;
  const OccupancyGrid grid = buildOccupancyGrid(c, opt);
  const int s = *grid.cellOf(c.start.position), g = *grid.cellOf(c.target.position);
  const AStarPlanner planner(grid);
  GridPath p;
  for (auto _ : state) {
    p = planner.solve(s, g);
    benchmark::DoNotOptimize(p.cells.data());
  }
  if (!p.solved()) state.SkipWithError("no path");
  state.SetLabel(std::string(kCourses[state.range(0)]) + " @" +
                 std::to_string(opt.resolution).substr(0, 4) + " m");
  state.counters["cells"] = grid.size();
  state.counters["expanded"] = p.expanded;
}

void BM_Grid(benchmark::State& state) {
  const Course c = course(static_cast<int>(state.range(0)));
  GridOptions opt;
  opt.resolution = state.range(1) / 1000.0;
  for (auto _ : state) benchmark::DoNotOptimize(buildOccupancyGrid(c, opt));
  state.SetLabel(std::string(kCourses[state.range(0)]) + " @" +
                 std::to_string(opt.resolution).substr(0, 4) + " m");
}

void BM_PlanCourse(benchmark::State& state) {
  const Course c = course(static_cast<int>(state.range(0)));
  PlannerOptions opt;
  opt.grid.resolution = state.range(1) / 1000.0;
  for (auto _ : state) benchmark::DoNotOptimize(planCourse(c, opt));
  state.SetLabel(std::string(kCourses[state.range(0)]) + " @" +
                 std::to_string(opt.grid.resolution).substr(0, 4) + " m");
}

void courseArgs(benchmark::internal::Benchmark* b) {
  for (int res : {100, 50})
    for (int i = 0; i < 5; ++i) b->Args({i, res});
  b->Unit(benchmark::kMillisecond);
  b->ComputeStatistics(
      "min", [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); });
  b->ComputeStatistics(
      "max", [](const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); });
}

BENCHMARK(BM_AStar)->Apply(courseArgs);
BENCHMARK(BM_Grid)->Apply(courseArgs);
BENCHMARK(BM_PlanCourse)->Apply(courseArgs);

}  // namespace

BENCHMARK_MAIN();
