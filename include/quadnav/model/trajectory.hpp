#pragma once
// A discrete trajectory on the shooting grid: states x_0..x_N and inputs u_0..u_{N-1}.
#include <vector>

#include "quadnav/model/parameters.hpp"

namespace quadnav {

struct Trajectory {
  double dt = 0.1;       ///< node spacing [s]
  std::vector<State> x;  ///< N+1 states
  std::vector<Input> u;  ///< N inputs; u[k] is held on [t_k, t_{k+1})
  int intervals() const { return static_cast<int>(u.size()); }
};

}  // namespace quadnav
