#pragma once
// Random valid `quadnav-course/1` courses for batch verification.
#include <cstdint>

#include "quadnav/course/course.hpp"

namespace quadnav {

struct GeneratorOptions {
  int obstacles = 5;              ///< exact number of obstacles
  bool rotate_box = false;        ///< random yaw (any) and roll/pitch (±10°) of the box
  double min_gap = 0.3;           ///< d_min the course promises (obstacles are spaced by it)
  double flyable_fraction = 0.4;  ///< share of obstacles low enough to be flown over
  double speed = 1.0;             ///< target time = straight distance / speed + 2 s, rounded up
};

/// A valid course from `seed` (deterministic): box 8–12 × 5–8 × 3–5 m, start near one end and
/// target near the other, `obstacles` elliptic cylinders (semi-axes 0.25–0.9 m, any yaw; some can
/// be flown over, the others reach above the ceiling) spaced by at least min_gap and kept 0.5 m
/// from start and target. Fewer obstacles are placed when no spot is found after many tries.
/// Whether A* finds a path is not checked here.
Course generateCourse(std::uint64_t seed, const GeneratorOptions& options);

/// A 64-bit seed derived from (seed, index, stream) by SplitMix64: independent streams per run.
std::uint64_t deriveSeed(std::uint64_t seed, std::uint64_t index, std::uint64_t stream);

}  // namespace quadnav
