#pragma once
// The flight report of a `quadnav fly` run directory, built from its logs alone.
#include <nlohmann/json.hpp>
#include <string>

#include "quadnav/course/course.hpp"
#include "quadnav/report/csv.hpp"
#include "quadnav/report/html_page.hpp"

namespace quadnav {

/// The logs of one run directory (spec/outputs.md files plus path.csv, plan0.csv, course.json).
struct FlightLogs {
  Course course;
  CsvTable plant;  ///< plant.csv
  CsvTable steps;  ///< steps.csv
  CsvTable path;   ///< path.csv (A* waypoints)
  CsvTable plan;   ///< plan0.csv (first open-loop plan)
  nlohmann::json summary;
};

/// Reads DIR/{course.json, plant.csv, steps.csv, summary.json, path.csv, plan0.csv}. Throws
/// CourseError for a bad course.json, std::runtime_error naming the file for anything else.
FlightLogs readFlightLogs(const std::string& dir);

/// Everything the flight page draws, as JSON (kind "flight"): course geometry in NED with the
/// inflated outlines, path, plan, flown trajectory with speed and clearances, per-step logs and
/// the summary. Clearances are recomputed here from plant.csv and the true geometry.
nlohmann::json flightReportData(const FlightLogs& logs);

/// A static SVG picture: top view (east right, north up) and side view (north right, up up) with
/// the box, obstacles (true and inflated), A* path, flown trajectory, start and target.
std::string overviewSvg(const FlightLogs& logs);

/// Writes DIR/report.html and DIR/overview.svg from the logs in DIR (atomically). Throws as
/// readFlightLogs and writeFileAtomic do.
void writeFlightReport(const std::string& dir, const ReportAssets& assets);

}  // namespace quadnav
