// `quadnav verify --runs N [...] --out results.jsonl`: seeded Monte Carlo on random courses, each
// run in its own process (a crash never stops the batch), J at a time; `--merge` combines shards.
#include <poll.h>
#include <sys/wait.h>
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
#include "quadnav/course/course_reader.hpp"
#include "quadnav/course/generator.hpp"
#include "quadnav/report/batch_report.hpp"
#include "quadnav/report/files.hpp"
#include "quadnav/report/html_page.hpp"
#include "quadnav/report/log.hpp"
#include "quadnav/sim/closed_loop.hpp"
#include "validators.hpp"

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
         << (a.control.guess != "astar" ? " --guess " + a.control.guess : "")
         << (a.control.solver != "riccati" ? " --solver " + a.control.solver : "")
         << (a.control.hessian != "exact" ? " --hessian " + a.control.hessian : "")
         << (a.control.delay != "none" ? " --delay " + a.control.delay : "");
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
              {"solver", a.control.solver},
              {"delay", a.control.delay}}}};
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
  for (int i = 0; i < kNtheta; ++i) sq += std::pow(truth[i] / c.vehicle.params[i] - 1.0, 2);
  line["perturbation_size"] = std::sqrt(sq / kNtheta);
  const FlightResult r = flyClosedLoop(c, truth, guess, opt, *solver);
  std::vector<double> st, fb;
  for (const auto& s : r.steps) {
    st.push_back(s.step_time_s);
    fb.push_back(s.feedback_s);
  }
  line["step_times_s"] = st;
  line["feasible"] = true;
  line["success"] = r.verdict.success;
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
                     {"deadline_misses", r.deadline_misses}};
  return line;
}

void printSummary(const std::vector<json>& lines) {
  int feasible = 0, ok = 0, crashed = 0;
  std::map<std::string, int> reasons;
  std::vector<double> totals, p99s;
  int fallbacks = 0, misses = 0, steps = 0;
  for (const auto& l : lines) {
    if (l.value("crashed", false)) ++crashed;
    if (!l.value("feasible", false)) {
      if (!l.value("crashed", false)) ++reasons["infeasible (not counted)"];
      continue;
    }
    ++feasible;
    if (l.value("success", false)) ++ok;
    for (const auto& f : l.value("failures", json::array()))
      ++reasons[failureReason(f.get<std::string>())];
    if (l.contains("compute")) {
      const json& c = l["compute"];
      if (c.contains("total_s")) totals.push_back(c["total_s"].get<double>());
      if (c.contains("step_p99_s")) p99s.push_back(c["step_p99_s"].get<double>());
      fallbacks += c.value("fallbacks", 0);
      misses += c.value("deadline_misses", 0);
      steps += c.value("steps", 0);
    }
  }
  const auto [lo, hi] = wilsonInterval(ok, feasible);
  std::printf("verify   %zu runs, %d feasible, %d crashed\n", lines.size(), feasible, crashed);
  std::printf("success  %d / %d feasible = %.1f %% (95 %% Wilson interval %.1f – %.1f %%)\n", ok,
              feasible, feasible ? 100.0 * ok / feasible : 0.0, 100 * lo, 100 * hi);
  for (const auto& [r, n] : reasons) std::printf("failures %-28s %d\n", r.c_str(), n);
  if (!totals.empty())
    std::printf(
        "compute  per course min %.2f, median %.2f, p90 %.2f, max %.2f s; per-step p99 "
        "median %.0f ms, max %.0f ms; fallbacks %d; deadline misses %d of %d steps\n",
        percentile(totals, 0), percentile(totals, 0.5), percentile(totals, 0.9),
        percentile(totals, 1), 1e3 * percentile(p99s, 0.5), 1e3 * percentile(p99s, 1), fallbacks,
        misses, steps);
}

