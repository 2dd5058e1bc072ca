#include "core/csv.hpp"

#include <fstream>
#include <stdexcept>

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

struct CsvWriter::Impl {
  // In this order: the stream, destroyed first, flushes into its buffer and closes the
  // temporary before the buffer is freed and the temporary (if not committed) removed.
  AtomicFile file;
  std::vector<char> buffer = std::vector<char>(1 << 16);
  std::ofstream out;
  std::size_t columns;
  Impl(const std::filesystem::path& path, std::size_t n) : file(path), columns(n) {
    out.rdbuf()->pubsetbuf(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    out.open(file.temp_path(), std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path.string(), "cannot open for writing");
  }
};

CsvWriter::CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& header, bool exact)
    : impl_(std::make_unique<Impl>(path, header.size())) {
  impl_->out.precision(exact ? 17 : 9);
  for (std::size_t c = 0; c < header.size(); ++c) impl_->out << (c ? "," : "") << header[c];
  impl_->out << '\n';
}

CsvWriter::~CsvWriter() = default;

void CsvWriter::row(const double* values, std::size_t count) {
  if (count != impl_->columns)
    throw std::invalid_argument("CsvWriter: a row of " + std::to_string(count) + " values for " +
                                std::to_string(impl_->columns) + " columns");
  auto& out = impl_->out;
  for (std::size_t c = 0; c < count; ++c) {
    if (c) out << ',';
    out << values[c];
  }
  out << '\n';
}

void CsvWriter::commit() {
  impl_->out.close();
  if (!impl_->out) throw InputError(impl_->file.target().string(), "write failed (disk full?)");
  impl_->file.commit();
}

void write_csv(const std::filesystem::path& path, const std::vector<std::string>& header,
               const Eigen::MatrixXd& values, bool exact) {
  if (values.cols() != static_cast<Eigen::Index>(header.size()))
    throw std::invalid_argument("write_csv: " + std::to_string(values.cols()) + " columns for " +
                                std::to_string(header.size()) + " names");
  CsvWriter out(path, header, exact);
  std::vector<double> row(header.size());
  for (Eigen::Index r = 0; r < values.rows(); ++r) {
    Eigen::Map<Eigen::RowVectorXd>(row.data(), values.cols()) = values.row(r);
    out.row(row.data(), row.size());
  }
  out.commit();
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
