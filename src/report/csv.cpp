#include "quadnav/report/csv.hpp"

#include <algorithm>
#include <limits>

#include "quadnav/report/files.hpp"

namespace quadnav {

std::string stateInputCsv(const std::vector<double>& t, const std::vector<State>& x,
                          const std::vector<Input>& u) {
  std::string s = "t";
  for (const auto& n : kStateNames) s += "," + std::string(n);
  s += ",u1,u2,u3,u4\n";
  for (std::size_t i = 0; i < x.size(); ++i) {
    s += formatNumber(t[i]);
    for (int j = 0; j < kNx; ++j) s += "," + formatNumber(x[i][j]);
    const Input& ui = u.empty() ? Input::Constant(std::numeric_limits<double>::quiet_NaN())
                                : u[std::min(i, u.size() - 1)];
    for (int j = 0; j < kNu; ++j) s += "," + formatNumber(ui[j]);
    s += "\n";
  }
  return s;
}

std::string pointsCsv(const std::vector<Eigen::Vector3d>& points) {
  std::string s = "x,y,z\n";
  for (const auto& p : points)
    s += formatNumber(p[0]) + "," + formatNumber(p[1]) + "," + formatNumber(p[2]) + "\n";
  return s;
}

}  // namespace quadnav