// What a result line must look like to be summarised: the keys verify writes, each of its type
// where present (hand-edited or foreign files are bad input, not an internal error).
std::string resultLineProblem(const json& l) {
  if (!l.is_object()) return "not a JSON object";
  if (!l.contains("run") || !l["run"].is_number_integer()) return "\"run\" must be an integer";
  for (const char* k : {"feasible", "success", "crashed"})
    if (l.contains(k) && !l[k].is_boolean()) return std::string("\"") + k + "\" must be true/false";
  for (const char* k : {"obstacles"})
    if (l.contains(k) && !l[k].is_number_integer())
      return std::string("\"") + k + "\" must be an integer";
  if (l.contains("perturbation_size") && !l["perturbation_size"].is_number() &&
      !l["perturbation_size"].is_null())
    return "\"perturbation_size\" must be a number";
  if (l.contains("replay") && !l["replay"].is_string()) return "\"replay\" must be a string";
  if (l.contains("batch") && !l["batch"].is_object()) return "\"batch\" must be an object";
  if (l.contains("failures")) {
    if (!l["failures"].is_array()) return "\"failures\" must be an array";
    for (const auto& f : l["failures"])
      if (!f.is_string()) return "\"failures\" must hold strings";
  }
  if (l.contains("step_times_s")) {
    if (!l["step_times_s"].is_array()) return "\"step_times_s\" must be an array";
    for (const auto& v : l["step_times_s"])
      if (!v.is_number()) return "\"step_times_s\" must hold numbers";
  }
  if (l.contains("compute")) {
    const json& c = l["compute"];
    if (!c.is_object()) return "\"compute\" must be an object";
    for (const auto& [k, v] : c.items())
      if (!v.is_number()) return "\"compute." + k + "\" must be a number";
  }
  return "";
}

