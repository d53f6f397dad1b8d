// libFuzzer target: the course reader and validator on arbitrary bytes.
#include "fuzz_inputs.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  quadnav::fuzz::courseParserInput(data, size);
  return 0;
}
