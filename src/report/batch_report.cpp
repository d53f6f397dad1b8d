#include "quadnav/report/batch_report.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "quadnav/report/files.hpp"

namespace quadnav {

using nlohmann::json;

std::string failureReason(const std::string& f) {
  for (const char* k : {"collision", "left the box", "target window missed", "the flight ended",
                        "crashed", "timeout", "infeasible", "error"})
    if (f.rfind(k, 0) == 0) return k;
  return f.substr(0, f.find(' ', 12));
}

std::pair<double, double> wilsonInterval(int k, int n) {
  if (n == 0) return {0.0, 1.0};
  const double z = 1.959963984540054, p = static_cast<double>(k) / n;
  const double d = 1 + z * z / n, c = p + z * z / (2 * n);
  const double w = z * std::sqrt(p * (1 - p) / n + z * z / (4.0 * n * n));
  return {std::max(0.0, (c - w) / d), std::min(1.0, (c + w) / d)};
}

std::string settingLabel(const json& batch) {
  std::string s;
  auto add = [&s](const std::string& part) { s += (s.empty() ? "" : ", ") + part; };
  auto number = [](const json& v) { return formatNumber(v.get<double>()); };
  if (batch.contains("perturb") && batch["perturb"].is_number())
    add("perturb " + number(batch["perturb"]));
  const json f = batch.value("faults", json::object());
  if (f.contains("rotor_fault") && f["rotor_fault"].is_string())
    add("rotor " + f["rotor_fault"].get<std::string>());
  for (const auto& [key, name] :
       {std::pair{"wind_mps", "wind"}, {"outliers", "outliers"}, {"dropout", "dropout"}})
    if (f.contains(key) && f[key].is_number() && f[key].get<double>() > 0.0)
      add(std::string(name) + " " + number(f[key]));
  if (batch.contains("estimate") && batch["estimate"].is_string() && batch["estimate"] != "none")
    add("estimate " + batch["estimate"].get<std::string>());
  return s.empty() ? "nominal" : s;
}

json batchReportData(const std::vector<json>& lines) {
  int feasible = 0, ok = 0, crashed = 0, infeasible = 0;
  std::map<std::string, std::vector<int>> reasons;
  std::map<int, std::pair<int, int>> by_obstacles;        // count → (success, feasible)
  std::map<std::string, std::pair<int, int>> by_setting;  // label → (success, feasible)
  std::vector<std::string> setting_order;                 // labels as first met
  json runs = json::array();
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const json& l = lines[i];
    const bool is_feasible = l.value("feasible", false), success = l.value("success", false);
    const int obstacles = l.value("obstacles", -1);
    if (l.value("crashed", false)) ++crashed;
    if (!is_feasible) ++infeasible;
    if (is_feasible) {
      ++feasible;
      if (success) ++ok;
      if (obstacles >= 0) {
        auto& b = by_obstacles[obstacles];
        b.first += success ? 1 : 0;
        ++b.second;
      }
      const std::string label =
          l.contains("batch") && l["batch"].is_object() ? settingLabel(l["batch"]) : "nominal";
      if (!by_setting.count(label)) setting_order.push_back(label);
      auto& b = by_setting[label];
      b.first += success ? 1 : 0;
      ++b.second;
    }
    json failures = l.value("failures", json::array());
    std::set<std::string> seen;  // a run counts once per reason
    for (const auto& f : failures)
      if (f.is_string()) {
        const std::string r =
            is_feasible ? failureReason(f.get<std::string>()) : "infeasible (not counted)";
        if (seen.insert(r).second) reasons[r].push_back(static_cast<int>(i));
      }
    const json compute = l.value("compute", json::object());
    runs.push_back({{"run", l.value("run", static_cast<int>(i))},
                    {"feasible", is_feasible},
                    {"success", success},
                    {"obstacles", obstacles},
                    {"perturbation_size", l.value("perturbation_size", json(nullptr))},
                    {"failures", failures},
                    {"replay", l.value("replay", "")},
                    {"total_s", compute.value("total_s", json(nullptr))},
                    {"step_times_s", l.value("step_times_s", json::array())}});
  }
  // The batches the lines come from (one for a batch or its merged shards).
  json settings = json::array();
  for (const auto& l : lines)
    if (l.contains("batch") && l["batch"].is_object() &&
        std::find(settings.begin(), settings.end(), l["batch"]) == settings.end())
      settings.push_back(l["batch"]);
  const auto [lo, hi] = wilsonInterval(ok, feasible);
  json reason_json = json::object();
  for (const auto& [r, idx] : reasons) reason_json[r] = idx;
  json by = json::array();
  for (const auto& [n, b] : by_obstacles) {
    const auto [blo, bhi] = wilsonInterval(b.first, b.second);
    by.push_back({{"obstacles", n},
                  {"success", b.first},
                  {"feasible", b.second},
                  {"rate", static_cast<double>(b.first) / b.second},
                  {"interval", {blo, bhi}}});
  }
  json setting_rates = json::array();
  for (const std::string& label : setting_order) {
    const auto [k, n] = by_setting[label];
    const auto [slo, shi] = wilsonInterval(k, n);
    setting_rates.push_back({{"setting", label},
                             {"success", k},
                             {"feasible", n},
                             {"rate", static_cast<double>(k) / n},
                             {"interval", {slo, shi}}});
  }
  return {{"kind", "batch"},
          {"totals",
           {{"runs", lines.size()},
            {"feasible", feasible},
            {"infeasible", infeasible},
            {"crashed", crashed},
            {"success", ok},
            {"rate", feasible ? static_cast<double>(ok) / feasible : 0.0},
            {"interval", {lo, hi}}}},
          {"settings", settings},
          {"reasons", reason_json},
          {"runs", runs},
          {"by_obstacles", by},
          {"by_setting", setting_rates}};
}

}  // namespace quadnav
