// Inputs that once broke (or probe) the fuzz targets, replayed through the same bodies on every
// test run: tests/regressions/course/* through the course reader, tests/regressions/planner/* and
// every bundled course through both. A broken promise aborts the test binary.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "fuzz/fuzz_inputs.hpp"

namespace quadnav {
namespace {

std::vector<std::filesystem::path> filesIn(const std::string& dir) {
  std::vector<std::filesystem::path> v;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.is_regular_file()) v.push_back(e.path());
  std::sort(v.begin(), v.end());
  return v;
}

std::string bytesOf(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void replay(const std::string& dir, bool planner) {
  const auto files = filesIn(dir);
  ASSERT_FALSE(files.empty()) << dir;
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    const std::string b = bytesOf(f);
    const auto* d = reinterpret_cast<const std::uint8_t*>(b.data());
    fuzz::courseParserInput(d, b.size());
    if (planner) fuzz::plannerInput(d, b.size());
  }
}

const std::string kDir = std::string(QUADNAV_SOURCE_DIR) + "/tests/regressions/";

TEST(FuzzRegressions, CourseReaderInputs) { replay(kDir + "course", false); }
TEST(FuzzRegressions, PlannerInputs) { replay(kDir + "planner", true); }
TEST(FuzzRegressions, BundledCoursesThroughBothTargets) {
  replay(std::string(QUADNAV_SOURCE_DIR) + "/courses", true);
}

}  // namespace
}  // namespace quadnav
