#include "validators.hpp"

#include <cmath>
#include <sstream>

namespace quadnav::app {

namespace {
// A finite number, the whole text, for which `ok` holds.
template <class Ok>
CLI::Validator numberCheck(const std::string& what, Ok ok) {
  return CLI::Validator(
      [what, ok](std::string& text) -> std::string {
        try {
          std::size_t used = 0;
          const double v = std::stod(text, &used);
          if (used == text.size() && std::isfinite(v) && ok(v)) return "";
        } catch (const std::exception&) {
        }
        return "must be a number " + what + ", got " + text;
      },
      what);
}
}  // namespace

CLI::Validator positive() {
  return numberCheck("> 0", [](double v) { return v > 0.0; });
}
CLI::Validator nonNegative() {
  return numberCheck(">= 0", [](double v) { return v >= 0.0; });
}
CLI::Validator between(double lo, double hi) {
  std::ostringstream what;
  what << "in [" << lo << ", " << hi << "]";
  return numberCheck(what.str(), [lo, hi](double v) { return v >= lo && v <= hi; });
}

}  // namespace quadnav::app
