// `quadnav verify --runs N [...] --out results.jsonl`: seeded Monte Carlo on random courses, each
// run in its own process (a crash never stops the batch), J at a time; `--merge` combines shards.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "control_options.hpp"
#include "limits.hpp"
#include "process_pool.hpp"
#include "quadnav/common/log.hpp"
#include "quadnav/course/course_reader.hpp"
#include "quadnav/course/generator.hpp"
#include "quadnav/report/batch_report.hpp"
#include "quadnav/report/files.hpp"
#include "quadnav/report/html_page.hpp"
#include "quadnav/sim/closed_loop.hpp"
#include "validators.hpp"
#include "verify_results.hpp"

namespace quadnav::app {

std::pair<int, int> parseRange(const std::string& text, const std::string& option);
int obstacleCount(std::uint64_t seed, std::pair<int, int> range);

namespace {

using nlohmann::json;

struct VerifyArgs {
  int runs = 10;
  std::string obstacles = "1-10";
  double perturb = 0.2;
  std::string noise = "default";
  std::uint64_t seed = 1;
  int jobs = 0;
  std::string shard;
  bool rotate = false;
  std::vector<std::string> merge;
  std::string out;
  std::string report;
  ControlArgs control;
};

// The commands that replay run `index` alone (course and flight from the same seeds).
std::string replayCommand(const VerifyArgs& a, int index, std::pair<int, int> range) {
  const std::uint64_t course_seed = deriveSeed(a.seed, index, 0);
  std::ostringstream replay;
  replay << "quadnav generate --seed " << course_seed << " --obstacles "
         << obstacleCount(course_seed, range) << (a.rotate ? " --rotate" : "") << " --out run-"
         << index << ".json && quadnav fly run-" << index << ".json --perturb " << a.perturb
         << " --seed " << deriveSeed(a.seed, index, 1) << " --noise " << a.noise
         << controlFlags(a.control);
  return replay.str();
}

// One run, in the child process: generate, plan, fly, judge; the JSON line.
json runOne(const VerifyArgs& a, int index, std::pair<int, int> range) {
  const std::uint64_t course_seed = deriveSeed(a.seed, index, 0);
  const std::uint64_t flight_seed = deriveSeed(a.seed, index, 1);
  GeneratorOptions gopt;
  gopt.obstacles = obstacleCount(course_seed, {range.first, range.second});
  gopt.rotate_box = a.rotate;
  const Course c = generateCourse(course_seed, gopt);
  json line{{"run", index},
            {"course_seed", course_seed},
            {"flight_seed", flight_seed},
            {"obstacles", c.obstacles.size()},
            {"perturb", a.perturb},
            {"solver", a.control.solver},
            {"delay", a.control.delay},
            {"noise", a.noise},
            {"input_noise", a.control.input_noise},
            {"course",
             {{"box_size", {c.box.size()[0], c.box.size()[1], c.box.size()[2]}},
              {"rotated", a.rotate},
              {"distance_m", (c.target.position - c.start.position).norm()},
              {"target_time_s", c.timing.target_time},
              {"flyable_obstacles",
               std::count_if(c.obstacles.begin(), c.obstacles.end(),
                             [&](const EllipticCylinder& o) { return c.canFlyOver(o); })}}},
            {"replay", replayCommand(a, index, range)},
            {"batch",
             {{"seed", a.seed},
              {"runs", a.runs},
              {"obstacles", a.obstacles},
              {"perturb", a.perturb},
              {"noise", a.noise},
              {"input_noise", a.control.input_noise},
              {"ekf_input_noise",
               a.control.ekf_input_noise >= 0.0 ? json(a.control.ekf_input_noise) : json(nullptr)},
              {"solver", a.control.solver},
              {"delay", a.control.delay},
              {"presolve", a.control.presolve},
              {"faults", faultsJson(a.control)},
              {"estimate", estimateText(a.control)}}}};
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult plan;
  Trajectory guess;
  std::string why;
  if (!firstGuess(c, a.control, plan, guess, why)) {
    line["feasible"] = false;
    line["success"] = false;
    line["failures"] = json::array({"infeasible: " + why});
    return line;
  }
  const double plan_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ClosedLoopOptions opt;
  applyControlOptions(a.control, opt);
  opt.noise = parseNoise(a.noise);
  opt.seed = flight_seed;
  const std::unique_ptr<OcpSolver> solver = makeSolver(a.control);
  const Params truth = flightParams(c, a.perturb, false, flight_seed);
  double sq = 0.0;  // RMS relative deviation of the 9 parameters from nominal
  for (int i = 0; i < kNphysical; ++i) sq += std::pow(truth[i] / c.vehicle.params[i] - 1.0, 2);
  line["perturbation_size"] = std::sqrt(sq / kNphysical);
  const FlightResult r = flyClosedLoop(c, truth, guess, opt, *solver);
  std::vector<double> st, fb;
  for (const auto& s : r.steps) {
    st.push_back(s.step_time_s);
    fb.push_back(s.feedback_s);
  }
  line["step_times_s"] = st;
  line["feasible"] = true;
  line["success"] = r.verdict.success;
  line["safe"] = r.verdict.safe();
  line["tumbled_at_s"] = r.verdict.tumbled_at_s ? json(*r.verdict.tumbled_at_s) : json(nullptr);
  line["violation_input"] = r.violation_input.empty() ? json(nullptr) : json(r.violation_input);
  line["failures"] = r.verdict.failures;
  line["reached_at_s"] = r.verdict.reached_at_s ? json(*r.verdict.reached_at_s) : json(nullptr);
  line["min_clearance_m"] = r.verdict.clearance.min_clearance;
  line["effort"] = r.verdict.effort;
  line["compute"] = {{"total_s", plan_s + r.compute_total_s},
                     {"planner_s", plan_s},
                     {"steps", r.steps.size()},
                     {"step_median_s", percentile(st, 0.5)},
                     {"step_p99_s", percentile(st, 0.99)},
                     {"step_max_s", percentile(st, 1.0)},
                     {"feedback_p99_s", percentile(fb, 0.99)},
                     {"fallbacks", r.fallbacks},
                     {"cold_restarts", r.cold_restarts},
                     {"deadline_misses", r.deadline_misses},
                     {"presolve_s", r.presolve_s},
                     {"riccati_threads", riccatiThreadsJson(a.control)}};
  return line;
}

void writeBatchReport(const std::string& file, const std::vector<json>& lines,
                      const std::optional<ReportAssets>& assets) {
  if (!assets) return;
  try {
    writeFileAtomic(file, htmlPage("quadnav verify: " + std::to_string(lines.size()) + " runs",
                                   batchReportData(lines), *assets));
  } catch (const std::runtime_error& e) {
    throw UsageError(e.what());
  }
  std::printf("report   %s\n", file.c_str());
}

// --merge: the result files read back (malformed lines rejected), written as one, summarised;
// the exit code is the batch's, as if it had been run at once.
int runMerge(const VerifyArgs& a, const std::optional<ReportAssets>& assets) {
  const std::vector<json> lines = readLines(a.merge);
  if (!a.out.empty()) {
    std::string s;
    for (const auto& l : lines) s += l.dump() + "\n";
    writeFileAtomic(a.out, s);
  }
  printSummary(lines);
  writeBatchReport(a.report, lines, assets);
  return batchExitCode(lines);
}

// --shard I/K as (I, K); (0, 1) when empty.
std::pair<int, int> parseShard(const std::string& text) {
  if (text.empty()) return {0, 1};
  const auto slash = text.find('/');
  int shard = 0, shards = 0;
  try {
    shard = std::stoi(text.substr(0, slash));
    shards = std::stoi(text.substr(slash + 1));
  } catch (const std::exception&) {
    shards = 0;
  }
  if (slash == std::string::npos || shards < 1 || shard < 0 || shard >= shards)
    throw UsageError("--shard " + text + ": expected I/K with 0 <= I < K");
  return {shard, shards};
}

// The result line of a finished child: what it wrote, or a timeout or crash line when it
// wrote nothing parseable.
json resultOfChild(const VerifyArgs& a, const ChildOutcome& c, std::pair<int, int> range) {
  try {
    return json::parse(c.output);
  } catch (const json::exception&) {
  }
  if (c.exited && c.exit_code == kExitRunTimeLimit)
    return json{{"run", c.task},
                {"feasible", true},
                {"success", false},
                {"failures",
                 {"timeout: the run exceeded its limit of " +
                  formatNumber(runLimits().run_time_limit_s) + " s (--run-time-limit)"}},
                {"obstacles", obstacleCount(deriveSeed(a.seed, c.task, 0), range)},
                {"replay", replayCommand(a, c.task, range)}};
  return json{{"run", c.task},
              {"feasible", true},
              {"success", false},
              {"crashed", true},
              {"failures", {"crashed (signal " + std::to_string(c.signal) + ")"}}};
}

int runVerify(const VerifyArgs& a) {
  applyLogLevel(a.control);
  // Found before any run, so a batch never ends without the report it was asked for.
  std::optional<ReportAssets> assets;
  if (!a.report.empty()) assets = loadReportAssets();
  if (!a.merge.empty()) return runMerge(a, assets);
  const auto range = parseRange(a.obstacles, "--obstacles");
  (void)parseNoise(a.noise);
  {  // the solver and controller options, validated before any run starts
    ClosedLoopOptions checked;
    applyControlOptions(a.control, checked);
    (void)makeSolver(a.control);
  }
  const auto [shard, shards] = parseShard(a.shard);
  if (a.out.empty()) throw UsageError("--out is required (results.jsonl)");
  std::vector<int> todo;
  for (int i = 0; i < a.runs; ++i)
    if (i % shards == shard) todo.push_back(i);
  const int jobs = a.jobs > 0 ? a.jobs : std::max(1u, std::thread::hardware_concurrency());
  // The runs' controllers take one thread each by default (riccatiThreads).
  VerifyArgs run_args = a;
  run_args.control.batch_run = true;
  const bool tty = isatty(STDERR_FILENO);
  std::vector<json> lines;
  int done = 0, ok = 0;
  const auto t0 = std::chrono::steady_clock::now();
  // One process per run: a crash or a run's time limit ends that run only.
  auto work = [&](int run) {
    armTimeLimit(runLimits().run_time_limit_s, "verify run " + std::to_string(run),
                 kExitRunTimeLimit);
    try {
      log::setLevel(log::Level::kError);
      return runOne(run_args, run, range).dump();
    } catch (const std::exception& e) {
      return json{{"run", run},
                  {"feasible", true},
                  {"success", false},
                  {"failures", {std::string("error: ") + e.what()}}}
          .dump();
    }
  };
  auto finished = [&](const ChildOutcome& c) {
    lines.push_back(resultOfChild(a, c, range));
    ++done;
    if (lines.back().value("success", false)) ++ok;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double eta = el / done * (todo.size() - done);
    if (tty) {
      const int w = 30, fill = static_cast<int>(w * done / todo.size());
      std::fprintf(stderr, "\r[%s%s] %d/%zu, %d ok, ETA %.0f s   ", std::string(fill, '#').c_str(),
                   std::string(w - fill, ' ').c_str(), done, todo.size(), ok, eta);
    } else {
      std::fprintf(stderr, "run %d done (%d/%zu, %d ok, ETA %.0f s)\n", c.task, done, todo.size(),
                   ok, eta);
    }
  };
  runInChildren(todo, jobs, work, finished);
  if (tty) std::fprintf(stderr, "\n");
  std::sort(lines.begin(), lines.end(),
            [](const json& x, const json& y) { return x["run"].get<int>() < y["run"].get<int>(); });
  std::string s;
  for (const auto& l : lines) s += l.dump() + "\n";
  try {
    writeFileAtomic(a.out, s);
  } catch (const std::runtime_error& e) {
    throw UsageError(e.what());
  }
  printSummary(lines);
  std::printf("wrote    %s\n", a.out.c_str());
  writeBatchReport(a.report, lines, assets);
  return batchExitCode(lines);
}

}  // namespace

void addVerifyCommand(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("verify",
                                 "Batch verification: fly N random courses, report success rates");
  auto a = std::make_shared<VerifyArgs>();
  cmd->add_option("--runs", a->runs, "Number of runs")->check(positive())->capture_default_str();
  cmd->add_option("--obstacles", a->obstacles, "Obstacles per course: K or LO-HI")
      ->capture_default_str();
  cmd->add_option("--perturb", a->perturb, "Parameter perturbation P")
      ->check(between(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--noise", a->noise, "none, default or a scale factor")->capture_default_str();
  cmd->add_option("--seed", a->seed, "Batch seed; run i uses seeds derived from (seed, i)")
      ->capture_default_str();
  cmd->add_option("--jobs", a->jobs, "Parallel runs (default or 0: all cores)")
      ->check(nonNegative());
  cmd->add_option("--shard", a->shard, "Run only the I-th of K disjoint slices (I/K, 0 <= I < K)");
  cmd->add_flag("--rotate", a->rotate, "Random box orientations");
  cmd->add_option("--merge", a->merge, "Combine result files (shards) into one summary")
      ->expected(1, -1);
  cmd->add_option("--out", a->out, "results.jsonl to write");
  cmd->add_option("--report", a->report,
                  "Also write the batch report (HTML page, works offline) to this file");
  addControlOptions(cmd, a->control, true);
  cmd->callback([&action, a] { action = [a] { return runVerify(*a); }; });
}

}  // namespace quadnav::app
