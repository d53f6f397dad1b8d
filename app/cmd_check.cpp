// `quadnav check COURSE`: validate a course and print a readable summary.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "commands.hpp"
#include "limits.hpp"
#include "quadnav/course/course_reader.hpp"
#include "quadnav/course/course_warnings.hpp"
#include "quadnav/ocp/ocp_options.hpp"

namespace quadnav::app {

namespace {
constexpr double kRad2Deg = 180.0 / std::numbers::pi;

int runCheck(const std::string& path) {
  const Course c = loadLimitedCourse(path);
  const auto& b = c.box;
  std::printf("course %s: valid (%s)\n", c.name.c_str(), path.c_str());
  if (!c.description.empty()) std::printf("  %s\n", c.description.c_str());
  std::printf(
      "box      centre (%.3f, %.3f, %.3f) m, size %.3f x %.3f x %.3f m, "
      "roll/pitch/yaw %.1f/%.1f/%.1f deg\n",
      b.center()[0], b.center()[1], b.center()[2], b.size()[0], b.size()[1], b.size()[2],
      b.rotationRad()[0] * kRad2Deg, b.rotationRad()[1] * kRad2Deg, b.rotationRad()[2] * kRad2Deg);
  std::printf("         altitude range %.3f .. %.3f m (z %.3f .. %.3f, NED)\n", -b.maxZ(),
              -b.minZ(), b.minZ(), b.maxZ());
  const auto& s = c.start.position;
  const auto& t = c.target.position;
  std::printf("start    (%.3f, %.3f, %.3f)   target (%.3f, %.3f, %.3f) +- %.3f m\n", s[0], s[1],
              s[2], t[0], t[1], t[2], c.target.tolerance);
  std::printf("distance %.3f m straight line\n", (t - s).norm());
  std::printf(
      "timing   reach by %.3f s, hold %.3f s, Ts %.3f s -> %d control steps (%d to the "
      "target time)\n",
      c.timing.target_time, c.timing.hold_time, c.timing.sample_time, c.timing.totalSteps(),
      c.timing.targetSteps());
  std::printf("obstacles %zu\n", c.obstacles.size());
  for (std::size_t i = 0; i < c.obstacles.size(); ++i) {
    const auto& o = c.obstacles[i];
    std::printf(
        "  [%zu] centre (%.3f, %.3f), semi-axes %.3f x %.3f m, yaw %.1f deg, top z %.3f "
        "(altitude %.3f m): %s\n",
        i, o.center[0], o.center[1], o.semi_axes[0], o.semi_axes[1], o.yaw_rad * kRad2Deg, o.top_z,
        -o.top_z, c.canFlyOver(o) ? "can be flown over" : "cannot be flown over");
  }
  if (c.obstacles.empty())
    std::printf("min gap  none needed (no obstacles)\n");
  else if (c.min_gap)
    std::printf("min gap  %.3f m (given) -> inflation rho = %.3f m\n", c.minGap(), c.inflation());
  else if (c.obstacles.size() >= 2)
    std::printf(
        "min gap  %.3f m (computed: smallest clearance between obstacles) -> inflation "
        "rho = %.3f m\n",
        c.minGap(), c.inflation());
  else
    std::printf(
        "min gap  %.3f m (default: no min_gap and a single obstacle) -> inflation rho = "
        "%.3f m\n",
        c.minGap(), c.inflation());
  const auto& v = c.vehicle;
  std::printf(
      "vehicle  mass %.5g kg, hover thrust %.5g N per rotor, thrust %.3g..%.3g N, total "
      "limit %.3g N (soft%s), radius %.3g m\n",
      v.params[kMass], hoverThrust(v.params), v.limits.thrust_min, v.limits.thrust_max,
      v.limits.total_thrust_max,
      v.limits.total_thrust_max >= 4 * v.limits.thrust_max ? ", inactive" : "", v.limits.radius);
  for (const std::string& w : timingWarnings(c, OcpOptions{}.terminal_margin_steps))
    std::printf("warning  %s\n", w.c_str());
  if (c.has_true_vehicle) {
    std::printf("true vehicle differs in:");
    bool any = false;
    for (int i = 0; i < kNphysical; ++i)
      if (c.true_vehicle.params[i] != v.params[i]) {
        std::printf(" %s %.6g (%+.1f%%)", std::string(kParamNames[i]).c_str(),
                    c.true_vehicle.params[i],
                    100.0 * (c.true_vehicle.params[i] / v.params[i] - 1.0));
        any = true;
      }
    std::printf("%s\n", any ? "" : " nothing");
  }
  return kExitOk;
}
}  // namespace

void addCheckCommand(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("check", "Validate a course file and print a summary of it");
  auto path = std::make_shared<std::string>();
  cmd->add_option("course", *path, "Course file (quadnav-course/1 JSON)")->required();
  cmd->callback([&action, path] { action = [path] { return runCheck(*path); }; });
}

}  // namespace quadnav::app
