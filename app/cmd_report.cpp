// `quadnav report DIR`: rebuilds DIR/report.html and DIR/overview.svg from the logs of a fly run.
#include <cstdio>

#include "commands.hpp"
#include "quadnav/course/course_reader.hpp"
#include "quadnav/report/flight_report.hpp"

namespace quadnav::app {

void addReportCommand(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "report", "Rebuild report.html and overview.svg of a `quadnav fly` output folder");
  auto dir = std::make_shared<std::string>();
  cmd->add_option("dir", *dir, "Output folder of `quadnav fly`")->required();
  cmd->callback([&action, dir] {
    action = [dir] {
      const ReportAssets assets = loadReportAssets();  // missing: an installation fault, exit 3
      try {
        writeFlightReport(*dir, assets);
      } catch (const CourseError&) {
        throw;
      } catch (const std::runtime_error& e) {
        throw UsageError(e.what());
      }
      std::printf("report   %s/report.html (overview image %s/overview.svg)\n", dir->c_str(),
                  dir->c_str());
      return kExitOk;
    };
  });
}

}  // namespace quadnav::app
