#include "quadnav/report/flight_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "quadnav/course/course_reader.hpp"
#include "quadnav/report/files.hpp"
#include "quadnav/report/html_page.hpp"

namespace quadnav {

namespace {

using nlohmann::json;

// NaN and infinities have no JSON form; the page shows them as gaps.
json numbers(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(std::isfinite(x) ? json(x) : json(nullptr));
  return a;
}

json point(const Eigen::Vector3d& p) { return json::array({p[0], p[1], p[2]}); }

Params paramsFrom(const json& j, const Params& fallback) {
  Params th = fallback;
  if (!j.is_object()) return th;
  for (int i = 0; i < kNtheta; ++i) {
    const auto it = j.find(std::string(kParamNames[i]));
    if (it != j.end() && it->is_number()) th[i] = it->get<double>();
  }
  return th;
}

// Points of an ellipse boundary in NED (x, y), `n` samples.
std::vector<Eigen::Vector2d> ellipsePoints(const EllipticCylinder& o, int n) {
  std::vector<Eigen::Vector2d> pts;
  const double c = std::cos(o.yaw_rad), s = std::sin(o.yaw_rad);
  for (int k = 0; k <= n; ++k) {
    const double t = 2.0 * M_PI * k / n;
    const double d1 = o.semi_axes[0] * std::cos(t), d2 = o.semi_axes[1] * std::sin(t);
    pts.emplace_back(o.center[0] + c * d1 - s * d2, o.center[1] + s * d1 + c * d2);
  }
  return pts;
}

json obstacleJson(const Course& c, const EllipticCylinder& o) {
  return {{"center", {o.center[0], o.center[1]}},
          {"semi_axes", {o.semi_axes[0], o.semi_axes[1]}},
          {"yaw_rad", o.yaw_rad},
          {"top_z", o.top_z},
          {"flyable", c.canFlyOver(o)}};
}

}  // namespace

FlightLogs readFlightLogs(const std::string& dir) {
  FlightLogs l;
  l.course = loadCourse(dir + "/course.json");
  l.plant = CsvTable::parse(readFileText(dir + "/plant.csv"), dir + "/plant.csv");
  l.steps = CsvTable::parse(readFileText(dir + "/steps.csv"), dir + "/steps.csv");
  l.path = CsvTable::parse(readFileText(dir + "/path.csv"), dir + "/path.csv");
  l.plan = CsvTable::parse(readFileText(dir + "/plan0.csv"), dir + "/plan0.csv");
  try {
    l.summary = json::parse(readFileText(dir + "/summary.json"));
  } catch (const json::exception& e) {
    throw std::runtime_error(dir + "/summary.json: not JSON (" + e.what() + ")");
  }
  if (!l.summary.is_object() || !l.summary.contains("success"))
    throw std::runtime_error(dir + "/summary.json: no \"success\" key (not a fly summary)");
  if (l.plant.rows() == 0 || l.steps.rows() == 0)
    throw std::runtime_error(dir + ": plant.csv or steps.csv has no rows");
  return l;
}

json flightReportData(const FlightLogs& logs) {
  const Course& c = logs.course;
  json d;
  d["kind"] = "flight";
  d["summary"] = logs.summary;

  json course;
  course["name"] = c.name;
  course["description"] = c.description;
  const auto corners = c.box.corners();
  json cs = json::array(), edges = json::array();
  for (int i = 0; i < 8; ++i) cs.push_back(point(corners.col(i)));
  for (int i = 0; i < 8; ++i)
    for (int bit : {1, 2, 4})
      if (!(i & bit)) edges.push_back({i, i | bit});
  course["box"] = {{"corners", cs}, {"edges", edges}, {"floor_z", c.box.maxZ()}};
  const double rho = c.inflation();
  course["inflation_m"] = rho;
  json obs = json::array();
  for (const auto& o : c.obstacles) {
    json j = obstacleJson(c, o);
    j["inflated"] = obstacleJson(c, o.inflated(rho));
    obs.push_back(j);
  }
  course["obstacles"] = obs;
  course["start"] = point(c.start.position);
  course["target"] = {{"position", point(c.target.position)}, {"tolerance", c.target.tolerance}};
  // The NMPC's tightened target time T_t − m·T_s (m = 5 unless the run said otherwise).
  int margin = 5;
  if (const auto it = logs.summary.find("control"); it != logs.summary.end() && it->is_object())
    margin = it->value("terminal_margin_steps", 5);
  course["timing"] = {{"target_time", c.timing.target_time},
                      {"hold_time", c.timing.hold_time},
                      {"sample_time", c.timing.sample_time},
                      {"nmpc_target_time", c.timing.target_time - margin * c.timing.sample_time},
                      {"terminal_margin_steps", margin}};
  const Params truth = paramsFrom(logs.summary.value("params_true", json()), c.true_vehicle.params);
  course["limits"] = {{"thrust_min", c.true_vehicle.limits.thrust_min},
                      {"thrust_max", c.true_vehicle.limits.thrust_max},
                      {"total_thrust_max", c.true_vehicle.limits.total_thrust_max},
                      {"radius", c.true_vehicle.limits.radius},
                      {"hover_thrust", hoverThrust(truth)}};
  d["course"] = course;

  d["path"] = {{"x", numbers(logs.path.numbers("x"))},
               {"y", numbers(logs.path.numbers("y"))},
               {"z", numbers(logs.path.numbers("z"))}};
  d["plan"] = {{"t", numbers(logs.plan.numbers("t"))},
               {"x", numbers(logs.plan.numbers("px"))},
               {"y", numbers(logs.plan.numbers("py"))},
               {"z", numbers(logs.plan.numbers("pz"))}};

  // The flown trajectory at every plant sub-step, with speed and clearances of the true vehicle.
  const auto t = logs.plant.numbers("t");
  const auto px = logs.plant.numbers("px"), py = logs.plant.numbers("py"),
             pz = logs.plant.numbers("pz"), vx = logs.plant.numbers("vx"),
             vy = logs.plant.numbers("vy"), vz = logs.plant.numbers("vz");
  const double radius = c.true_vehicle.limits.radius;
  std::vector<double> speed(t.size()), clear_obs(t.size()), clear_wall(t.size()),
      total(t.size(), 0.0);
  std::vector<std::vector<double>> u(kNu);
  for (int i = 0; i < kNu; ++i) u[i] = logs.plant.numbers("u" + std::to_string(i + 1));
  for (std::size_t k = 0; k < t.size(); ++k) {
    const Eigen::Vector3d p(px[k], py[k], pz[k]);
    speed[k] = std::sqrt(vx[k] * vx[k] + vy[k] * vy[k] + vz[k] * vz[k]);
    double m = std::numeric_limits<double>::infinity();
    for (const auto& o : c.obstacles) m = std::min(m, o.signedDistance(p) - radius);
    clear_obs[k] = m;
    clear_wall[k] = c.box.signedDistance(p) - radius;
    for (int i = 0; i < kNu; ++i) total[k] += u[i][k];
  }
  json flight{{"t", numbers(t)},
              {"x", numbers(px)},
              {"y", numbers(py)},
              {"z", numbers(pz)},
              {"speed", numbers(speed)},
              {"phi", numbers(logs.plant.numbers("phi"))},
              {"theta", numbers(logs.plant.numbers("theta"))},
              {"psi", numbers(logs.plant.numbers("psi"))},
              {"total_thrust", numbers(total)},
              {"clearance_walls", numbers(clear_wall)}};
  if (!c.obstacles.empty()) flight["clearance_obstacles"] = numbers(clear_obs);
  d["flight"] = flight;

  json steps;
  for (const char* col :
       {"t", "u1", "u2", "u3", "u4", "iterations", "solve_time_s", "step_time_s", "fallback"})
    steps[col] = numbers(logs.steps.numbers(col));
  steps["status"] = logs.steps.text("status");
  if (logs.steps.has("cold_restart"))  // (not in logs from before the column)
    steps["cold_restart"] = numbers(logs.steps.numbers("cold_restart"));
  json params = json::array();
  for (int i = 0; i < kNtheta; ++i) {
    const std::string n(kParamNames[i]);
    if (!logs.steps.has("th_" + n)) continue;  // a log from before the conditions existed
    const std::vector<double> est = logs.steps.numbers("th_" + n);
    // A condition (rotor effectiveness, wind) is shown only when it took part in the flight.
    const bool constant =
        std::all_of(est.begin(), est.end(), [&](double e) { return e == c.vehicle.params[i]; });
    if (isCondition(i) && constant && truth[i] == c.vehicle.params[i]) continue;
    params.push_back({{"name", n},
                      {"true", truth[i]},
                      {"nominal", c.vehicle.params[i]},
                      {"estimate", numbers(est)},
                      {"sd", logs.steps.has("sd_" + n) ? numbers(logs.steps.numbers("sd_" + n))
                                                       : json(nullptr)}});
  }
  steps["params"] = params;
  d["steps"] = steps;
  return d;
}

namespace {

// A panel of the overview: world (a, b) → screen, equal scale on both axes, b upwards.
struct Panel {
  double x0, y0, w, h;  // screen rectangle
  double amin = 1e300, amax = -1e300, bmin = 1e300, bmax = -1e300;
  double scale = 1.0, ox = 0.0, oy = 0.0;
  void include(double a, double b) {
    if (!std::isfinite(a) || !std::isfinite(b)) return;
    amin = std::min(amin, a), amax = std::max(amax, a);
    bmin = std::min(bmin, b), bmax = std::max(bmax, b);
  }
  void fit() {
    const double pad = 0.04 * std::max(amax - amin, bmax - bmin) + 1e-9;
    amin -= pad, amax += pad, bmin -= pad, bmax += pad;
    scale = std::min(w / (amax - amin), h / (bmax - bmin));
    ox = x0 + 0.5 * (w - scale * (amax - amin));
    oy = y0 + 0.5 * (h - scale * (bmax - bmin));
  }
  double sx(double a) const { return ox + scale * (a - amin); }
  double sy(double b) const { return oy + scale * (bmax - b); }
  std::string at(double a, double b) const {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.2f,%.2f", sx(a), sy(b));
    return buf;
  }
  std::string dot(double a, double b, const char* fill) const {
    char buf[128];
    std::snprintf(buf, sizeof buf, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"5\" fill=\"%s\"/>\n", sx(a),
                  sy(b), fill);
    return buf;
  }
};

std::string polyline(const Panel& p, const std::vector<double>& a, const std::vector<double>& b,
                     const std::string& style, const std::string& fill = "none") {
  std::string s = "<polyline fill=\"" + fill + "\" " + style + " points=\"";
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::isfinite(a[i]) && std::isfinite(b[i])) s += p.at(a[i], b[i]) + " ";
  return s + "\"/>\n";
}

}  // namespace

