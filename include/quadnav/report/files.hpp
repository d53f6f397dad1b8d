#pragma once
// Output files written whole or not at all, and numbers printed to round-trip.
#include <string>

namespace quadnav {

/// Shortest decimal text that reads back to exactly v ("nan", "inf", "-inf" otherwise).
std::string formatNumber(double v);

/// Writes `content` to `path` through a temporary file in the same folder and a rename, so a
/// reader never sees a partial file. Throws std::runtime_error naming the path on failure.
void writeFileAtomic(const std::string& path, const std::string& content);

/// The whole content of the file at `path`; throws std::runtime_error "<path>: cannot open".
std::string readFileText(const std::string& path);

/// Creates the directory (and parents) if missing; throws std::runtime_error on failure.
void ensureDirectory(const std::string& path);

}  // namespace quadnav
