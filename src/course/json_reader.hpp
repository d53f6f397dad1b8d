#pragma once
// Reading a JSON document while collecting every problem, each named by its JSON path (private
// to src/course/: the course reader's tools).
#include <Eigen/Core>
#include <charconv>
#include <cmath>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

namespace quadnav::course_json {

using nlohmann::json;

/// The shortest decimal text that reads back as v (for messages naming a value).
inline std::string shortestText(double v) {
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

// Walks the JSON document and collects every problem, each named by its JSON path.
class Reader {
 public:
  std::vector<std::string> problems;

  void problem(const std::string& path, const std::string& what) {
    problems.push_back(path + ": " + what);
  }

  // Checks j is an object whose keys are all in `allowed`, and that the `required` ones exist.
  bool object(const json& j, const std::string& path, std::initializer_list<const char*> allowed,
              std::initializer_list<const char*> required) {
    if (!j.is_object()) {
      problem(path.empty() ? "(top level)" : path, "must be an object, got " + typeName(j));
      return false;
    }
    for (auto it = j.begin(); it != j.end(); ++it) {
      bool ok = false;
      for (const char* a : allowed) ok = ok || it.key() == a;
      if (!ok) problem(join(path, it.key()), "unknown key");
    }
    for (const char* r : required)
      if (!j.contains(r)) problem(join(path, r), "missing required key");
    return true;
  }

  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  static std::string typeName(const json& j) {
    return j.is_null() ? "null" : std::string(j.type_name());
  }

  bool number(const json& j, const std::string& path, double& out) {
    if (!j.is_number()) {
      problem(path, "must be a number, got " + typeName(j));
      return false;
    }
    out = j.get<double>();
    if (!std::isfinite(out)) {
      problem(path, "must be finite, got " + shortestText(out));
      return false;
    }
    return true;
  }

  template <int N>
  bool vector(const json& j, const std::string& path, Eigen::Matrix<double, N, 1>& out) {
    if (!j.is_array() || j.size() != N) {
      problem(path, "must be an array of " + std::to_string(N) + " numbers, got " +
                        (j.is_array() ? "an array of " + std::to_string(j.size()) : typeName(j)));
      return false;
    }
    bool ok = true;
    for (int i = 0; i < N; ++i)
      ok = number(j[i], path + "[" + std::to_string(i) + "]", out[i]) && ok;
    return ok;
  }

  // Optional member: read when present.
  bool optNumber(const json& obj, const char* key, const std::string& path, double& out) {
    return obj.contains(key) && number(obj[key], join(path, key), out);
  }
  template <int N>
  bool optVector(const json& obj, const char* key, const std::string& path,
                 Eigen::Matrix<double, N, 1>& out) {
    return obj.contains(key) && vector<N>(obj[key], join(path, key), out);
  }

  void positive(double v, const std::string& path) {
    if (!(v > 0.0)) problem(path, "must be > 0, got " + shortestText(v));
  }
  void nonNegative(double v, const std::string& path) {
    if (!(v >= 0.0)) problem(path, "must be >= 0, got " + shortestText(v));
  }
};

/// Flags duplicate keys in any object, which nlohmann::json would silently collapse.
struct DuplicateKeyFinder {
  struct Frame {
    bool is_array;
    std::set<std::string> keys;
  };
  std::vector<Frame> stack;
  std::vector<std::string> duplicates;
  bool operator()(int, json::parse_event_t ev, json& parsed) {
    switch (ev) {
      case json::parse_event_t::object_start:
        stack.push_back({false, {}});
        break;
      case json::parse_event_t::array_start:
        stack.push_back({true, {}});
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        if (!stack.empty()) stack.pop_back();
        break;
      case json::parse_event_t::key:
        if (!stack.empty() && !stack.back().keys.insert(parsed.get<std::string>()).second)
          duplicates.push_back(parsed.get<std::string>());
        break;
      default:
        break;
    }
    return true;
  }
};

/// Parses `text`, throwing CourseError(source, …) with nlohmann's message (line and column) on
/// a syntax error; duplicate keys go to `dups`.
json parseDocument(const std::string& text, const std::string& source, DuplicateKeyFinder& dups);

}  // namespace quadnav::course_json
