#include "core/binary.hpp"

#include <xxhash.h>

#include <cmath>

#include "core/error.hpp"
#include "core/text.hpp"

namespace talkhead {

std::uint64_t record_checksum(std::string_view payload) { return XXH3_64bits(payload.data(), payload.size()); }


void BinaryWriter::put_string(std::string_view s) {
  put<std::uint64_t>(s.size());
  out_.append(s);
}

void BinaryWriter::put_matrix(const Eigen::MatrixXd& m) {
  put<std::uint64_t>(m.rows());
  put<std::uint64_t>(m.cols());
  out_.append(reinterpret_cast<const char*>(m.data()), static_cast<std::size_t>(m.size()) * sizeof(double));
}

BinaryReader::BinaryReader(std::string_view data, std::size_t pos, std::size_t end, std::string origin,
                           std::string what)
    : data_(data), pos_(pos), end_(end), origin_(std::move(origin)), what_(std::move(what)) {}

void BinaryReader::fail(const std::string& problem) const { throw InputError(origin_, what_ + " " + problem); }

double BinaryReader::real() {
  double v = get<double>();
  if (!std::isfinite(v)) fail("holds a non-finite number");
  return v;
}

std::uint64_t BinaryReader::count(std::uint64_t max) {
  auto n = get<std::uint64_t>();
  if (n > max) fail("holds an implausible count");
  return n;
}

std::string BinaryReader::string() { return std::string(view()); }

std::string_view BinaryReader::view() {
  auto n = count(end_ - pos_);
  std::string_view s = data_.substr(pos_, n);
  pos_ += n;
  return s;
}

Eigen::MatrixXd BinaryReader::matrix() {
  auto r = get<std::uint64_t>(), c = get<std::uint64_t>();
  if (r > (1u << 26) || c > (1u << 26) || (c && r > (end_ - pos_) / 8 / c)) fail("holds an implausible matrix size");
  // Stored column by column, as Eigen keeps it: one copy, then one check of every number.
  Eigen::MatrixXd m(r, c);
  if (r * c) std::memcpy(m.data(), data_.data() + pos_, r * c * sizeof(double));
  if (!m.allFinite()) fail("holds a non-finite number");
  pos_ += r * c * sizeof(double);
  return m;
}

void write_record(std::string& out, const char (&magic)[8], std::uint32_t version, const std::string& payload) {
  BinaryWriter w;
  w.put_bytes(std::string_view(magic, 8));
  w.put<std::uint32_t>(version);
  w.put<std::uint64_t>(payload.size());
  w.put_bytes(payload);
  w.put<std::uint64_t>(record_checksum(payload));
  out += w.bytes();
}

namespace {

BinaryReader checked_record(std::string_view in, std::size_t& pos, const char (&magic)[8], std::uint32_t oldest,
                            std::uint32_t newest, std::uint32_t* version, const std::string& origin,
                            const std::string& kind, bool verified) {
  if (pos > in.size() || in.size() - pos < 20 || std::memcmp(in.data() + pos, magic, 8) != 0)
    throw InputError(origin, "not a " + kind + " (bad magic)");
  BinaryReader head(in, pos + 8, in.size(), origin, kind);
  auto v = head.get<std::uint32_t>();
  if (v < oldest || v > newest)
    throw InputError(origin, kind + " version " + std::to_string(v) + ", this talkhead reads version " +
                                 (oldest == newest ? std::to_string(newest)
                                                   : std::to_string(oldest) + " to " + std::to_string(newest)));
  if (version) *version = v;
  auto size = head.get<std::uint64_t>();
  const std::size_t start = head.pos();
  if (size > in.size() - start || in.size() - start - size < 8) throw InputError(origin, kind + " truncated");
  std::uint64_t sum;
  std::memcpy(&sum, in.data() + start + size, 8);
  if (!verified && sum != record_checksum(std::string_view(in.data() + start, size)))
    throw InputError(origin, kind + " damaged (checksum mismatch)");
  pos = start + size + 8;
  return BinaryReader(in, start, start + size, origin, kind);
}

}  // namespace

BinaryReader read_record(std::string_view in, std::size_t& pos, const char (&magic)[8], std::uint32_t version,
                         const std::string& origin, const std::string& kind, bool verified) {
  return checked_record(in, pos, magic, version, version, nullptr, origin, kind, verified);
}

BinaryReader read_record(std::string_view in, std::size_t& pos, const char (&magic)[8], std::uint32_t oldest,
                         std::uint32_t newest, std::uint32_t* version, const std::string& origin,
                         const std::string& kind) {
  return checked_record(in, pos, magic, oldest, newest, version, origin, kind, false);
}

}  // namespace talkhead
