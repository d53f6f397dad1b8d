// `quadnav generate --seed S [--obstacles K|LO-HI] [--rotate] [--out FILE]`: a random course.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <random>

#include "commands.hpp"
#include "limits.hpp"
#include "quadnav/course/course_reader.hpp"
#include "quadnav/course/generator.hpp"
#include "quadnav/planning/path.hpp"
#include "quadnav/report/files.hpp"
#include "validators.hpp"

namespace quadnav::app {

std::pair<int, int> parseRange(const std::string& text, const std::string& option) {
  try {
    std::size_t used = 0;
    const auto dash = text.find('-');
    const int lo = std::stoi(text.substr(0, dash), &used);
    const int hi = dash == std::string::npos ? lo : std::stoi(text.substr(dash + 1));
    if (lo < 0 || hi < lo) throw std::invalid_argument("range");
    return {lo, hi};
  } catch (const std::exception&) {
    throw UsageError(option + " " + text + ": expected K or LO-HI with 0 <= LO <= HI");
  }
}

int obstacleCount(std::uint64_t seed, std::pair<int, int> range) {
  std::mt19937_64 rng(deriveSeed(seed, 0, 99));
  return std::uniform_int_distribution<int>(range.first, range.second)(rng);
}

namespace {
struct GenerateArgs {
  std::uint64_t seed = 1;
  std::string obstacles = "1-10";
  bool rotate = false;
  double min_gap = 0.3;
  std::string out;
};

int runGenerate(const GenerateArgs& a) {
  GeneratorOptions opt;
  opt.obstacles = obstacleCount(a.seed, parseRange(a.obstacles, "--obstacles"));
  opt.rotate_box = a.rotate;
  opt.min_gap = a.min_gap;
  const Course c = generateCourse(a.seed, opt);
  const std::string text = courseToJson(c).dump(2) + "\n";
  parseCourse(text, "generated course", runLimits().course);  // a generated course is always valid
  const PlanResult plan = planCourse(c, PlannerOptions{});
  if (a.out.empty()) {
    std::cout << text;
  } else {
    const auto parent = std::filesystem::path(a.out).parent_path();
    try {
      if (!parent.empty()) ensureDirectory(parent.string());
      writeFileAtomic(a.out, text);
    } catch (const std::runtime_error& e) {
      throw UsageError(e.what());
    }
    std::printf("wrote    %s: %zu obstacles, A* %s\n", a.out.c_str(), c.obstacles.size(),
                plan.solved() ? "finds a path (feasible)" : "finds no path (infeasible)");
  }
  if (static_cast<int>(c.obstacles.size()) < opt.obstacles)
    std::cerr << "warning: only " << c.obstacles.size() << " of the " << opt.obstacles
              << " obstacles asked for fit in the box with the required gaps\n";
  if (!plan.solved()) std::cerr << "generated course is infeasible: " << plan.message << "\n";
  return plan.solved() ? kExitOk : kExitMissionFailed;
}
}  // namespace

void addGenerateCommand(CLI::App& app, Action& action) {
  auto* cmd =
      app.add_subcommand("generate", "Write a random valid course (exit 1 if A* finds no path)");
  auto a = std::make_shared<GenerateArgs>();
  cmd->add_option("--seed", a->seed, "Seed of the course")->capture_default_str();
  cmd->add_option("--obstacles", a->obstacles,
                  "Number of obstacles: K or LO-HI (drawn from the seed)")
      ->capture_default_str();
  cmd->add_flag("--rotate", a->rotate,
                "Random box orientation (any yaw, roll/pitch within 10 deg)");
  cmd->add_option("--min-gap", a->min_gap, "Smallest gap between obstacles [m]")
      ->check(positive())
      ->capture_default_str();
  cmd->add_option("--out", a->out, "Course file to write (default: standard output)");
  cmd->callback([&action, a] { action = [a] { return runGenerate(*a); }; });
}

}  // namespace quadnav::app
