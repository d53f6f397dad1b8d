#include "quadnav/common/log.hpp"

#include <atomic>
#include <cstdio>

namespace quadnav::log {

namespace {
std::atomic<int> g_level{static_cast<int>(Level::kWarning)};
const char* const kNames[] = {"error", "warning", "info", "debug"};
}  // namespace

void setLevel(Level l) { g_level = static_cast<int>(l); }
Level level() { return static_cast<Level>(g_level.load()); }

bool parseLevel(std::string_view text, Level& out) {
  for (int i = 0; i < 4; ++i)
    if (text == kNames[i]) {
      out = static_cast<Level>(i);
      return true;
    }
  return false;
}

void write(Level l, const std::string& message) {
  if (!enabled(l)) return;
  std::fprintf(stderr, "[%s] %s\n", kNames[static_cast<int>(l)], message.c_str());
}

}  // namespace quadnav::log
