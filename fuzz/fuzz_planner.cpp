// libFuzzer target: occupancy grid + A* + shortcut on every course that parses.
#include "fuzz_inputs.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  quadnav::fuzz::plannerInput(data, size);
  return 0;
}
