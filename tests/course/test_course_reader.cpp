#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <sstream>

#include "quadnav/course/course_reader.hpp"

namespace quadnav {
namespace {

using nlohmann::json;

json baseCourse() {
  return json::parse(R"({
    "format": "quadnav-course/1",
    "name": "ref4",
    "box":    { "center": [5.0, 3.0, -2.0], "size": [10.0, 6.0, 4.0], "rotation_deg": [0, 0, 0] },
    "start":  { "position": [0.5, 3.0, -1.0], "velocity": [0, 0, 0], "attitude_deg": [0, 0, 0], "rates": [0, 0, 0] },
    "target": { "position": [9.5, 3.0, -1.5], "tolerance": 0.1 },
    "timing": { "target_time": 8.0, "hold_time": 2.0, "sample_time": 0.1 },
    "obstacles": [
      { "type": "elliptic_cylinder", "center": [2.5, 2.8], "semi_axes": [0.6, 1.2], "top_z": -3.0, "yaw_deg": 0 },
      { "type": "elliptic_cylinder", "center": [6.0, 4.0], "semi_axes": [0.5, 0.5], "top_z": -4.0 }
    ],
    "min_gap": 0.3,
    "vehicle": { "mass": 0.1928711870284759, "arm": 0.1, "inertia": [4.0465253903069717e-4, 4.976761112216622e-4, 6.942057626191416e-4],
                 "yaw_coeff": 4.622727622122301e-3, "thrust_gain": 1.0, "drag": 0.01, "gravity": 9.81,
                 "thrust_min": 0.0, "thrust_max": 1.5, "total_thrust_max": 3.0, "radius": 0.0 },
    "true_vehicle": { "mass": 0.21 }
  })");
}

TEST(CourseReader, ReadsTheSpecExample) {
  const Course c = parseCourse(baseCourse().dump(), "ref4.json");
  EXPECT_EQ(c.name, "ref4");
  EXPECT_EQ(c.obstacles.size(), 2u);
  EXPECT_DOUBLE_EQ(c.vehicle.limits.total_thrust_max, 3.0);
  EXPECT_TRUE(c.has_true_vehicle);
  EXPECT_DOUBLE_EQ(c.true_vehicle.params[kMass], 0.21);
  EXPECT_DOUBLE_EQ(c.true_vehicle.params[kArm], 0.1);  // inherited from vehicle
  EXPECT_DOUBLE_EQ(c.inflation(), 0.1);
  EXPECT_EQ(c.timing.totalSteps(), 100);
  EXPECT_TRUE(c.canFlyOver(c.obstacles[0]));
  EXPECT_FALSE(c.canFlyOver(c.obstacles[1]));  // top at the ceiling
}

TEST(CourseReader, DefaultsApplyToOptionalKeys) {
  json j = baseCourse();
  j.erase("vehicle");
  j.erase("true_vehicle");
  j.erase("min_gap");
  j["timing"].erase("sample_time");
  j["timing"].erase("hold_time");
  j["start"].erase("velocity");
  j["box"].erase("rotation_deg");
  j["obstacles"][0].erase("yaw_deg");
  const Course c = parseCourse(j.dump());
  EXPECT_EQ(c.vehicle.params, nominalParams());
  EXPECT_DOUBLE_EQ(c.vehicle.limits.total_thrust_max, 6.0);
  EXPECT_DOUBLE_EQ(c.timing.sample_time, 0.1);
  EXPECT_DOUBLE_EQ(c.timing.hold_time, 0.0);
  EXPECT_FALSE(c.has_true_vehicle);
  EXPECT_TRUE(c.minGapComputed());
  EXPECT_NEAR(c.minGap(), ellipseGap(c.obstacles[0], c.obstacles[1]), 1e-12);
}

TEST(CourseReader, RoundTripsThroughJson) {
  const json base = baseCourse();
  const Course c = parseCourse(base.dump());
  // Every value of the original file comes back from courseToJson (which adds the defaults).
  const json written = courseToJson(c).flatten();
  const json original = base.flatten();
  for (const auto& [key, value] : original.items()) {
    ASSERT_TRUE(written.contains(key)) << key;
    if (value.is_number())
      EXPECT_NEAR(written[key].get<double>(), value.get<double>(),
                  1e-12 * (1.0 + std::abs(value.get<double>())))
          << key;
    else
      EXPECT_EQ(written[key], value) << key;
  }
  // And reading what was written gives the same course.
  const Course d = parseCourse(courseToJson(c).dump());
  EXPECT_EQ(courseToJson(c), courseToJson(d));
  EXPECT_EQ(d.true_vehicle.params, c.true_vehicle.params);
  EXPECT_EQ(d.obstacles.size(), c.obstacles.size());
}

TEST(CourseReader, SyntaxErrorNamesLineAndColumn) {
  try {
    parseCourse("{\n  \"format\": \"quadnav-course/1\",\n  \"box\": [1, 2,\n}\n", "bad.json");
    FAIL() << "accepted";
  } catch (const CourseError& e) {
    ASSERT_EQ(e.problems().size(), 1u);
    EXPECT_NE(e.problems()[0].find("line 4, column 1"), std::string::npos) << e.problems()[0];
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos);
  }
}

