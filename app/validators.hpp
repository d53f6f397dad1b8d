#pragma once
// Option checks whose messages say what is wrong in words ("must be > 0, got -1"), not as
// CLI11's numeric ranges.
#include <CLI/CLI.hpp>
#include <string>

namespace quadnav::app {

/// A number > 0.
CLI::Validator positive();
/// A number ≥ 0.
CLI::Validator nonNegative();
/// A number in [lo, hi] (NaN is not: CLI11's Range lets it through).
CLI::Validator between(double lo, double hi);

}  // namespace quadnav::app
