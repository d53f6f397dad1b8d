// quadnav: plan, optimise and fly a quadrotor through an obstacle course.
#include <iostream>

#include "commands.hpp"
#include "limits.hpp"
#include "quadnav/course/course_reader.hpp"

int main(int argc, char** argv) {
  using namespace quadnav::app;
  CLI::App app{"quadnav: NMPC + EKF quadrotor flight through obstacle courses, seeded by 3D A*"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "quadnav 0.1.0");
  Action action;
  addLimitOptions(app);
  app.fallthrough();  // the limits may follow the subcommand
  addCheckCommand(app, action);
  addPlanCommand(app, action);
  addSolveCommand(app, action);
  addFlyCommand(app, action);
  addGenerateCommand(app, action);
  addVerifyCommand(app, action);
  addReportCommand(app, action);
  // A mistyped subcommand is named as such (CLI11 would only say that one is required).
  if (argc > 1 && argv[1][0] != '-') {
    const std::string first = argv[1];
    bool known = false;
    std::string names;
    for (const CLI::App* sub : app.get_subcommands({})) {
      known = known || sub->get_name() == first;
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      std::cerr << "error: unknown subcommand '" << first << "' (one of: " << names << ")\n";
      return kExitBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }
  const std::string command = app.get_subcommands().front()->get_name();
  const double limit = runLimits().time_limit_s;
  armTimeLimit(limit >= 0 ? limit : (command == "verify" ? 0.0 : 600.0), "quadnav " + command,
               kExitTimeLimit);
  try {
    return action ? action() : kExitInternal;
  } catch (const quadnav::CourseError& e) {
    std::cerr << e.what() << "\n";
    return kExitBadInput;
  } catch (const UsageError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << "\n";
    return kExitInternal;
  }
}
