#include <gtest/gtest.h>

#include "quadnav/common/log.hpp"

namespace quadnav {
namespace {

TEST(Log, ParsesTheFourLevelsAndNothingElse) {
  log::Level l = log::Level::kError;
  for (const auto& [text, want] : {std::pair{"error", log::Level::kError},
                                   {"warning", log::Level::kWarning},
                                   {"info", log::Level::kInfo},
                                   {"debug", log::Level::kDebug}}) {
    ASSERT_TRUE(log::parseLevel(text, l)) << text;
    EXPECT_EQ(l, want) << text;
  }
  l = log::Level::kInfo;
  for (const char* bad : {"", "Debug", "warn", "debug "}) {
    EXPECT_FALSE(log::parseLevel(bad, l)) << bad;
    EXPECT_EQ(l, log::Level::kInfo) << "unchanged after " << bad;
  }
}

TEST(Log, ALevelEnablesItselfAndTheMoreSevereOnes) {
  const log::Level before = log::level();
  log::setLevel(log::Level::kWarning);
  EXPECT_TRUE(log::enabled(log::Level::kError));
  EXPECT_TRUE(log::enabled(log::Level::kWarning));
  EXPECT_FALSE(log::enabled(log::Level::kInfo));
  testing::internal::CaptureStderr();
  log::info("hidden");
  log::warning("shown");
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "[warning] shown\n");
  log::setLevel(before);
}

}  // namespace
}  // namespace quadnav
