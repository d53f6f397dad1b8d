#pragma once
// Subcommands of the `quadnav` program. Each registers itself on the CLI11 app and, when run,
// returns an exit code of spec/outputs.md (0 success, 1 mission failed, 2 bad input, 3 internal).
#include <CLI/CLI.hpp>
#include <functional>
#include <stdexcept>
#include <string>

namespace quadnav::app {

inline constexpr int kExitOk = 0;
inline constexpr int kExitMissionFailed = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitInternal = 3;

/// Bad input that is not a course error (an option value, an unwritable path): exit 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The callback a subcommand runs; main() maps its exceptions to exit codes.
using Action = std::function<int()>;

void addCheckCommand(CLI::App& app, Action& action);
void addPlanCommand(CLI::App& app, Action& action);
void addSolveCommand(CLI::App& app, Action& action);
void addFlyCommand(CLI::App& app, Action& action);
void addGenerateCommand(CLI::App& app, Action& action);
void addVerifyCommand(CLI::App& app, Action& action);
void addReportCommand(CLI::App& app, Action& action);

}  // namespace quadnav::app