TEST(CourseReader, ReportsEveryProblemAtOnce) {
  json j = baseCourse();
  j["target"]["tolerence"] = 0.1;
  j["obstacles"][1]["semi_axes"][1] = -0.2;
  j["timing"]["target_time"] = -1;
  try {
    parseCourse(j.dump());
    FAIL() << "accepted";
  } catch (const CourseError& e) {
    EXPECT_GE(e.problems().size(), 3u);
  }
}

TEST(CourseReader, MissingFileIsACourseError) {
  EXPECT_THROW(loadCourse("/nonexistent/course.json"), CourseError);
}

// One bad file per validation rule: a mutation of the valid example and the message expected.
struct BadCase {
  const char* name;
  std::function<void(json&)> mutate;
  const char* message;
};

std::ostream& operator<<(std::ostream& os, const BadCase& c) { return os << c.name; }

class BadCourse : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadCourse, IsRejectedWithAMessageNamingThePath) {
  json j = baseCourse();
  GetParam().mutate(j);
  try {
    parseCourse(j.dump());
    FAIL() << "accepted: " << j.dump();
  } catch (const CourseError& e) {
    bool found = false;
    std::string all;
    for (const auto& p : e.problems()) {
      found = found || p.find(GetParam().message) != std::string::npos;
      all += p + "\n";
    }
    EXPECT_TRUE(found) << "expected '" << GetParam().message << "' in:\n" << all;
  }
}

