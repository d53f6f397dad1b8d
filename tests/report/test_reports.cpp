// Reports: CSV read-back, the page's script safety, flight and batch report data.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "quadnav/course/course_reader.hpp"
#include "quadnav/course/trajectory_check.hpp"
#include "quadnav/report/batch_report.hpp"
#include "quadnav/report/csv.hpp"
#include "quadnav/report/files.hpp"
#include "quadnav/report/flight_report.hpp"
#include "quadnav/report/html_page.hpp"

namespace quadnav {
namespace {

using nlohmann::json;

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(CsvTable, ReadsColumnsByName) {
  const auto t = CsvTable::parse("t,x,s\n0,1.5,ok\n0.1,nan,fail\n", "f.csv");
  ASSERT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.numbers("x")[0], 1.5);
  EXPECT_TRUE(std::isnan(t.numbers("x")[1]));
  EXPECT_EQ(t.text("s")[1], "fail");
  EXPECT_TRUE(t.has("t"));
  EXPECT_FALSE(t.has("y"));
}

TEST(CsvTable, NamesFileLineAndColumnInErrors) {
  EXPECT_NE(errorOf([] { CsvTable::parse("a,b\n1,2\n3\n", "f.csv"); }).find("f.csv:3: 1 cells"),
            std::string::npos);
  const auto t = CsvTable::parse("a,b\n1,2\n1,x\n", "f.csv");
  EXPECT_NE(errorOf([&] { t.numbers("b"); }).find("f.csv:3: column 'b' is not a number: 'x'"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { t.numbers("c"); }).find("no column 'c'"), std::string::npos);
  EXPECT_NE(errorOf([] { CsvTable::parse("", "e.csv"); }).find("e.csv: empty"), std::string::npos);
}

TEST(HtmlPage, NoDataOrAssetCanCloseTheScriptElement) {
  ReportAssets a{"var p = '</SCRIPT>';", "var r = 1;", "body{}"};
  const std::string page =
      htmlPage("a <b> & c", json{{"name", "</script><script>alert(1)</script>"}}, a);
  // The three script elements of the page are the only places where "</script>" occurs.
  std::size_t n = 0;
  for (std::size_t i = 0; (i = page.find("</script>", i)) != std::string::npos; ++i) ++n;
  EXPECT_EQ(n, 3u);
  EXPECT_EQ(page.find("alert(1)</"), std::string::npos);
  EXPECT_NE(page.find("<title>a &lt;b&gt; &amp; c</title>"), std::string::npos);
  EXPECT_NE(page.find("'<\\/SCRIPT>'"), std::string::npos);
}

TEST(ReportAssets, FoundNextToTheBuild) {
  // The build stages them in build/share/quadnav (the tests run from build/tests).
  const ReportAssets a = loadReportAssets();
  EXPECT_GT(a.plotly_js.size(), 1000000u);
  EXPECT_NE(a.report_js.find("QUADNAV_DATA"), std::string::npos);
}

class FlightReportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (std::filesystem::temp_directory_path() /
            ("quadnav_report_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
             "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name()))
               .string();
    ensureDirectory(dir_);
    course_ = loadCourse(std::string(QUADNAV_SOURCE_DIR) + "/courses/default.json");
    // Two plant samples: the start and a point 0.2 m from the first obstacle's side.
    State a = course_.start.state(), b = a;
    const auto& o = course_.obstacles[0];
    b.head<2>() = o.center + Eigen::Vector2d(std::cos(o.yaw_rad), std::sin(o.yaw_rad)) *
                                 (o.semi_axes[0] + 0.2);
    b[2] = -1.0;
    pos_ = {a.head<3>(), b.head<3>()};
    const Input u = Input::Constant(0.5);
    writeFileAtomic(dir_ + "/plant.csv", stateInputCsv({0.0, 0.01}, {a, b}, {u, u}));
    std::string steps = "t,u1,u2,u3,u4,status,iterations,solve_time_s,step_time_s,fallback";
    for (const auto& n : kParamNames) steps += ",th_" + std::string(n) + ",sd_" + std::string(n);
    steps += "\n0,0.5,0.5,0.5,0.5,solved,12,0.02,0.021,0";
    for (int i = 0; i < kNtheta; ++i)
      steps += "," + formatNumber(course_.vehicle.params[i]) + ",0.1";
    writeFileAtomic(dir_ + "/steps.csv", steps + "\n");
    writeFileAtomic(dir_ + "/path.csv", pointsCsv({pos_[0], course_.target.position}));
    writeFileAtomic(dir_ + "/plan0.csv", stateInputCsv({0.0, 0.1}, {a, b}, {u}));
    writeFileAtomic(dir_ + "/course.json", courseToJson(course_).dump());
    writeFileAtomic(dir_ + "/summary.json", R"({"success": false, "failures": ["x"]})");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir_;
  Course course_;
  std::vector<Eigen::Vector3d> pos_;
};

TEST_F(FlightReportTest, DataCarriesGeometryAndIndependentClearances) {
  const json d = flightReportData(readFlightLogs(dir_));
  EXPECT_EQ(d["kind"], "flight");
  EXPECT_EQ(d["course"]["box"]["edges"].size(), 12u);
  ASSERT_EQ(d["course"]["obstacles"].size(), course_.obstacles.size());
  const double rho = course_.inflation();
  EXPECT_DOUBLE_EQ(d["course"]["obstacles"][0]["inflated"]["semi_axes"][0].get<double>(),
                   course_.obstacles[0].semi_axes[0] + rho);
  // Clearances agree with the dense trajectory checker sample by sample.
  for (std::size_t k = 0; k < pos_.size(); ++k) {
    const auto rep = checkTrajectory(course_, {0.0}, {pos_[k]}, course_.true_vehicle.limits.radius);
    EXPECT_NEAR(d["flight"]["clearance_obstacles"][k].get<double>(), rep.min_obstacle_clearance,
                1e-9);
    EXPECT_NEAR(d["flight"]["clearance_walls"][k].get<double>(), rep.min_wall_clearance, 1e-9);
  }
  // Sample 1 was placed 0.2 m outside the first obstacle's side (the nearest obstacle there).
  EXPECT_NEAR(d["flight"]["clearance_obstacles"][1].get<double>(),
              0.2 - course_.true_vehicle.limits.radius, 1e-9);
  EXPECT_DOUBLE_EQ(d["flight"]["total_thrust"][0].get<double>(), 2.0);
  // The conditions (rotors, wind) stayed nominal in this flight: only the physical ones show.
  EXPECT_EQ(d["steps"]["params"].size(), static_cast<std::size_t>(kNphysical));
  EXPECT_DOUBLE_EQ(d["steps"]["params"][0]["sd"][0].get<double>(), 0.1);
}

// The steps whose warm start was given up are passed to the page when the log marks them; a log
// from before the column still reads.
TEST_F(FlightReportTest, DataCarriesTheColdRestartsWhenTheLogHasThem) {
  EXPECT_FALSE(flightReportData(readFlightLogs(dir_))["steps"].contains("cold_restart"));
  // The fixture's log (a header and one step) with the column appended.
  std::string steps = readFileText(dir_ + "/steps.csv");
  steps.insert(steps.find('\n'), ",cold_restart");
  writeFileAtomic(dir_ + "/steps.csv", steps.insert(steps.size() - 1, ",1"));
  const json d = flightReportData(readFlightLogs(dir_));
  ASSERT_EQ(d["steps"]["cold_restart"].size(), 1u);
  EXPECT_DOUBLE_EQ(d["steps"]["cold_restart"][0].get<double>(), 1.0);
}

TEST_F(FlightReportTest, OverviewIsOneSvgWithEveryObstacle) {
  const std::string svg = overviewSvg(readFlightLogs(dir_));
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  auto count = [&](const std::string& s) {
    std::size_t n = 0;
    for (std::size_t i = 0; (i = svg.find(s, i)) != std::string::npos; ++i) ++n;
    return n;
  };
  // Each obstacle filled in both views (light when it can be flown over), start and target dots.
  EXPECT_EQ(count("fill=\"#8a8a8a\"") + count("fill=\"#c8c8c8\""), 2 * course_.obstacles.size());
  EXPECT_EQ(count("<circle"), 4u);
}

TEST_F(FlightReportTest, MissingOrBrokenLogsAreNamed) {
  std::filesystem::remove(dir_ + "/steps.csv");
  EXPECT_NE(errorOf([&] { readFlightLogs(dir_); }).find("steps.csv: cannot open"),
            std::string::npos);
  writeFileAtomic(dir_ + "/steps.csv", "t\n0\n");
  EXPECT_NE(errorOf([&] { flightReportData(readFlightLogs(dir_)); }).find("no column 'u1'"),
            std::string::npos);
  writeFileAtomic(dir_ + "/summary.json", "{");
  EXPECT_NE(errorOf([&] { readFlightLogs(dir_); }).find("summary.json: not JSON"),
            std::string::npos);
}

TEST(BatchReport, CountsRatesAndReasons) {
  const std::vector<json> lines = {
      {{"run", 0},
       {"feasible", true},
       {"success", true},
       {"obstacles", 2},
       {"perturbation_size", 0.1},
       {"compute", {{"total_s", 1.0}}},
       {"step_times_s", {0.01}}},
      {{"run", 1},
       {"feasible", true},
       {"success", false},
       {"obstacles", 2},
       {"failures", {"collision with obstacles[1] at t = 2 s", "target window missed at 9 s"}},
       {"replay", "quadnav fly x"}},
      {{"run", 2},
       {"feasible", false},
       {"success", false},
       {"obstacles", 5},
       {"failures", {"infeasible: no path"}}}};
  const json d = batchReportData(lines);
  EXPECT_EQ(d["totals"]["runs"], 3);
  EXPECT_EQ(d["totals"]["feasible"], 2);
  EXPECT_EQ(d["totals"]["success"], 1);
  EXPECT_EQ(d["reasons"]["collision"], json::array({1}));
  EXPECT_EQ(d["reasons"]["target window missed"], json::array({1}));
  EXPECT_EQ(d["reasons"]["infeasible (not counted)"], json::array({2}));
  ASSERT_EQ(d["by_obstacles"].size(), 1u);  // infeasible runs are not in the rates
  EXPECT_EQ(d["by_obstacles"][0]["feasible"], 2);
  EXPECT_EQ(d["runs"][1]["replay"], "quadnav fly x");
  ASSERT_EQ(d["by_setting"].size(), 1u);  // lines without batch settings
  EXPECT_EQ(d["by_setting"][0]["setting"], "nominal");
}

// Merged batches of one fault at two strengths: one rate per strength.
TEST(BatchReport, RatesPerFaultStrength) {
  auto line = [](double wind, bool success) {
    return json{
        {"feasible", true},
        {"success", success},
        {"obstacles", 3},
        {"batch",
         {{"perturb", 0.2},
          {"faults",
           {{"rotor_fault", nullptr}, {"wind_mps", wind}, {"outliers", 0.0}, {"dropout", 0.0}}},
          {"estimate", "wind"}}}};
  };
  const json d = batchReportData({line(3, true), line(3, true), line(6, false), line(6, true)});
  ASSERT_EQ(d["by_setting"].size(), 2u);
  EXPECT_EQ(d["by_setting"][0]["setting"], "perturb 0.2, wind 3, estimate wind");
  EXPECT_EQ(d["by_setting"][0]["success"], 2);
  EXPECT_EQ(d["by_setting"][1]["setting"], "perturb 0.2, wind 6, estimate wind");
  EXPECT_DOUBLE_EQ(d["by_setting"][1]["rate"].get<double>(), 0.5);
  json rotor = {{"faults", {{"rotor_fault", "2:0.8@3.0"}}}};
  EXPECT_EQ(settingLabel(rotor), "rotor 2:0.8@3.0");
  EXPECT_EQ(settingLabel(json::object()), "nominal");
}

TEST(BatchReport, WilsonIntervalMatchesTheTextbook) {
  const auto [lo, hi] = wilsonInterval(200, 200);  // 95 %: [0.9812, 1]
  EXPECT_NEAR(lo, 0.98116, 1e-5);
  EXPECT_DOUBLE_EQ(hi, 1.0);
  const auto [l2, h2] = wilsonInterval(5, 10);  // symmetric about 0.5: 0.2366 – 0.7634
  EXPECT_NEAR(l2, 0.2366, 1e-4);
  EXPECT_NEAR(h2, 0.7634, 1e-4);
  EXPECT_EQ(failureReason("left the box at t = 1 s"), "left the box");
}

}  // namespace
}  // namespace quadnav
