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

}  // namespace quadnav::app
