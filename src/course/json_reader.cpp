#include "json_reader.hpp"

#include "quadnav/course/course_reader.hpp"

namespace quadnav::course_json {

json parseDocument(const std::string& text, const std::string& source, DuplicateKeyFinder& dups) {
  try {
    return json::parse(text,
                       [&dups](int d, json::parse_event_t ev, json& p) { return dups(d, ev, p); });
  } catch (const json::parse_error& e) {
    // nlohmann's message reads "[json.exception.parse_error.101] parse error at line L, column C:
    // ..."
    std::string msg = e.what();
    const auto pos = msg.find("parse error");
    if (pos != std::string::npos) msg = msg.substr(pos);
    throw CourseError(source, {"JSON syntax error: " + msg});
  } catch (const json::exception& e) {
    // e.g. "[json.exception.out_of_range.406] number overflow parsing '1e400'"
    std::string msg = e.what();
    const auto pos = msg.find("] ");
    throw CourseError(source,
                      {"JSON error: " + (pos == std::string::npos ? msg : msg.substr(pos + 2))});
  }
}

}  // namespace quadnav::course_json
