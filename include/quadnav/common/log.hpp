#pragma once
// Minimal leveled logging to stderr (the program sets the level from --log-level).
#include <string>
#include <string_view>

namespace quadnav::log {

enum class Level { kError = 0, kWarning = 1, kInfo = 2, kDebug = 3 };

void setLevel(Level level);
Level level();
/// Parses "error", "warning", "info" or "debug"; false for anything else.
bool parseLevel(std::string_view text, Level& out);
/// Writes "[level] message" to stderr when `level` is enabled.
void write(Level level, const std::string& message);
inline bool enabled(Level l) { return static_cast<int>(l) <= static_cast<int>(level()); }
inline void debug(const std::string& m) { write(Level::kDebug, m); }
inline void info(const std::string& m) { write(Level::kInfo, m); }
inline void warning(const std::string& m) { write(Level::kWarning, m); }

}  // namespace quadnav::log
