#pragma once
// The result lines of `quadnav verify` (one JSON object per run, docs/spec/outputs.md): read
// back and checked (for --merge), and summarised.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace quadnav::app {

/// Prints the batch summary: runs, success with its Wilson interval, failures by reason, compute.
void printSummary(const std::vector<nlohmann::json>& lines);
/// What is wrong with a result line ("" when nothing): the keys verify writes, each of its type.
std::string resultLineProblem(const nlohmann::json& line);
/// The lines of the files, one per run of each batch (the first kept when a run of a batch
/// appears twice, with a warning), batch by batch in run order; a UsageError naming file and
/// line for a malformed one, and one when the files hold no line at all (a warning for each
/// file without any).
std::vector<nlohmann::json> readLines(const std::vector<std::string>& files);
/// verify's exit code for these lines: 0 when every feasible run succeeded, else 1.
int batchExitCode(const std::vector<nlohmann::json>& lines);

}  // namespace quadnav::app
