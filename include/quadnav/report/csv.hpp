#pragma once
// CSV tables of spec/outputs.md.
#include <string>
#include <vector>

#include "quadnav/model/parameters.hpp"

namespace quadnav {

/// Header "t,px,...,r,u1,u2,u3,u4" then one row per sample; u[i] is the input applied on the
/// interval starting at t[i]; where u has one entry fewer than x, the last row repeats the
/// previous input (spec/outputs.md).
std::string stateInputCsv(const std::vector<double>& t, const std::vector<State>& x,
                          const std::vector<Input>& u);

/// Header "x,y,z" then one row per point (spec/outputs.md, `quadnav plan`).
std::string pointsCsv(const std::vector<Eigen::Vector3d>& points);

}  // namespace quadnav
