// SGPDM binary format (little-endian, doubles as IEEE 754):
//   "THSGPDM" '\0', u32 version (4), u64 payload bytes, payload, u64 XXH3-64 of the payload.
// Payload: options (latent_dim, dynamics, snr, inv width, linear, first var, inducing (v2)),
// lengths, y_mean, z_mean, Y, Z, X, the inducing points U (v2; 0 rows when exact), audio
// params, visual params, the back-constraint's inverse width and weights (v3; 0 and 0 rows
// when none), the inference optimiser (v3), then the predictors as built at training (v4):
// for audio, visual and (u8 flag) dynamics, K^-1 (or the sparse variance matrix) and K^-1 T.
// Rebuilding them was three quarters of a model's load time. The inference
// budget is not stored (a loaded model infers with the default, or SynthesisOptions::iterations):
// a crafted file could otherwise ask every frame for unbounded work.
#include <cstring>
#include <optional>
#include <stdexcept>

#include "core/atomic_file.hpp"
#include "core/binary.hpp"
#include "core/error.hpp"
#include "core/text.hpp"
#include "gp/sgpdm.hpp"

namespace talkhead::gp {
namespace {

constexpr char kMagic[8] = {'T', 'H', 'S', 'G', 'P', 'D', 'M', '\0'};
constexpr std::uint32_t kVersion = 4;  // 2: inducing points; 3: back-constraints; 4: predictors

void put_predictor(BinaryWriter& w, const GpPredictor& p) {
  w.put_matrix(p.variance_matrix());
  w.put_matrix(p.mean_weights());
}

}  // namespace

void Sgpdm::write(std::string& out) const {
  BinaryWriter p;
  p.put<std::int32_t>(options_.latent_dim);
  p.put<std::uint8_t>(options_.dynamics);
  for (double v : {options_.dynamics_snr, options_.dynamics_inv_width, options_.dynamics_linear, options_.first_point_var})
    p.put<double>(v);
  p.put<std::int32_t>(options_.inducing);
  p.put<std::uint64_t>(lengths_.size());
  for (int l : lengths_) p.put<std::int32_t>(l);
  p.put_matrix(y_mean_);
  p.put_matrix(z_mean_);
  p.put_matrix(Y_);
  p.put_matrix(Z_);
  p.put_matrix(X_);
  p.put_matrix(U_);
  for (const ObsParams* o : {&py_, &pz_}) {
    p.put<double>(o->log_alpha);
    p.put<double>(o->log_gamma);
    p.put<double>(o->log_beta);
    p.put_matrix(o->log_w);
  }
  p.put<double>(back_.gamma());
  p.put_matrix(back_.weights());
  p.put<std::uint8_t>(options_.optimiser == Optimiser::scg ? 1 : 0);
  put_predictor(p, audio_);
  put_predictor(p, visual_);
  p.put<std::uint8_t>(dynamics_.has_value());
  if (dynamics_) put_predictor(p, *dynamics_);
  write_record(out, kMagic, kVersion, p.bytes());
}

Sgpdm Sgpdm::read(std::string_view in, std::size_t& pos, const std::string& origin, bool verified) {
  BinaryReader r = read_record(in, pos, kMagic, kVersion, origin, "SGPDM model", verified);
  Sgpdm m;
  m.options_.latent_dim = r.get<std::int32_t>();
  m.options_.dynamics = r.get<std::uint8_t>() != 0;
  m.options_.dynamics_snr = r.real();
  m.options_.dynamics_inv_width = r.real();
  m.options_.dynamics_linear = r.real();
  m.options_.first_point_var = r.real();
  m.options_.inducing = r.get<std::int32_t>();
  auto nseq = r.count(1u << 24);
  for (std::uint64_t i = 0; i < nseq; ++i) m.lengths_.push_back(r.get<std::int32_t>());
  r.matrix_into(m.y_mean_);
  r.matrix_into(m.z_mean_);
  r.matrix_into(m.Y_);
  r.matrix_into(m.Z_);
  r.matrix_into(m.X_);
  r.matrix_into(m.U_);
  for (ObsParams* o : {&m.py_, &m.pz_}) {
    o->log_alpha = r.real();
    o->log_gamma = r.real();
    o->log_beta = r.real();
    r.matrix_into(o->log_w);
  }
  const double back_gamma = r.real();
  Matrix back_weights;
  r.matrix_into(back_weights);
  const auto optimiser = r.get<std::uint8_t>();
  if (optimiser > 1) r.fail("has an unknown optimiser");
  m.options_.optimiser = optimiser == 1 ? Optimiser::scg : Optimiser::lbfgs;
  auto get_predictor = [&r] {
    PredictorParts p;
    r.matrix_into(p.variance);
    r.matrix_into(p.weights);
    return p;
  };
  PredictorParts audio = get_predictor(), visual = get_predictor();
  std::optional<PredictorParts> dynamics;
  if (r.get<std::uint8_t>() != 0) dynamics = get_predictor();
  if (!r.at_end()) r.fail("has bytes after its last field");
  long long total = 0;
  for (int l : m.lengths_) {
    if (l < 1) r.fail("has an empty or negative sequence length");
    total += l;
  }
  if (m.options_.latent_dim < 1 || !(m.options_.dynamics_snr > 0) || !(m.options_.first_point_var > 0) ||
      m.options_.inducing < 0)
    r.fail("has bad options");
  const auto N = m.X_.rows();
  if (m.options_.latent_dim != m.X_.cols() || total != N || m.Y_.rows() != N || m.Z_.rows() != N ||
      m.y_mean_.size() != m.Y_.cols() || m.z_mean_.size() != m.Z_.cols() || m.py_.log_w.size() != m.Y_.cols() ||
      m.pz_.log_w.size() != m.Z_.cols() || m.py_.log_w.cols() != 1 || m.pz_.log_w.cols() != 1 ||
      (m.U_.rows() > 0 && (m.U_.cols() != m.X_.cols() || m.U_.rows() >= N)))
    r.fail("inconsistent dimensions");
  if (m.Y_.cols() < 1 || m.Z_.cols() < 1) r.fail("has no audio or no visual dimensions");
  if (back_gamma < 0 || (back_gamma > 0) != (back_weights.rows() > 0) ||
      (back_gamma > 0 && (back_weights.rows() != N || back_weights.cols() != m.X_.cols() || m.U_.rows() > 0)))
    r.fail("has a bad back-constraint");
  if (back_gamma > 0) m.back_ = BackConstraint::from_parts(m.Y_, back_gamma, std::move(back_weights));
  m.options_.back_constraints = back_gamma > 0;
  m.dyn_ = {m.options_.dynamics, 1.0, m.options_.dynamics_inv_width, m.options_.dynamics_linear,
            1.0 / m.options_.dynamics_snr, m.options_.first_point_var};
  try {
    m.adopt_predictors(std::move(audio), std::move(visual), std::move(dynamics));
  } catch (const std::invalid_argument& e) {
    r.fail(e.what());
  }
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
