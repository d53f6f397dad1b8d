#include "quadnav/course/course_reader.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "json_reader.hpp"

namespace quadnav {

namespace {

using course_json::DuplicateKeyFinder;
using course_json::Reader;
using course_json::shortestText;
using nlohmann::json;
constexpr double kDeg = std::numbers::pi / 180.0;

std::string joinProblems(const std::string& source, const std::vector<std::string>& problems) {
  std::string s = source + ": invalid course";
  for (const auto& p : problems) s += "\n  " + p;
  return s;
}

void readVehicle(Reader& rd, const json& j, const std::string& path, VehicleSpec& v,
                 bool& total_given) {
  if (!rd.object(j, path,
                 {"mass", "arm", "inertia", "yaw_coeff", "thrust_gain", "drag", "gravity",
                  "thrust_min", "thrust_max", "total_thrust_max", "radius"},
                 {}))
    return;
  auto param = [&](const char* key, int idx) {
    double val;
    if (rd.optNumber(j, key, path, val)) v.params[idx] = val;
  };
  param("mass", kMass);
  param("arm", kArm);
  param("yaw_coeff", kYawCoeff);
  param("thrust_gain", kThrustGain);
  param("drag", kDrag);
  param("gravity", kGravity);
  Eigen::Vector3d inertia;
  if (rd.optVector<3>(j, "inertia", path, inertia)) v.params.segment<3>(kIxx) = inertia;
  rd.optNumber(j, "thrust_min", path, v.limits.thrust_min);
  rd.optNumber(j, "thrust_max", path, v.limits.thrust_max);
  if (rd.optNumber(j, "total_thrust_max", path, v.limits.total_thrust_max)) total_given = true;
  rd.optNumber(j, "radius", path, v.limits.radius);
}

void validateVehicle(Reader& rd, const VehicleSpec& v, const std::string& path) {
  for (int i = 0; i < kNphysical; ++i) {
    const std::string key = (i >= kIxx && i <= kIzz) ? "inertia[" + std::to_string(i - kIxx) + "]"
                                                     : std::string(kParamNames[i]);
    if (i == kDrag)
      rd.nonNegative(v.params[i], Reader::join(path, key));
    else
      rd.positive(v.params[i], Reader::join(path, key));
  }
  rd.nonNegative(v.limits.thrust_min, Reader::join(path, "thrust_min"));
  rd.positive(v.limits.total_thrust_max, Reader::join(path, "total_thrust_max"));
  rd.nonNegative(v.limits.radius, Reader::join(path, "radius"));
  if (!(v.limits.thrust_max > v.limits.thrust_min))
    rd.problem(Reader::join(path, "thrust_max"), "must be > thrust_min (" +
                                                     shortestText(v.limits.thrust_min) + "), got " +
                                                     shortestText(v.limits.thrust_max));
  const double weight = v.params[kMass] * v.params[kGravity];
  const double lift = 4.0 * v.params[kThrustGain] * v.limits.thrust_max;
  if (!(weight < lift))
    rd.problem(path.empty() ? "vehicle" : path,
               "cannot hover: m*g = " + shortestText(weight) +
                   " N must be < 4*thrust_gain*thrust_max = " + shortestText(lift) + " N");
}

// format, name, description.
void readHeader(Reader& rd, const json& doc, const std::string& source, Course& c) {
  if (doc.contains("format")) {
    const json& f = doc["format"];
    if (!f.is_string() || f.get<std::string>() != "quadnav-course/1")
      rd.problem("format", "must be \"quadnav-course/1\", got " + f.dump());
  }
  c.name = std::filesystem::path(source).stem().string();
  if (doc.contains("name")) {
    if (doc["name"].is_string())
      c.name = doc["name"].get<std::string>();
    else
      rd.problem("name", "must be a string, got " + Reader::typeName(doc["name"]));
  }
  if (doc.contains("description")) {
    if (doc["description"].is_string())
      c.description = doc["description"].get<std::string>();
    else
      rd.problem("description", "must be a string, got " + Reader::typeName(doc["description"]));
  }
}

// box; false when it cannot be used to place the start and target.
bool readBox(Reader& rd, const json& doc, Course& c) {
  bool box_ok = false;
  if (doc.contains("box") &&
      rd.object(doc["box"], "box", {"center", "size", "rotation_deg"}, {"center", "size"})) {
    const json& b = doc["box"];
    Eigen::Vector3d center = Eigen::Vector3d::Zero(), size = Eigen::Vector3d::Ones(),
                    rot = Eigen::Vector3d::Zero();
    box_ok = b.contains("center") && rd.vector<3>(b["center"], "box.center", center);
    box_ok = b.contains("size") && rd.vector<3>(b["size"], "box.size", size) && box_ok;
    if (b.contains("rotation_deg"))
      box_ok = rd.vector<3>(b["rotation_deg"], "box.rotation_deg", rot) && box_ok;
    for (int i = 0; i < 3; ++i) {
      if (!(size[i] > 0.0)) {
        rd.positive(size[i], "box.size[" + std::to_string(i) + "]");
        box_ok = false;
      }
    }
    c.box = OrientedBox(center, size, rot * kDeg);
  }

  return box_ok;
}

bool readStart(Reader& rd, const json& doc, Course& c) {
  bool start_ok = false;
  if (doc.contains("start") &&
      rd.object(doc["start"], "start", {"position", "velocity", "attitude_deg", "rates"},
                {"position"})) {
    const json& s = doc["start"];
    start_ok =
        s.contains("position") && rd.vector<3>(s["position"], "start.position", c.start.position);
    rd.optVector<3>(s, "velocity", "start", c.start.velocity);
    Eigen::Vector3d att = Eigen::Vector3d::Zero();
    if (rd.optVector<3>(s, "attitude_deg", "start", att)) c.start.attitude_rad = att * kDeg;
    if (!(std::abs(att[1]) < 90.0)) {
      char what[128];
      std::snprintf(what, sizeof what,
                    "pitch %g deg is not strictly between -90 and 90 (the model's Euler angles "
                    "are singular at +-90 deg)",
                    att[1]);
      rd.problem("start.attitude_deg[1]", what);
    }
    rd.optVector<3>(s, "rates", "start", c.start.rates);
  }

  return start_ok;
}

bool readTarget(Reader& rd, const json& doc, Course& c) {
  bool target_ok = false;
  if (doc.contains("target") &&
      rd.object(doc["target"], "target", {"position", "tolerance"}, {"position", "tolerance"})) {
    const json& t = doc["target"];
    target_ok =
        t.contains("position") && rd.vector<3>(t["position"], "target.position", c.target.position);
    if (rd.optNumber(t, "tolerance", "target", c.target.tolerance))
      rd.positive(c.target.tolerance, "target.tolerance");
  }

  return target_ok;
}

// timing: positive times, sample_time ≤ target_time, both times multiples of sample_time.
void readTiming(Reader& rd, const json& doc, Course& c) {
  if (doc.contains("timing") &&
      rd.object(doc["timing"], "timing", {"target_time", "hold_time", "sample_time"},
                {"target_time"})) {
    const json& t = doc["timing"];
    TimingSpec& tm = c.timing;
    const bool tt = rd.optNumber(t, "target_time", "timing", tm.target_time);
    const bool th =
        !t.contains("hold_time") || rd.optNumber(t, "hold_time", "timing", tm.hold_time);
    const bool ts =
        !t.contains("sample_time") || rd.optNumber(t, "sample_time", "timing", tm.sample_time);
    if (tt) rd.positive(tm.target_time, "timing.target_time");
    if (th) rd.nonNegative(tm.hold_time, "timing.hold_time");
    if (ts && !(tm.sample_time > 0.0)) rd.positive(tm.sample_time, "timing.sample_time");
    if (tt && ts && tm.sample_time > 0.0 && tm.target_time > 0.0) {
      if (tm.sample_time > tm.target_time)
        rd.problem("timing.sample_time", "must be <= target_time (" + shortestText(tm.target_time) +
                                             "), got " + shortestText(tm.sample_time));
      auto multiple = [&](double T, const char* key) {
        const double k = std::round(T / tm.sample_time);
        if (std::abs(T - k * tm.sample_time) > 1e-9 * std::max(T, tm.sample_time))
          rd.problem(std::string("timing.") + key, "must be a multiple of sample_time (" +
                                                       shortestText(tm.sample_time) + "), got " +
                                                       shortestText(T));
      };
      multiple(tm.target_time, "target_time");
      if (th && tm.hold_time > 0.0) multiple(tm.hold_time, "hold_time");
    }
  }
}

void readObstacles(Reader& rd, const json& doc, const CourseLimits& limits, Course& c) {
  if (doc.contains("obstacles")) {
    const json& obs = doc["obstacles"];
    if (!obs.is_array()) {
      rd.problem("obstacles", "must be an array, got " + Reader::typeName(obs));
    } else if (obs.size() > limits.max_obstacles) {
      rd.problem("obstacles", std::to_string(obs.size()) + " obstacles exceed the limit of " +
                                  std::to_string(limits.max_obstacles) + " (" +
                                  limits.max_obstacles_name + ")");
    } else {
      for (std::size_t i = 0; i < obs.size(); ++i) {
        const std::string path = "obstacles[" + std::to_string(i) + "]";
        EllipticCylinder e;
        if (!rd.object(obs[i], path, {"type", "center", "semi_axes", "top_z", "yaw_deg"},
                       {"type", "center", "semi_axes", "top_z"}))
          continue;
        const json& o = obs[i];
        if (o.contains("type") &&
            (!o["type"].is_string() || o["type"].get<std::string>() != "elliptic_cylinder"))
          rd.problem(path + ".type", "must be \"elliptic_cylinder\", got " + o["type"].dump());
        if (o.contains("center")) rd.vector<2>(o["center"], path + ".center", e.center);
        if (o.contains("semi_axes") &&
            rd.vector<2>(o["semi_axes"], path + ".semi_axes", e.semi_axes)) {
          rd.positive(e.semi_axes[0], path + ".semi_axes[0]");
          rd.positive(e.semi_axes[1], path + ".semi_axes[1]");
        }
        rd.optNumber(o, "top_z", path, e.top_z);
        double yaw = 0.0;
        if (rd.optNumber(o, "yaw_deg", path, yaw)) e.yaw_rad = yaw * kDeg;
        c.obstacles.push_back(e);
      }
    }
  }

  if (doc.contains("min_gap")) {
    double g;
    if (rd.number(doc["min_gap"], "min_gap", g)) {
      rd.nonNegative(g, "min_gap");
      c.min_gap = g;
    }
  }
}

// vehicle and true vehicle (the latter inherits every key it does not give).
void readVehicles(Reader& rd, const json& doc, Course& c) {
  bool total_given = false, true_total_given = false;
  if (doc.contains("vehicle")) readVehicle(rd, doc["vehicle"], "vehicle", c.vehicle, total_given);
  if (!total_given) c.vehicle.limits.total_thrust_max = 4.0 * c.vehicle.limits.thrust_max;
  c.true_vehicle = c.vehicle;
  if (doc.contains("true_vehicle")) {
    c.has_true_vehicle = true;
    readVehicle(rd, doc["true_vehicle"], "true_vehicle", c.true_vehicle, true_total_given);
  }
  validateVehicle(rd, c.vehicle, "vehicle");
  if (c.has_true_vehicle) validateVehicle(rd, c.true_vehicle, "true_vehicle");
}

// The start and the target inside the box (when it could be read) and outside every obstacle.
void checkPlacement(Reader& rd, const Course& c, bool box_ok, bool start_ok, bool target_ok) {
  auto place = [&](const Eigen::Vector3d& p, const std::string& path) {
    if (box_ok) {
      const double d = c.box.signedDistance(p);
      if (d < 0.0) rd.problem(path, "outside the box (by " + shortestText(-d) + " m)");
    }
    for (std::size_t i = 0; i < c.obstacles.size(); ++i)
      if (c.obstacles[i].occupies(p))
        rd.problem(path, "inside obstacles[" + std::to_string(i) + "] (depth " +
                             shortestText(-c.obstacles[i].signedDistance(p)) + " m)");
  };
  if (start_ok) place(c.start.position, "start.position");
  if (target_ok) place(c.target.position, "target.position");
}

std::string sizeProblem(std::uintmax_t bytes, const CourseLimits& limits) {
  return "course of " + std::to_string(bytes) + " bytes exceeds the limit of " +
         std::to_string(limits.max_bytes) + " bytes (" + limits.max_bytes_name + ")";
}

}  // namespace

CourseError::CourseError(std::string source, std::vector<std::string> problems)
    : std::runtime_error(joinProblems(source, problems)),
      source_(std::move(source)),
      problems_(std::move(problems)) {}

Course parseCourse(const std::string& text, const std::string& source, const CourseLimits& limits) {
  if (text.size() > limits.max_bytes) throw CourseError(source, {sizeProblem(text.size(), limits)});
  DuplicateKeyFinder dups;
  const json doc = course_json::parseDocument(text, source, dups);
  Reader rd;
  for (const auto& k : dups.duplicates) rd.problem(k, "duplicate key (only one is allowed)");
  if (!rd.object(doc, "",
                 {"format", "name", "description", "box", "start", "target", "timing", "obstacles",
                  "min_gap", "vehicle", "true_vehicle"},
                 {"format", "box", "start", "target", "timing"}))
    throw CourseError(source, rd.problems);
  // Every section is read whatever the others hold, so one pass names every problem.
  Course c;
  readHeader(rd, doc, source, c);
  const bool box_ok = readBox(rd, doc, c);
  const bool start_ok = readStart(rd, doc, c);
  const bool target_ok = readTarget(rd, doc, c);
  readTiming(rd, doc, c);
  readObstacles(rd, doc, limits, c);
  readVehicles(rd, doc, c);
  checkPlacement(rd, c, box_ok, start_ok, target_ok);
  if (!rd.problems.empty()) throw CourseError(source, rd.problems);
  return c;
}

Course loadCourse(const std::string& path, const CourseLimits& limits) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw CourseError(path, {"is a directory"});
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > limits.max_bytes) throw CourseError(path, {sizeProblem(size, limits)});
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CourseError(path, {"cannot open file"});
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw CourseError(path, {"cannot read file"});
  return parseCourse(ss.str(), path, limits);
}

