#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>
#include <map>
#include <string>

#include "app/process_pool.hpp"

namespace quadnav::app {
namespace {

std::map<int, ChildOutcome> runAll(const std::vector<int>& tasks, int jobs,
                                   const std::function<std::string(int)>& work) {
  std::map<int, ChildOutcome> out;
  runInChildren(tasks, jobs, work, [&](const ChildOutcome& c) {
    EXPECT_TRUE(out.emplace(c.task, c).second) << "task " << c.task << " reported twice";
  });
  return out;
}

TEST(ProcessPool, EveryTaskRunsOnceAndItsOutputComesBack) {
  std::vector<int> tasks;
  for (int i = 0; i < 9; ++i) tasks.push_back(3 * i);
  for (int jobs : {1, 2, 4}) {
    const auto out = runAll(tasks, jobs, [](int t) { return std::to_string(t * t); });
    ASSERT_EQ(out.size(), tasks.size()) << jobs << " jobs";
    for (int t : tasks) {
      EXPECT_EQ(out.at(t).output, std::to_string(t * t));
      EXPECT_TRUE(out.at(t).exited);
      EXPECT_EQ(out.at(t).exit_code, 0);
    }
  }
}

// More than a pipe holds (64 KiB): the parent reads while the children write, none blocks.
TEST(ProcessPool, LargeOutputsArriveWhole) {
  const auto out = runAll({0, 1, 2}, 3, [](int t) { return std::string(1 << 20, 'a' + t); });
  for (int t = 0; t < 3; ++t) EXPECT_EQ(out.at(t).output, std::string(1 << 20, 'a' + t));
}

TEST(ProcessPool, ACrashOrAnExitCodeEndsOneTaskOnly) {
  const auto out = runAll({0, 1, 2}, 2, [](int t) -> std::string {
    if (t == 1) std::raise(SIGABRT);
    if (t == 2) _exit(7);
    return "fine";
  });
  EXPECT_EQ(out.at(0).output, "fine");
  EXPECT_FALSE(out.at(1).exited);
  EXPECT_EQ(out.at(1).signal, SIGABRT);
  EXPECT_TRUE(out.at(1).output.empty());
  EXPECT_TRUE(out.at(2).exited);
  EXPECT_EQ(out.at(2).exit_code, 7);
}

TEST(ProcessPool, NoTasksIsNothingToDo) {
  EXPECT_TRUE(runAll({}, 2, [](int) { return std::string("x"); }).empty());
}

}  // namespace
}  // namespace quadnav::app
