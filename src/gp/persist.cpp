// SGPDM binary format (little-endian, doubles as IEEE 754):
//   "THSGPDM" '\0', u32 version (1), u64 payload bytes, payload, u64 FNV-1a of the payload.
// Payload: options (latent_dim, dynamics, snr, inv width, linear, first var), lengths,
// y_mean, z_mean, Y, Z, X, audio params, visual params. Predictors are rebuilt on load.
#include <cstring>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/text.hpp"
#include "gp/sgpdm.hpp"

namespace talkhead::gp {
namespace {

constexpr char kMagic[8] = {'T', 'H', 'S', 'G', 'P', 'D', 'M', '\0'};
constexpr std::uint32_t kVersion = 1;

template <typename T>
void put(std::string& s, T v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof v);
}
void put_matrix(std::string& s, const Matrix& m) {
  put<std::uint64_t>(s, m.rows());
  put<std::uint64_t>(s, m.cols());
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) put<double>(s, m(i, j));
}

class Input {
 public:
  Input(const std::string& s, std::size_t pos, std::size_t end, std::string origin)
      : s_(s), pos_(pos), end_(end), origin_(std::move(origin)) {}
  template <typename T>
  T get() {
    if (end_ - pos_ < sizeof(T)) fail("truncated");
    T v;
    std::memcpy(&v, s_.data() + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }
  double real() {
    double v = get<double>();
    if (!std::isfinite(v)) fail("non-finite number");
    return v;
  }
  Matrix matrix() {
    auto r = get<std::uint64_t>(), c = get<std::uint64_t>();
    if (r > (1u << 24) || c > (1u << 16) || r * c * 8 > end_ - pos_) fail("implausible matrix size");
    Matrix m(r, c);
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      for (Eigen::Index j = 0; j < m.cols(); ++j) m(i, j) = real();
    return m;
  }
  [[noreturn]] void fail(const std::string& what) const { throw InputError(origin_, "SGPDM data " + what); }
  std::size_t pos() const { return pos_; }

 private:
  const std::string& s_;
  std::size_t pos_, end_;
  std::string origin_;
};

}  // namespace

void Sgpdm::write(std::string& out) const {
  std::string p;
  put<std::int32_t>(p, options_.latent_dim);
  put<std::uint8_t>(p, options_.dynamics);
  for (double v : {options_.dynamics_snr, options_.dynamics_inv_width, options_.dynamics_linear, options_.first_point_var})
    put<double>(p, v);
  put<std::uint64_t>(p, lengths_.size());
  for (int l : lengths_) put<std::int32_t>(p, l);
  put_matrix(p, y_mean_);
  put_matrix(p, z_mean_);
  put_matrix(p, Y_);
  put_matrix(p, Z_);
  put_matrix(p, X_);
  for (const ObsParams* o : {&py_, &pz_}) {
    put<double>(p, o->log_alpha);
    put<double>(p, o->log_gamma);
    put<double>(p, o->log_beta);
    put_matrix(p, o->log_w);
  }
  out.append(kMagic, 8);
  put<std::uint32_t>(out, kVersion);
  put<std::uint64_t>(out, p.size());
  out += p;
  put<std::uint64_t>(out, fnv1a64(p));
}

Sgpdm Sgpdm::read(const std::string& in, std::size_t& pos, const std::string& origin) {
  if (in.size() - pos < 20 || std::memcmp(in.data() + pos, kMagic, 8) != 0)
    throw InputError(origin, "not an SGPDM model (bad magic)");
  Input head(in, pos + 8, in.size(), origin);
  auto version = head.get<std::uint32_t>();
  if (version != kVersion)
    throw InputError(origin, "SGPDM version " + std::to_string(version) + ", this talkhead reads version 1");
  auto size = head.get<std::uint64_t>();
  std::size_t start = head.pos();
  if (size > in.size() - start || in.size() - start - size < 8) throw InputError(origin, "SGPDM data truncated");
  std::uint64_t sum;
  std::memcpy(&sum, in.data() + start + size, 8);
  if (sum != fnv1a64(std::string_view(in.data() + start, size)))
    throw InputError(origin, "SGPDM data damaged (checksum mismatch)");
  Input r(in, start, start + size, origin);
  Sgpdm m;
  m.options_.latent_dim = r.get<std::int32_t>();
  m.options_.dynamics = r.get<std::uint8_t>() != 0;
  m.options_.dynamics_snr = r.real();
  m.options_.dynamics_inv_width = r.real();
  m.options_.dynamics_linear = r.real();
  m.options_.first_point_var = r.real();
  auto nseq = r.get<std::uint64_t>();
  if (nseq > (1u << 24)) r.fail("implausible sequence count");
  for (std::uint64_t i = 0; i < nseq; ++i) m.lengths_.push_back(r.get<std::int32_t>());
  m.y_mean_ = r.matrix();
  m.z_mean_ = r.matrix();
  m.Y_ = r.matrix();
  m.Z_ = r.matrix();
  m.X_ = r.matrix();
  for (ObsParams* o : {&m.py_, &m.pz_}) {
    o->log_alpha = r.real();
    o->log_gamma = r.real();
    o->log_beta = r.real();
    o->log_w = r.matrix();
  }
  int total = 0;
  for (int l : m.lengths_) total += l;
  const auto N = m.X_.rows();
  if (m.options_.latent_dim != m.X_.cols() || total != N || m.Y_.rows() != N || m.Z_.rows() != N ||
      m.y_mean_.size() != m.Y_.cols() || m.z_mean_.size() != m.Z_.cols() || m.py_.log_w.size() != m.Y_.cols() ||
      m.pz_.log_w.size() != m.Z_.cols() || m.py_.log_w.cols() != 1 || m.pz_.log_w.cols() != 1)
    r.fail("inconsistent dimensions");
  m.dyn_ = {m.options_.dynamics, 1.0, m.options_.dynamics_inv_width, m.options_.dynamics_linear,
            1.0 / m.options_.dynamics_snr, m.options_.first_point_var};
  try {
    m.build_predictors();
  } catch (const std::runtime_error&) {
    r.fail("describes a singular kernel");
  }
  pos = start + size + 8;
  return m;
}

void Sgpdm::save(const std::filesystem::path& path) const {
  std::string out;
  write(out);
  write_file_atomic(path, out);
}

Sgpdm Sgpdm::load(const std::filesystem::path& path) {
  std::string in = read_file(path);
  std::size_t pos = 0;
  return read(in, pos, path.string());
}

}  // namespace talkhead::gp
