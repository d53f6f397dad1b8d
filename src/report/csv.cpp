#include "quadnav/report/csv.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <stdexcept>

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

namespace {

std::vector<std::string> splitCells(const std::string& line) {
  std::vector<std::string> cells;
  std::string::size_type start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    cells.push_back(line.substr(start, comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return cells;
}

}  // namespace

CsvTable CsvTable::parse(const std::string& text, const std::string& source) {
  CsvTable t;
  t.source_ = source;
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line) || line.empty())
    throw std::runtime_error(source + ": empty file (expected a header line)");
  if (line.back() == '\r') line.pop_back();
  const auto header = splitCells(line);
  for (std::size_t i = 0; i < header.size(); ++i)
    if (!t.index_.emplace(header[i], i).second)
      throw std::runtime_error(source + ":1: duplicate column '" + header[i] + "'");
  for (int n = 2; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    auto cells = splitCells(line);
    if (cells.size() != header.size())
      throw std::runtime_error(source + ":" + std::to_string(n) + ": " +
                               std::to_string(cells.size()) + " cells, the header has " +
                               std::to_string(header.size()));
    t.rows_.push_back(std::move(cells));
    t.lines_.push_back(n);
  }
  return t;
}

std::size_t CsvTable::column(const std::string& name) const {
  const auto it = index_.find(name);
  if (it == index_.end()) throw std::runtime_error(source_ + ": no column '" + name + "'");
  return it->second;
}

std::vector<double> CsvTable::numbers(const std::string& name) const {
  const std::size_t c = column(name);
  std::vector<double> v;
  v.reserve(rows_.size());
  for (std::size_t r = 0; r < rows_.size(); ++r) {
    const std::string& cell = rows_[r][c];
    char* end = nullptr;
    const double x = std::strtod(cell.c_str(), &end);
    if (cell.empty() || *end != '\0')
      throw std::runtime_error(source_ + ":" + std::to_string(lines_[r]) + ": column '" + name +
                               "' is not a number: '" + cell + "'");
    v.push_back(x);
  }
  return v;
}

std::vector<std::string> CsvTable::text(const std::string& name) const {
  const std::size_t c = column(name);
  std::vector<std::string> v;
  v.reserve(rows_.size());
  for (const auto& row : rows_) v.push_back(row[c]);
  return v;
}

}  // namespace quadnav