std::string overviewSvg(const FlightLogs& logs) {
  const Course& c = logs.course;
  const double rho = c.inflation();
  const auto fx = logs.plant.numbers("px"), fy = logs.plant.numbers("py"),
             fz = logs.plant.numbers("pz");
  const auto ax = logs.path.numbers("x"), ay = logs.path.numbers("y"), az = logs.path.numbers("z");
  auto neg = [](std::vector<double> v) {
    for (double& x : v) x = -x;
    return v;
  };
  const double W = 1000, H = 470, top = 56;
  Panel tv{20, top, 470, H - top - 30}, sv{510, top, 470, H - top - 30};
  const auto corners = c.box.corners();
  for (int i = 0; i < 8; ++i) {
    tv.include(corners(1, i), corners(0, i));
    sv.include(corners(0, i), -corners(2, i));
  }
  tv.fit();
  sv.fit();
  const double floor_up = -c.box.maxZ();

  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" viewBox=\"0 0 " << W << " " << H << "\" font-family=\"sans-serif\" font-size=\"13\">\n";
  s << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  const bool ok = logs.summary.value("success", false);
  s << "<text x=\"20\" y=\"22\" font-size=\"16\" font-weight=\"bold\">" << escapeMarkup(c.name)
    << (ok ? " — success" : " — FAILED") << "</text>\n";
  s << "<text x=\"20\" y=\"42\" fill=\"#555\">grey: obstacles (light: can be flown over), dashed: "
       "inflated by ρ = "
    << std::round(rho * 1000) / 1000
    << " m; orange: A* path; blue: flown; green: start; red: target"
    << "</text>\n";
  s << "<text x=\"" << tv.x0 << "\" y=\"" << H - 8 << "\">top view (east →, north ↑)</text>\n";
  s << "<text x=\"" << sv.x0 << "\" y=\"" << H - 8 << "\">side view (north →, up ↑)</text>\n";
  for (const Panel* p : {&tv, &sv})
    s << "<rect x=\"" << p->x0 << "\" y=\"" << p->y0 << "\" width=\"" << p->w << "\" height=\""
      << p->h << "\" fill=\"none\" stroke=\"#ddd\"/>\n";
  // Box edges.
  for (int i = 0; i < 8; ++i)
    for (int bit : {1, 2, 4}) {
      if (i & bit) continue;
      const int j = i | bit;
      s << polyline(tv, {corners(1, i), corners(1, j)}, {corners(0, i), corners(0, j)},
                    "stroke=\"#333\" stroke-width=\"1\"");
      s << polyline(sv, {corners(0, i), corners(0, j)}, {-corners(2, i), -corners(2, j)},
                    "stroke=\"#333\" stroke-width=\"1\"");
    }
  // Obstacles: true (filled) and inflated (dashed).
  for (const auto& o : c.obstacles) {
    const std::string fill = c.canFlyOver(o) ? "#c8c8c8" : "#8a8a8a";
    for (int inflated = 0; inflated < 2; ++inflated) {
      const EllipticCylinder e = inflated ? o.inflated(rho) : o;
      const auto pts = ellipsePoints(e, 72);
      std::vector<double> ea, eb;
      for (const auto& q : pts) ea.push_back(q[1]), eb.push_back(q[0]);
      const std::string style = inflated
                                    ? "stroke=\"#666\" stroke-dasharray=\"4 3\" stroke-width=\"1\""
                                    : "stroke=\"#555\" stroke-width=\"1\" fill=\"" + fill + "\"";
      std::string poly = polyline(tv, ea, eb, style);
      if (!inflated) poly.replace(poly.find("fill=\"none\" "), 12, "");
      s << poly;
      const double half =
          std::hypot(e.semi_axes[0] * std::cos(e.yaw_rad), e.semi_axes[1] * std::sin(e.yaw_rad));
      const double x0 = e.center[0] - half, x1 = e.center[0] + half, up = -e.top_z;
      std::string rect =
          polyline(sv, {x0, x0, x1, x1, x0}, {floor_up, up, up, floor_up, floor_up}, style);
      if (!inflated) rect.replace(rect.find("fill=\"none\" "), 12, "");
      s << rect;
    }
  }
  // Target tolerance square / cube side, path, flight, markers.
  const Eigen::Vector3d tg = c.target.position;
  const double e = c.target.tolerance;
  s << polyline(tv, {tg[1] - e, tg[1] + e, tg[1] + e, tg[1] - e, tg[1] - e},
                {tg[0] - e, tg[0] - e, tg[0] + e, tg[0] + e, tg[0] - e},
                "stroke=\"#d62728\" stroke-width=\"1.5\"");
  s << polyline(sv, {tg[0] - e, tg[0] + e, tg[0] + e, tg[0] - e, tg[0] - e},
                {-tg[2] - e, -tg[2] - e, -tg[2] + e, -tg[2] + e, -tg[2] - e},
                "stroke=\"#d62728\" stroke-width=\"1.5\"");
  const std::string path_style = "stroke=\"#ff7f0e\" stroke-width=\"1.5\" stroke-dasharray=\"6 4\"";
  const std::string flight_style = "stroke=\"#1f77b4\" stroke-width=\"2\"";
  s << polyline(tv, ay, ax, path_style) << polyline(sv, ax, neg(az), path_style);
  s << polyline(tv, fy, fx, flight_style) << polyline(sv, fx, neg(fz), flight_style);
  const Eigen::Vector3d st = c.start.position;
  s << tv.dot(st[1], st[0], "#2ca02c") << sv.dot(st[0], -st[2], "#2ca02c");
  s << tv.dot(tg[1], tg[0], "#d62728") << sv.dot(tg[0], -tg[2], "#d62728");
  s << "</svg>\n";
  return s.str();
}

void writeFlightReport(const std::string& dir, const ReportAssets& assets) {
  const FlightLogs logs = readFlightLogs(dir);
  const json data = flightReportData(logs);
  writeFileAtomic(dir + "/report.html",
                  htmlPage("quadnav flight: " + logs.course.name, data, assets));
  writeFileAtomic(dir + "/overview.svg", overviewSvg(logs));
}

}  // namespace quadnav
