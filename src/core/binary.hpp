// Little-endian binary records for talkhead's model files.
//
// A record is: 8-byte magic, u32 version, u64 payload size, payload, u64 XXH3-64 of the
// payload (record_checksum). Records nest and follow each other in one file. Readers check
// every size against the bytes left and every number for finiteness, so a damaged or hostile
// file gives an InputError naming it, never a crash or a huge allocation.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <string_view>

namespace talkhead {

class BinaryWriter {
 public:
  template <typename T>
  void put(T v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void put_string(std::string_view s);
  // u64 rows, u64 cols, then the doubles column by column (Eigen's order: read with one copy).
  void put_matrix(const Eigen::MatrixXd& m);
  void put_bytes(std::string_view s) { out_.append(s); }
  const std::string& bytes() const { return out_; }

 private:
  std::string out_;
};

class BinaryReader {
 public:
  // Reads [pos, end) of `data`; errors name `origin` and say they concern `what` ("AAM data").
  BinaryReader(std::string_view data, std::size_t pos, std::size_t end, std::string origin, std::string what);
  template <typename T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    if (end_ - pos_ < sizeof(T)) fail("truncated");
    T v;
    std::memcpy(&v, data_.data() + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }
  double real();                      // finite double
  std::uint64_t count(std::uint64_t max);  // u64 no larger than max
  std::string string();
  // The same bytes as string(), not copied: valid while the data read is.
  std::string_view view();
  Eigen::MatrixXd matrix();
  // A matrix read into `out`, whose fixed dimensions (a row or column vector, two columns)
  // the stored shape must match: assigning another shape would be undefined behaviour.
  template <typename M>
  void matrix_into(M& out) {
    Eigen::MatrixXd m = matrix();
    if ((M::RowsAtCompileTime != Eigen::Dynamic && m.rows() != M::RowsAtCompileTime) ||
        (M::ColsAtCompileTime != Eigen::Dynamic && m.cols() != M::ColsAtCompileTime))
      fail("has a matrix of the wrong shape");
    if constexpr (std::is_same_v<M, Eigen::MatrixXd>)
      out = std::move(m);
    else
      out = m;
  }
  std::size_t pos() const { return pos_; }
  bool at_end() const { return pos_ == end_; }
  std::size_t remaining() const { return end_ - pos_; }
  [[noreturn]] void fail(const std::string& problem) const;

 private:
  std::string_view data_;
  std::size_t pos_, end_;
  std::string origin_, what_;
};

// A record's checksum: XXH3-64 of its payload (FNV-1a, byte by byte, was 5-6 % of a model
// load's CPU samples under perf).
std::uint64_t record_checksum(std::string_view payload);

// Appends a record with `payload` to `out`.
void write_record(std::string& out, const char (&magic)[8], std::uint32_t version, const std::string& payload);

// Checks the record at `pos` (magic, version, size, checksum) and returns a reader over its
// payload; `pos` moves past the record. `kind` names the record in errors ("SGPDM model").
// `verified`: the bytes lie inside a record whose checksum was already checked, so this
// record's own is not computed again (its magic, version and size still are).
BinaryReader read_record(std::string_view in, std::size_t& pos, const char (&magic)[8], std::uint32_t version,
                         const std::string& origin, const std::string& kind, bool verified = false);
// The same for a record of any version from `oldest` to `newest`, whose version is stored
// in `*version`.
BinaryReader read_record(std::string_view in, std::size_t& pos, const char (&magic)[8], std::uint32_t oldest,
                         std::uint32_t newest, std::uint32_t* version, const std::string& origin,
                         const std::string& kind);

}  // namespace talkhead
