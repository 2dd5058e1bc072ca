// Numeric CSV tables: one header row of column names, then rows of finite numbers.
//
// Contract: write_csv writes atomically with 9 significant digits (17 with exact = true, so a
// double survives a round trip). read_csv accepts a header or none, and throws InputError
// naming the file and line for a ragged row, a non-numeric or non-finite value, or no rows.
#pragma once
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace talkhead {

struct CsvTable {
  std::vector<std::string> header;  // empty if the file had none
  Eigen::MatrixXd values;
  // Index of a named column, or -1.
  int column(const std::string& name) const;
};

void write_csv(const std::filesystem::path& path, const std::vector<std::string>& header,
               const Eigen::MatrixXd& values, bool exact = false);
CsvTable read_csv(const std::filesystem::path& path);

// "prefix0", "prefix1", ...
std::vector<std::string> numbered_columns(const std::string& prefix, Eigen::Index count);

}  // namespace talkhead