std::vector<json> readLines(const std::vector<std::string>& files) {
  std::map<int, json> byRun;
  for (const auto& f : files) {
    std::ifstream in(f);
    if (!in) throw UsageError(f + ": cannot open");
    std::string text;
    int n = 0;
    while (std::getline(in, text)) {
      ++n;
      if (text.empty()) continue;
      try {
        json l = json::parse(text);
        if (const std::string why = resultLineProblem(l); !why.empty())
          throw UsageError(f + ":" + std::to_string(n) + ": not a result line (" + why + ")");
        const int run = l["run"].get<int>();
        if (!byRun.emplace(run, std::move(l)).second)
          std::fprintf(stderr, "warning: %s:%d: run %d appears again; the first line is kept\n",
                       f.c_str(), n, run);
      } catch (const json::exception& e) {
        throw UsageError(f + ":" + std::to_string(n) + ": not a result line (" + e.what() + ")");
      }
    }
  }
  std::vector<json> out;
  for (auto& [i, l] : byRun) out.push_back(std::move(l));
  return out;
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

int runVerify(const VerifyArgs& a) {
  applyLogLevel(a.control);
  // Found before any run, so a batch never ends without the report it was asked for.
  std::optional<ReportAssets> assets;
  if (!a.report.empty()) assets = loadReportAssets();
  if (!a.merge.empty()) {
    const std::vector<json> lines = readLines(a.merge);
    if (!a.out.empty()) {
      std::string s;
      for (const auto& l : lines) s += l.dump() + "\n";
      writeFileAtomic(a.out, s);
    }
    printSummary(lines);
    writeBatchReport(a.report, lines, assets);
    return kExitOk;
  }
  const auto range = parseRange(a.obstacles, "--obstacles");
  (void)parseNoise(a.noise);
  {  // the solver and controller options, validated before any run starts
    ClosedLoopOptions checked;
    applyControlOptions(a.control, checked);
    (void)makeSolver(a.control);
  }
  int shard = 0, shards = 1;
  if (!a.shard.empty()) {
    const auto slash = a.shard.find('/');
    try {
      shard = std::stoi(a.shard.substr(0, slash));
      shards = std::stoi(a.shard.substr(slash + 1));
    } catch (const std::exception&) {
      shards = 0;
    }
    if (slash == std::string::npos || shards < 1 || shard < 0 || shard >= shards)
      throw UsageError("--shard " + a.shard + ": expected I/K with 0 <= I < K");
  }
  if (a.out.empty()) throw UsageError("--out is required (results.jsonl)");
  std::vector<int> todo;
  for (int i = 0; i < a.runs; ++i)
    if (i % shards == shard) todo.push_back(i);
  const int jobs = a.jobs > 0 ? a.jobs : std::max(1u, std::thread::hardware_concurrency());
  const bool tty = isatty(STDERR_FILENO);
  struct Child {
    pid_t pid;
    int fd;
    int run;
    std::string data;
  };
  std::vector<Child> live;
  std::vector<json> lines;
  std::size_t next = 0;
  int done = 0, ok = 0;
  const auto t0 = std::chrono::steady_clock::now();
  std::fflush(stdout);
  while (next < todo.size() || !live.empty()) {
    while (next < todo.size() && static_cast<int>(live.size()) < jobs) {
      int p[2];
      if (pipe(p) != 0) throw std::runtime_error("pipe failed");
      const int run = todo[next++];
      const pid_t pid = fork();
      if (pid == 0) {
        close(p[0]);
        armTimeLimit(runLimits().run_time_limit_s, "verify run " + std::to_string(run),
                     kExitRunTimeLimit);
        std::string s;
        try {
          log::setLevel(log::Level::kError);
          s = runOne(a, run, range).dump();
        } catch (const std::exception& e) {
          s = json{{"run", run},
                   {"feasible", true},
                   {"success", false},
                   {"failures", {std::string("error: ") + e.what()}}}
                  .dump();
        }
        for (std::size_t off = 0; off < s.size();) {
          const ssize_t w = write(p[1], s.data() + off, s.size() - off);
          if (w <= 0) break;
          off += static_cast<std::size_t>(w);
        }
        close(p[1]);
        _exit(0);
      }
      close(p[1]);
      live.push_back({pid, p[0], run, {}});
    }
    // Read what the children write (so none blocks on a full pipe), then reap the finished.
    std::vector<pollfd> fds;
    for (const auto& c : live) fds.push_back({c.fd, POLLIN, 0});
    poll(fds.data(), fds.size(), 200);
    for (std::size_t k = 0; k < live.size();) {
      Child& c = live[k];
      char buf[65536];
      bool eof = false;
      if (fds[k].revents & (POLLIN | POLLHUP)) {
        const ssize_t n = read(c.fd, buf, sizeof buf);
        if (n > 0)
          c.data.append(buf, static_cast<std::size_t>(n));
        else
          eof = true;
      }
      if (!eof) {
        ++k;
        continue;
      }
      close(c.fd);
      int status = 0;
      waitpid(c.pid, &status, 0);
      json l;
      try {
        l = json::parse(c.data);
      } catch (const json::exception&) {
        const int sig = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
        if (WIFEXITED(status) && WEXITSTATUS(status) == kExitRunTimeLimit)
          l = json{{"run", c.run},
                   {"feasible", true},
                   {"success", false},
                   {"failures",
                    {"timeout: the run exceeded its limit of " +
                     formatNumber(runLimits().run_time_limit_s) + " s (--run-time-limit)"}},
                   {"obstacles", obstacleCount(deriveSeed(a.seed, c.run, 0), range)},
                   {"replay", replayCommand(a, c.run, range)}};
        else
          l = json{{"run", c.run},
                   {"feasible", true},
                   {"success", false},
                   {"crashed", true},
                   {"failures", {"crashed (signal " + std::to_string(sig) + ")"}}};
      }
      ++done;
      if (l.value("success", false)) ++ok;
      lines.push_back(std::move(l));
      const double el =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double eta = el / done * (todo.size() - done);
      if (tty) {
        const int w = 30, fill = static_cast<int>(w * done / todo.size());
        std::fprintf(stderr, "\r[%s%s] %d/%zu, %d ok, ETA %.0f s   ",
                     std::string(fill, '#').c_str(), std::string(w - fill, ' ').c_str(), done,
                     todo.size(), ok, eta);
      } else {
        std::fprintf(stderr, "run %d done (%d/%zu, %d ok, ETA %.0f s)\n", c.run, done, todo.size(),
                     ok, eta);
      }
      live.erase(live.begin() + static_cast<std::ptrdiff_t>(k));
      fds.erase(fds.begin() + static_cast<std::ptrdiff_t>(k));
    }
  }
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
  bool all = true;
  for (const auto& l : lines)
    all = all && (!l.value("feasible", false) || l.value("success", false));
  return all ? kExitOk : kExitMissionFailed;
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
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--noise", a->noise, "none, default or a scale factor")->capture_default_str();
  cmd->add_option("--seed", a->seed, "Batch seed; run i uses seeds derived from (seed, i)")
      ->capture_default_str();
  cmd->add_option("--jobs", a->jobs, "Parallel runs (default: all cores)");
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