json courseToJson(const Course& c) {
  auto vec = [](const auto& v) {
    json a = json::array();
    for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
    return a;
  };
  auto vehicle = [&](const VehicleSpec& v) {
    return json{{"mass", v.params[kMass]},
                {"arm", v.params[kArm]},
                {"inertia", vec(v.params.segment<3>(kIxx))},
                {"yaw_coeff", v.params[kYawCoeff]},
                {"thrust_gain", v.params[kThrustGain]},
                {"drag", v.params[kDrag]},
                {"gravity", v.params[kGravity]},
                {"thrust_min", v.limits.thrust_min},
                {"thrust_max", v.limits.thrust_max},
                {"total_thrust_max", v.limits.total_thrust_max},
                {"radius", v.limits.radius}};
  };
  json obs = json::array();
  for (const auto& o : c.obstacles)
    obs.push_back({{"type", "elliptic_cylinder"},
                   {"center", vec(o.center)},
                   {"semi_axes", vec(o.semi_axes)},
                   {"top_z", o.top_z},
                   {"yaw_deg", o.yaw_rad / kDeg}});
  json j{{"format", "quadnav-course/1"},
         {"name", c.name},
         {"box",
          {{"center", vec(c.box.center())},
           {"size", vec(c.box.size())},
           {"rotation_deg", vec(c.box.rotationRad() / kDeg)}}},
         {"start",
          {{"position", vec(c.start.position)},
           {"velocity", vec(c.start.velocity)},
           {"attitude_deg", vec(c.start.attitude_rad / kDeg)},
           {"rates", vec(c.start.rates)}}},
         {"target", {{"position", vec(c.target.position)}, {"tolerance", c.target.tolerance}}},
         {"timing",
          {{"target_time", c.timing.target_time},
           {"hold_time", c.timing.hold_time},
           {"sample_time", c.timing.sample_time}}},
         {"obstacles", obs},
         {"vehicle", vehicle(c.vehicle)}};
  if (!c.description.empty()) j["description"] = c.description;
  if (c.min_gap) j["min_gap"] = *c.min_gap;
  if (c.has_true_vehicle) j["true_vehicle"] = vehicle(c.true_vehicle);
  return j;
}

}  // namespace quadnav
