#include "validators.hpp"

#include <cmath>

namespace quadnav::app {

namespace {
CLI::Validator numberCheck(const std::string& what, bool strict) {
  return CLI::Validator(
      [what, strict](std::string& text) -> std::string {
        try {
          std::size_t used = 0;
          const double v = std::stod(text, &used);
          if (used == text.size() && std::isfinite(v) && (strict ? v > 0.0 : v >= 0.0)) return "";
        } catch (const std::exception&) {
        }
        return "must be a number " + what + ", got " + text;
      },
      strict ? "> 0" : ">= 0");
}
}  // namespace

CLI::Validator positive() { return numberCheck("> 0", true); }
CLI::Validator nonNegative() { return numberCheck(">= 0", false); }

}  // namespace quadnav::app