const BadCase kBadCases[] = {
    {"WrongFormat", [](json& j) { j["format"] = "quadnav-course/2"; },
     "format: must be \"quadnav-course/1\""},
    {"MissingFormat", [](json& j) { j.erase("format"); }, "format: missing required key"},
    {"TopLevelNotObject", [](json& j) { j = json::array(); }, "(top level): must be an object"},
    {"UnknownTopKey", [](json& j) { j["obstacle"] = json::array(); }, "obstacle: unknown key"},
    {"UnknownNestedKey", [](json& j) { j["target"]["tolerence"] = 0.1; },
     "target.tolerence: unknown key"},
    {"UnknownObstacleKey", [](json& j) { j["obstacles"][0]["height"] = 1; },
     "obstacles[0].height: unknown key"},
    {"UnknownVehicleKey", [](json& j) { j["vehicle"]["Mass"] = 1; }, "vehicle.Mass: unknown key"},
    {"MissingBox", [](json& j) { j.erase("box"); }, "box: missing required key"},
    {"MissingTargetTolerance", [](json& j) { j["target"].erase("tolerance"); },
     "target.tolerance: missing required key"},
    {"NotANumber", [](json& j) { j["box"]["size"][1] = "6"; },
     "box.size[1]: must be a number, got string"},
    {"NullNumber", [](json& j) { j["min_gap"] = nullptr; }, "min_gap: must be a number, got null"},
    {"ShortArray",
     [](json& j) {
       j["box"]["center"] = {1, 2};
     },
     "box.center: must be an array of 3 numbers, got an array of 2"},
    {"LongArray",
     [](json& j) {
       j["obstacles"][0]["center"] = {1, 2, 3};
     },
     "obstacles[0].center: must be an array of 2 numbers"},
    {"SizeZero", [](json& j) { j["box"]["size"][2] = 0.0; }, "box.size[2]: must be > 0, got 0"},
    {"ToleranceZero", [](json& j) { j["target"]["tolerance"] = 0.0; },
     "target.tolerance: must be > 0, got 0"},
    {"TargetTimeNegative", [](json& j) { j["timing"]["target_time"] = -1.0; },
     "timing.target_time: must be > 0, got -1"},
    {"HoldTimeNegative", [](json& j) { j["timing"]["hold_time"] = -0.5; },
     "timing.hold_time: must be >= 0, got -0.5"},
    {"SampleTimeZero", [](json& j) { j["timing"]["sample_time"] = 0.0; },
     "timing.sample_time: must be > 0, got 0"},
    {"SampleTimeAboveTargetTime", [](json& j) { j["timing"]["sample_time"] = 9.0; },
     "timing.sample_time: must be <= target_time"},
    {"TargetTimeNotMultiple", [](json& j) { j["timing"]["target_time"] = 8.05; },
     "timing.target_time: must be a multiple of sample_time"},
    {"HoldTimeNotMultiple", [](json& j) { j["timing"]["hold_time"] = 2.01; },
     "timing.hold_time: must be a multiple of sample_time"},
    {"SemiAxisNegative", [](json& j) { j["obstacles"][1]["semi_axes"][1] = -0.2; },
     "obstacles[1].semi_axes[1]: must be > 0, got -0.2"},
    {"ObstacleType", [](json& j) { j["obstacles"][0]["type"] = "box"; },
     "obstacles[0].type: must be \"elliptic_cylinder\""},
    {"ObstacleMissingTop", [](json& j) { j["obstacles"][0].erase("top_z"); },
     "obstacles[0].top_z: missing required key"},
    {"ObstaclesNotArray", [](json& j) { j["obstacles"] = json::object(); },
     "obstacles: must be an array"},
    {"MassZero", [](json& j) { j["vehicle"]["mass"] = 0.0; }, "vehicle.mass: must be > 0, got 0"},
    {"InertiaNegative", [](json& j) { j["vehicle"]["inertia"][1] = -1e-4; },
     "vehicle.inertia[1]: must be > 0"},
    {"DragNegative", [](json& j) { j["vehicle"]["drag"] = -0.1; },
     "vehicle.drag: must be >= 0, got -0.1"},
    {"ThrustMinNegative", [](json& j) { j["vehicle"]["thrust_min"] = -0.1; },
     "vehicle.thrust_min: must be >= 0"},
    {"ThrustMaxBelowMin",
     [](json& j) {
       j["vehicle"]["thrust_min"] = 1.0;
       j["vehicle"]["thrust_max"] = 0.9;
     },
     "vehicle.thrust_max: must be > thrust_min"},
    {"CannotHover", [](json& j) { j["vehicle"]["thrust_max"] = 0.45; }, "vehicle: cannot hover"},
    {"TrueVehicleCannotHover", [](json& j) { j["true_vehicle"]["mass"] = 1.0; },
     "true_vehicle: cannot hover"},
    {"TrueVehicleGravity", [](json& j) { j["true_vehicle"]["gravity"] = 0.0; },
     "true_vehicle.gravity: must be > 0"},
    {"RadiusNegative", [](json& j) { j["vehicle"]["radius"] = -0.1; },
     "vehicle.radius: must be >= 0"},
    {"MinGapNegative", [](json& j) { j["min_gap"] = -0.3; }, "min_gap: must be >= 0"},
    {"StartOutsideBox",
     [](json& j) {
       j["start"]["position"] = {-0.5, 3.0, -1.0};
     },
     "start.position: outside the box (by 0.5 m)"},
    {"TargetOutsideBox",
     [](json& j) {
       j["target"]["position"] = {9.5, 3.0, 0.5};
     },
     "target.position: outside the box"},
    {"StartInsideObstacle",
     [](json& j) {
       j["start"]["position"] = {2.5, 2.8, -1.0};
     },
     "start.position: inside obstacles[0]"},
    {"TargetInsideObstacle",
     [](json& j) {
       j["target"]["position"] = {6.0, 4.0, -3.5};
     },
     "target.position: inside obstacles[1]"},
    {"NameNotString", [](json& j) { j["name"] = 3; }, "name: must be a string"},
    {"StartPitchAt90Degrees",
     [](json& j) {
       j["start"]["attitude_deg"] = {0, -90, 0};
     },
     "start.attitude_deg[1]: pitch -90 deg is not strictly between -90 and 90"},
};

INSTANTIATE_TEST_SUITE_P(EveryRule, BadCourse, ::testing::ValuesIn(kBadCases),
                         [](const ::testing::TestParamInfo<BadCase>& p) {
                           return std::string(p.param.name);
                         });

TEST(CourseReader, DuplicateKeyIsRejected) {
  std::string text = baseCourse().dump();
  text.insert(text.find("\"target\":{") + 10, "\"tolerance\":0.5,");
  try {
    parseCourse(text);
    FAIL() << "accepted";
  } catch (const CourseError& e) {
    EXPECT_NE(e.problems()[0].find("tolerance: duplicate key"), std::string::npos)
        << e.problems()[0];
  }
}

TEST(CourseReader, NumberOutOfRangeIsRejected) {
  std::string text = baseCourse().dump();
  const auto at = text.find("\"tolerance\":0.1");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 15, "\"tolerance\":1e400");
  EXPECT_THROW(parseCourse(text), CourseError);
}

TEST(CourseReader, StartExactlyAtAnObstacleTopIsFree) {
  // Exactly at the top of an obstacle is free (z ≤ top_z).
  json j = baseCourse();
  j["start"]["position"] = {2.5, 2.8, -3.0};
  EXPECT_NO_THROW(parseCourse(j.dump()));
}

TEST(CourseReader, EveryBundledCourseIsValid) {
  for (const char* name : {"default", "rotated", "flyover", "narrow10", "maze"}) {
    const std::string path = std::string(QUADNAV_SOURCE_DIR) + "/courses/" + name + ".json";
    EXPECT_NO_THROW(loadCourse(path)) << path;
  }
}

}  // namespace
}  // namespace quadnav
