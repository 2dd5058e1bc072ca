#include "audio/voice_profile.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace talkhead {
namespace {

// Rows i * n / k of `frames`, k = min(n, at_most): an even thinning, the same on every run.
Eigen::MatrixXd thinned(const Eigen::MatrixXd& frames, std::size_t at_most) {
  const auto n = static_cast<std::size_t>(frames.rows());
  if (n <= at_most) return frames;
  Eigen::MatrixXd out(static_cast<Eigen::Index>(at_most), frames.cols());
  for (std::size_t i = 0; i < at_most; ++i) out.row(static_cast<Eigen::Index>(i)) = frames.row(static_cast<Eigen::Index>(i * n / at_most));
  return out;
}

void require_frames(const Eigen::MatrixXd& frames, Eigen::Index width, const char* what) {
  if (frames.cols() != width) throw std::invalid_argument(std::string(what) + ": frames of another width");
  if (!frames.allFinite()) throw std::invalid_argument(std::string(what) + ": non-finite frames");
}

}  // namespace

VoiceProfile VoiceProfile::build(const Eigen::MatrixXd& speaker_frames) {
  const Eigen::Index d = speaker_frames.cols();
  if (d < 1 || static_cast<std::size_t>(speaker_frames.rows()) < std::max<std::size_t>(kMinFrames, d + 1))
    throw std::invalid_argument("voice profile: too few speaker frames");
  require_frames(speaker_frames, d, "voice profile");
  VoiceProfile p;
  p.mean_ = speaker_frames.colwise().mean();
  const Eigen::MatrixXd centred = speaker_frames.rowwise() - p.mean_;
  Eigen::MatrixXd cov = centred.transpose() * centred / static_cast<double>(speaker_frames.rows() - 1);
  // A floor on the variances, so that a coefficient constant in the speaker's frames (a
  // synthetic case) does not make the whitening singular.
  cov.diagonal().array() += 1e-9 * std::max(1.0, cov.diagonal().mean());
  const Eigen::MatrixXd inverse = cov.ldlt().solve(Eigen::MatrixXd::Identity(d, d));
  const Eigen::LLT<Eigen::MatrixXd> llt(inverse);
  if (llt.info() != Eigen::Success) throw std::invalid_argument("voice profile: the speaker's frames are degenerate");
  p.whiten_ = llt.matrixL();
  p.sample_ = (thinned(speaker_frames, kSampleFrames).rowwise() - p.mean_) * p.whiten_;
  p.sample_sq_ = p.sample_.rowwise().squaredNorm();
  if (!p.whiten_.allFinite() || !p.sample_sq_.allFinite())
    throw std::invalid_argument("voice profile: the speaker's frames are degenerate");
  return p;
}

std::optional<double> VoiceProfile::distance(const Eigen::MatrixXd& frames) const {
  if (empty()) return std::nullopt;
  require_frames(frames, width(), "voice distance");
  if (static_cast<std::size_t>(frames.rows()) < kMinFrames) return std::nullopt;
  const Eigen::MatrixXd z = (thinned(frames, kMaxJudgedFrames).rowwise() - mean_) * whiten_;
  // Blocks of rows, so that the distance matrix stays small for a long take.
  constexpr Eigen::Index kBlock = 256;
  double sum = 0;
  std::vector<double> row(static_cast<std::size_t>(sample_.rows()));
  const auto k = std::min<std::size_t>(kNearest, row.size());
  for (Eigen::Index first = 0; first < z.rows(); first += kBlock) {
    const Eigen::Index n = std::min(kBlock, z.rows() - first);
    const Eigen::MatrixXd cross = z.middleRows(first, n) * sample_.transpose();
    for (Eigen::Index i = 0; i < n; ++i) {
      const double zz = z.row(first + i).squaredNorm();
      for (std::size_t j = 0; j < row.size(); ++j) {
        const double sq = zz + sample_sq_(static_cast<Eigen::Index>(j)) - 2 * cross(i, static_cast<Eigen::Index>(j));
        // Rounding may make a near-zero distance negative; an overflow (NaN) counts as far.
        row[j] = std::isnan(sq) ? std::numeric_limits<double>::infinity() : std::max(0.0, sq);
      }
      std::partial_sort(row.begin(), row.begin() + static_cast<std::ptrdiff_t>(k), row.end());
      double nearest = 0;
      for (std::size_t j = 0; j < k; ++j) nearest += row[j];
      sum += std::sqrt(nearest / static_cast<double>(k));
    }
  }
  const double d = sum / static_cast<double>(z.rows());
  if (!std::isfinite(d)) return std::nullopt;  // frames far outside any speech
  return d;
}

void VoiceProfile::calibrate(const std::vector<Eigen::MatrixXd>& own_utterances, double foreign_above) {
  if (!(foreign_above > 1 && foreign_above < kMaxForeignRatio))
    throw std::invalid_argument("voice profile: a foreign voice's ratio must lie in (1, 100)");
  std::vector<double> d;
  for (const auto& u : own_utterances)
    if (auto v = distance(u)) d.push_back(*v);
  if (d.empty()) throw std::invalid_argument("voice profile: no held-out utterance with enough speech");
  std::sort(d.begin(), d.end());
  const std::size_t n = d.size();
  own_median_ = n % 2 ? d[n / 2] : (d[n / 2 - 1] + d[n / 2]) / 2;
  if (!(own_median_ >= kMinOwnMedian && own_median_ <= kMaxOwnMedian))
    throw std::invalid_argument("voice profile: the held-out utterances lie on the sample or far from it");
  foreign_above_ = foreign_above;
}

std::optional<double> VoiceProfile::ratio(const Eigen::MatrixXd& frames) const {
  if (!calibrated()) return std::nullopt;
  auto d = distance(frames);
  if (!d) return std::nullopt;
  return *d / own_median_;
}

void VoiceProfile::write(BinaryWriter& w) const {
  w.put_matrix(mean_);
  w.put_matrix(whiten_);
  w.put_matrix(sample_);
  w.put<double>(own_median_);
  w.put<double>(foreign_above_);
}

VoiceProfile VoiceProfile::read(BinaryReader& r) {
  VoiceProfile p;
  r.matrix_into(p.mean_);
  r.matrix_into(p.whiten_);
  r.matrix_into(p.sample_);
  p.own_median_ = r.real();
  p.foreign_above_ = r.real();
  if (!(p.foreign_above_ > 1 && p.foreign_above_ < kMaxForeignRatio)) r.fail("has a bad voice profile");
  const Eigen::Index d = p.mean_.size();
  if (d == 0) {
    if (p.whiten_.size() || p.sample_.size() || p.own_median_ != 0) r.fail("has a bad voice profile");
    return p;
  }
  const bool lower = p.whiten_.rows() == d && p.whiten_.cols() == d &&
                     p.whiten_.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().isZero(0) &&
                     (p.whiten_.diagonal().array() > 0).all();
  if (!lower || p.sample_.cols() != d || p.sample_.rows() < 1 ||
      static_cast<std::size_t>(p.sample_.rows()) > kSampleFrames ||
      !(p.own_median_ == 0 || (p.own_median_ >= kMinOwnMedian && p.own_median_ <= kMaxOwnMedian)))
    r.fail("has a bad voice profile");
  p.sample_sq_ = p.sample_.rowwise().squaredNorm();
  // Finite numbers whose squares are not would make every distance 0 or NaN.
  if (!p.sample_sq_.allFinite() || !p.whiten_.cwiseAbs2().allFinite() || !p.mean_.cwiseAbs2().allFinite())
    r.fail("has a bad voice profile");
  return p;
}

}  // namespace talkhead
