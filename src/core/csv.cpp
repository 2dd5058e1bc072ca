#include "core/csv.hpp"

#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/text.hpp"

namespace talkhead {

int CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  return -1;
}

std::vector<std::string> numbered_columns(const std::string& prefix, Eigen::Index count) {
  std::vector<std::string> out;
  for (Eigen::Index i = 0; i < count; ++i) out.push_back(prefix + std::to_string(i));
  return out;
}

void write_csv(const std::filesystem::path& path, const std::vector<std::string>& header,
               const Eigen::MatrixXd& values, bool exact) {
  std::ostringstream out;
  out.precision(exact ? 17 : 9);
  for (std::size_t c = 0; c < header.size(); ++c) out << (c ? "," : "") << header[c];
  out << '\n';
  for (Eigen::Index r = 0; r < values.rows(); ++r) {
    for (Eigen::Index c = 0; c < values.cols(); ++c) out << (c ? "," : "") << values(r, c);
    out << '\n';
  }
  write_file_atomic(path, out.str());
}

CsvTable read_csv(const std::filesystem::path& path) {
  const std::string file = path.string();
  auto lines = lines_of(read_file(path));
  if (lines.empty()) throw InputError(file, "empty file");
  CsvTable t;
  std::size_t first = 0;
  if (!parse_double(split(lines[0], ',')[0])) {  // a header
    for (auto& h : split(lines[0], ',')) t.header.push_back(trim(h));
    first = 1;
  }
  std::vector<std::vector<double>> rows;
  for (std::size_t i = first; i < lines.size(); ++i) {
    if (trim(lines[i]).empty()) continue;
    std::vector<double> row;
    for (auto& f : split(lines[i], ',')) {
      auto v = parse_double(f);
      if (!v) throw InputError(file, "line " + std::to_string(i + 1) + ": '" + trim(f) + "' is not a finite number");
      row.push_back(*v);
    }
    const std::size_t expected = rows.empty() ? (t.header.empty() ? row.size() : t.header.size()) : rows[0].size();
    if (row.size() != expected)
      throw InputError(file, "line " + std::to_string(i + 1) + ": " + std::to_string(row.size()) +
                                 " columns, expected " + std::to_string(expected));
    rows.push_back(std::move(row));
  }
  if (rows.empty()) throw InputError(file, "no data rows");
  t.values.resize(rows.size(), rows[0].size());
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (std::size_t c = 0; c < rows[r].size(); ++c) t.values(r, c) = rows[r][c];
  return t;
}

}  // namespace talkhead
