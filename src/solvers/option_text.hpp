#pragma once
// "key=value" solver options (--riccati, --sqp): split and read, each message naming the flag,
// the key and the value (private to src/solvers/).
#include <cmath>
#include <stdexcept>
#include <string>

namespace quadnav::option_text {

struct KeyValue {
  std::string key, value;
};

inline KeyValue split(const std::string& flag, const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw std::invalid_argument(flag + " " + text + ": expected key=value");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

/// The value as a finite number > 0 (or ≥ 0 when not `positive`).
inline double number(const std::string& flag, const KeyValue& kv, bool positive) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(kv.value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != kv.value.size() || !std::isfinite(v) || (positive ? v <= 0.0 : v < 0.0))
    throw std::invalid_argument(flag + " " + kv.key + "=" + kv.value + ": must be a number " +
                                (positive ? "> 0" : ">= 0"));
  return v;
}

/// The value as a whole number ≥ `least` (0 or 1) and at most 10⁶.
inline int wholeNumber(const std::string& flag, const KeyValue& kv, int least) {
  const double v = number(flag, kv, least > 0);
  if (v != std::floor(v) || v > 1e6)
    throw std::invalid_argument(flag + " " + kv.key + "=" + kv.value +
                                ": must be a whole number >= " + std::to_string(least));
  return static_cast<int>(v);
}

}  // namespace quadnav::option_text
