#pragma once
// CSV tables of spec/outputs.md.
#include <map>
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

/// A CSV file read back: its header and rows of text cells (spec/outputs.md files).
class CsvTable {
 public:
  /// Parses CSV text with one header line; `source` names it in errors. Throws std::runtime_error
  /// naming the source and line when a row has the wrong number of cells.
  static CsvTable parse(const std::string& text, const std::string& source);
  std::size_t rows() const { return rows_.size(); }
  bool has(const std::string& column) const { return index_.count(column) > 0; }
  /// A column as numbers ("nan", "inf" accepted). Throws naming source, column and line when the
  /// column is missing or a cell is not a number.
  std::vector<double> numbers(const std::string& column) const;
  /// A column as text. Throws when the column is missing.
  std::vector<std::string> text(const std::string& column) const;

 private:
  std::size_t column(const std::string& name) const;
  std::string source_;
  std::map<std::string, std::size_t> index_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<int> lines_;  // line number of each row in the file
};

}  // namespace quadnav
