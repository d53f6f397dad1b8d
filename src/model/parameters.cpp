#include "quadnav/model/parameters.hpp"

namespace quadnav {

Params nominalParams() {
  Params th;
  th << 0.19287118702847590, 0.1, 4.0465253903069717e-4, 4.9767611122166220e-4,
      6.9420576261914160e-4, 4.6227276221223010e-3, 1.0, 0.01, 9.81, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0,
      0.0;
  return th;
}

std::optional<int> paramIndex(std::string_view name) {
  for (int i = 0; i < kNtheta; ++i)
    if (kParamNames[i] == name) return i;
  return std::nullopt;
}

}  // namespace quadnav
