#include "verify_results.hpp"

#include <cstdio>
#include <fstream>
#include <map>

#include "commands.hpp"
#include "quadnav/report/batch_report.hpp"
#include "quadnav/sim/flight_files.hpp"

namespace quadnav::app {

using nlohmann::json;

void printSummary(const std::vector<json>& lines) {
  int feasible = 0, ok = 0, crashed = 0, safe_failures = 0;
  int unsafe = 0, unsafe_fallback = 0;  // box exits or collisions; of them under the fallback
  std::map<std::string, int> reasons;
  std::vector<double> totals, p99s;
  int fallbacks = 0, restarts = 0, misses = 0, steps = 0;
  for (const auto& l : lines) {
    if (l.value("crashed", false)) ++crashed;
    if (!l.value("feasible", false)) {
      if (!l.value("crashed", false)) ++reasons["infeasible (not counted)"];
      continue;
    }
    ++feasible;
    if (l.value("success", false))
      ++ok;
    else if (l.value("safe", false))
      ++safe_failures;
    if (l.contains("safe") && !l.value("safe", true)) {
      ++unsafe;
      const json& src = l.value("violation_input", json(nullptr));
      if (src.is_string() && src != "plan") ++unsafe_fallback;
    }
    for (const auto& f : l.value("failures", json::array()))
      ++reasons[failureReason(f.get<std::string>())];
    if (l.contains("compute")) {
      const json& c = l["compute"];
      if (c.contains("total_s")) totals.push_back(c["total_s"].get<double>());
      if (c.contains("step_p99_s")) p99s.push_back(c["step_p99_s"].get<double>());
      fallbacks += c.value("fallbacks", 0);
      restarts += c.value("cold_restarts", 0);
      misses += c.value("deadline_misses", 0);
      steps += c.value("steps", 0);
    }
  }
  const auto [lo, hi] = wilsonInterval(ok, feasible);
  std::printf("verify   %zu runs, %d feasible, %d crashed\n", lines.size(), feasible, crashed);
  if (feasible > 0)
    std::printf("success  %d / %d feasible = %.1f %% (95 %% Wilson interval %.1f – %.1f %%)\n", ok,
                feasible, 100.0 * ok / feasible, 100 * lo, 100 * hi);
  else
    std::printf("success  no feasible run: no success rate\n");
  for (const auto& [r, n] : reasons) std::printf("failures %-28s %d\n", r.c_str(), n);
  if (ok < feasible)
    std::printf(
        "safe     %d of the %d failed flights stayed inside the box and outside every "
        "obstacle, and did not tumble\n",
        safe_failures, feasible - ok);
  if (unsafe > 0)
    std::printf(
        "unsafe   %d flights left the box, hit an obstacle or tumbled, %d of them while the "
        "fallback flew\n",
        unsafe, unsafe_fallback);
  if (!totals.empty())
    std::printf(
        "compute  per course min %.2f, median %.2f, p90 %.2f, max %.2f s; per-step p99 "
        "median %.0f ms, max %.0f ms; fallbacks %d; cold restarts %d; deadline misses %d of %d "
        "steps\n",
        percentile(totals, 0), percentile(totals, 0.5), percentile(totals, 0.9),
        percentile(totals, 1), 1e3 * percentile(p99s, 0.5), 1e3 * percentile(p99s, 1), fallbacks,
        restarts, misses, steps);
}

// Hand-edited or foreign files are bad input, not an internal error.
std::string resultLineProblem(const json& l) {
  if (!l.is_object()) return "not a JSON object";
  if (!l.contains("run") || !l["run"].is_number_integer()) return "\"run\" must be an integer";
  for (const char* k : {"feasible", "success", "crashed", "safe"})
    if (l.contains(k) && !l[k].is_boolean()) return std::string("\"") + k + "\" must be true/false";
  for (const char* k : {"obstacles"})
    if (l.contains(k) && !l[k].is_number_integer())
      return std::string("\"") + k + "\" must be an integer";
  if (l.contains("perturbation_size") && !l["perturbation_size"].is_number() &&
      !l["perturbation_size"].is_null())
    return "\"perturbation_size\" must be a number";
  if (l.contains("replay") && !l["replay"].is_string()) return "\"replay\" must be a string";
  if (l.contains("violation_input") && !l["violation_input"].is_string() &&
      !l["violation_input"].is_null())
    return "\"violation_input\" must be a string or null";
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
  // Keyed by the batch's settings and the run: shards of one batch share their settings, while
  // batches of different faults or strengths merged into one report keep all their runs.
  std::map<std::pair<std::string, int>, json> byRun;
  std::vector<std::string> empty;  // files without a result line
  for (const auto& f : files) {
    std::ifstream in(f);
    if (!in) throw UsageError(f + ": cannot open");
    std::string text;
    int n = 0, results = 0;
    while (std::getline(in, text)) {
      ++n;
      if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
      ++results;
      try {
        json l = json::parse(text);
        if (const std::string why = resultLineProblem(l); !why.empty())
          throw UsageError(f + ":" + std::to_string(n) + ": not a result line (" + why + ")");
        const int run = l["run"].get<int>();
        const std::string batch = l.contains("batch") ? l["batch"].dump() : "";
        if (!byRun.emplace(std::pair{batch, run}, std::move(l)).second)
          std::fprintf(stderr, "warning: %s:%d: run %d appears again; the first line is kept\n",
                       f.c_str(), n, run);
      } catch (const json::exception& e) {
        throw UsageError(f + ":" + std::to_string(n) + ": not a result line (" + e.what() + ")");
      }
    }
    if (results == 0) empty.push_back(f);
  }
  if (byRun.empty()) {
    std::string names;
    for (const auto& f : files) names += (names.empty() ? "" : ", ") + f;
    throw UsageError("--merge: no result lines in " + names);
  }
  for (const auto& f : empty) std::fprintf(stderr, "warning: %s: no result lines\n", f.c_str());
  std::vector<json> out;
  for (auto& [i, l] : byRun) out.push_back(std::move(l));
  return out;
}

int batchExitCode(const std::vector<json>& lines) {
  for (const auto& l : lines)
    if (l.value("feasible", false) && !l.value("success", false)) return kExitMissionFailed;
  return kExitOk;
}

}  // namespace quadnav::app
