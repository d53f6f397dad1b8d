#include "quadnav/report/html_page.hpp"

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "quadnav/report/files.hpp"

namespace quadnav {

namespace {

// Inside a <script> element only "</script" (any case) ends it; "<\\/script" means the same
// to JavaScript wherever it can appear (strings, regular expressions, comments).
std::string scriptSafe(std::string s) {
  std::string lower = s;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (std::size_t i = lower.rfind("</script"); i != std::string::npos;
       i = i == 0 ? std::string::npos : lower.rfind("</script", i - 1))
    s.replace(i, 2, "<\\/");
  return s;
}

}  // namespace

std::string escapeMarkup(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

ReportAssets loadReportAssets() {
  std::vector<std::filesystem::path> dirs;
  if (const char* env = std::getenv("QUADNAV_SHARE_DIR"); env && *env) dirs.emplace_back(env);
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    dirs.push_back(exe.parent_path() / "share" / "quadnav");
    dirs.push_back(exe.parent_path().parent_path() / "share" / "quadnav");
  }
  std::string tried;
  for (const auto& d : dirs) {
    if (std::filesystem::is_regular_file(d / "plotly.min.js", ec) &&
        std::filesystem::is_regular_file(d / "report.js", ec) &&
        std::filesystem::is_regular_file(d / "report.css", ec))
      return {readFileText(d / "plotly.min.js"), readFileText(d / "report.js"),
              readFileText(d / "report.css")};
    tried += (tried.empty() ? "" : ", ") + d.string();
  }
  throw std::runtime_error(
      "report assets (plotly.min.js, report.js, report.css) not found in " +
      (tried.empty() ? std::string("any place") : tried) +
      "; build with `make build` (it fetches plotly.js with npm) or set QUADNAV_SHARE_DIR");
}

std::string htmlPage(const std::string& title, const nlohmann::json& data,
                     const ReportAssets& assets) {
  std::string json = data.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  // '<' occurs only inside JSON strings, where \u003c is the same character.
  for (std::size_t i = 0; (i = json.find('<', i)) != std::string::npos; i += 6)
    json.replace(i, 1, "\\u003c");
  std::string s;
  s.reserve(assets.plotly_js.size() + json.size() + assets.report_js.size() + 4096);
  s += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  s += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  s += "<title>" + escapeMarkup(title) + "</title>\n<style>\n" + assets.report_css + "\n</style>\n";
  s += "</head>\n<body>\n<div id=\"report\"></div>\n";
  s += "<script>window.QUADNAV_DATA = " + json + ";</script>\n";
  s += "<script>\n" + scriptSafe(assets.plotly_js) + "\n</script>\n";
  s += "<script>\n" + scriptSafe(assets.report_js) + "\n</script>\n";
  s += "</body>\n</html>\n";
  return s;
}

}  // namespace quadnav
