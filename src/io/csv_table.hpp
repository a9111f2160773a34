// SPDX-License-Identifier: Apache-2.0
// A CSV file with a header row, read whole: cells by row and column name, numbers on demand,
// errors naming the file, the line and the column.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace pdem {

class CsvTable {
 public:
  // Throws std::runtime_error naming the file (and line) when it cannot be read or is ragged.
  explicit CsvTable(const std::filesystem::path& file);

  std::size_t rows() const { return cells_.size(); }
  const std::vector<std::string>& header() const { return header_; }
  bool has(const std::string& column) const;
  // Column index; throws naming the file when the column is missing.
  std::size_t column(const std::string& name) const;
  const std::string& text(std::size_t row, std::size_t col) const { return cells_[row][col]; }
  // The cell as a number; throws naming file, line and column when it is not one.
  double number(std::size_t row, std::size_t col) const;

 private:
  std::filesystem::path file_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> cells_;
  std::vector<int> lines_;  // source line of each row
};

}  // namespace pdem
