#pragma once
// Statistics and the report page of a `quadnav verify` batch (one JSON object per run).
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace quadnav {

/// The reason class of a failure message ("collision", "left the box", "target window missed",
/// "the flight ended", "crashed", "timeout", "infeasible", "error", else the message's first
/// words).
std::string failureReason(const std::string& failure);

/// Wilson score interval (95 %) of a success probability from k successes in n trials;
/// [0, 1] when n = 0.
std::pair<double, double> wilsonInterval(int k, int n);

/// A batch's settings in a few words for the report: perturbation, faults with their strength,
/// the conditions estimated ("perturb 0.1, rotor 2:0.8@3.0, estimate rotors"); "nominal" if empty.
std::string settingLabel(const nlohmann::json& batch);

/// Everything the batch page draws (kind "batch"): totals with the interval, failure reasons
/// with the indices of their runs, per-run figures (obstacles, perturbation size, compute,
/// step times, replay command), the success rate per obstacle count and per batch setting
/// (merged batches of different faults and strengths: success against each fault's strength).
nlohmann::json batchReportData(const std::vector<nlohmann::json>& lines);

}  // namespace quadnav
