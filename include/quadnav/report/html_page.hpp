#pragma once
// Self-contained HTML pages: plotly.js, the page script and its style inlined, data as JSON.
#include <nlohmann/json.hpp>
#include <string>

namespace quadnav {

/// The files a report page inlines (web/report.js, web/report.css and plotly.min.js from npm).
struct ReportAssets {
  std::string plotly_js;
  std::string report_js;
  std::string report_css;
};

/// Finds the assets in $QUADNAV_SHARE_DIR, else <program dir>/share/quadnav, else
/// <program dir>/../share/quadnav. Throws std::runtime_error listing the places tried.
ReportAssets loadReportAssets();

/// Text with &, <, > and " replaced by their entities, for HTML and SVG text and attributes.
std::string escapeMarkup(const std::string& text);

/// One HTML page that needs no network: `data` becomes window.QUADNAV_DATA (with "<" escaped so
/// no string can close the script element), then plotly.js and the page script run.
std::string htmlPage(const std::string& title, const nlohmann::json& data,
                     const ReportAssets& assets);

}  // namespace quadnav
