// Numeric CSV tables: one header row of column names, then rows of finite numbers.
//
// Contract: write_csv writes atomically with 9 significant digits (17 with exact = true, so a
// double survives a round trip). read_csv accepts a header or none, and throws InputError
// naming the file and line for a ragged row, a non-numeric or non-finite value, or no rows.
#pragma once
#include <Eigen/Core>
#include <filesystem>
#include <initializer_list>
#include <memory>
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

// The same a row at a time, for tables too long to hold: rows go to a temporary file that
// commit() renames over `path` (nothing is left at `path` if commit() is not reached). The
// bytes equal write_csv's for the same rows. InputError naming `path` when it cannot write.
class CsvWriter {
 public:
  CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& header, bool exact = false);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  // One row of `header.size()` values (std::invalid_argument for another count).
  void row(const double* values, std::size_t count);
  void row(std::initializer_list<double> values) { row(values.begin(), values.size()); }
  void commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};
CsvTable read_csv(const std::filesystem::path& path);

// "prefix0", "prefix1", ...
std::vector<std::string> numbered_columns(const std::string& prefix, Eigen::Index count);

}  // namespace talkhead
