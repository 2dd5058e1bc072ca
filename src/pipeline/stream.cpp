#include "pipeline/stream.hpp"

#include <cstring>

#include <algorithm>
#include <chrono>
#include <thread>
#include <stdexcept>

#include "core/error.hpp"
#include "core/frame_rate.hpp"
#include "media/media.hpp"
#include "pipeline/lip_sync.hpp"

namespace talkhead {
namespace {

const StreamNetwork* stream_network(const TalkingHeadModel& model) {
  for (const auto& b : model.trained_methods())
    if (const auto* s = dynamic_cast<const StreamNetwork*>(b.get())) return s;
  throw InputError("model", "has no dnn-stream network for live audio (train it with this talkhead)");
}

// Lips closer than this share of the speaker's range show A, the closed mouth.
constexpr double kClosed = 0.1;
// A frame whose standardised c0 (log energy) is below this is quiet: GRID's silences lie near
// -0.9, its speech near +1.5 (one sentence's MFCC, by hand; not tuned).
constexpr double kQuietC0 = -0.5;

}  // namespace

StreamAnimator::StreamAnimator(const TalkingHeadModel& model, const CueOptions& cues)
    : model_(model), network_(stream_network(model)), cues_(cues), ids_(model.output_landmark_ids()),
      range_(speaker_mouth_range(model)) {
  cues_.validate();
  model.normalise_audio(FeatureMatrix::Zero(1, mfcc_.options().num_ceps));  // the model's MFCC size, or InputError
}

double StreamAnimator::lookahead_ms() const {
  return network_->lookahead() * 1000.0 / kFrameRate +
         1000.0 * static_cast<double>(mfcc_.lookahead_samples()) / mfcc_.options().sample_rate;
}

void StreamAnimator::take(const FeatureMatrix& rows) {
  if (rows.rows() == 0) return;
  const Eigen::MatrixXd n = model_.normalise_audio(rows);
  for (Eigen::Index k = 0; k < n.rows(); ++k) {
    if (rows_ == 0) first_ = n.row(0);
    recent_.push_back(n.row(k));
    ++rows_;
  }
}

void StreamAnimator::forget() {
  // The next frame's window starts past() rows before it; older rows are not needed again.
  const long long oldest_needed = static_cast<long long>(emitted_) - network_->past();
  while (!recent_.empty() && static_cast<long long>(rows_ - recent_.size()) < oldest_needed) recent_.pop_front();
}

const Eigen::RowVectorXd& StreamAnimator::row(long long k) const {
  if (k <= 0) return first_;
  const auto last = static_cast<long long>(rows_) - 1;
  k = std::min(k, last);
  const long long oldest = static_cast<long long>(rows_ - recent_.size());
  if (k < oldest) throw std::logic_error("StreamAnimator: a window reaches a row it no longer holds");
  return recent_[static_cast<std::size_t>(k - oldest)];
}

StreamFrame StreamAnimator::frame(std::size_t u, double latency_ms) const {
  const int past = network_->past(), width = past + network_->lookahead() + 1;
  Eigen::MatrixXd window(width, first_.size());
  for (int j = 0; j < width; ++j) window.row(j) = row(static_cast<long long>(u) - past + j);
  const Eigen::MatrixXd features = network_->predict_window(window);
  if (!features.allFinite()) throw InputError("model", "dnn-stream gave non-finite values (a damaged model?)");
  StreamFrame f;
  f.index = u;
  f.time = static_cast<double>(u) / kFrameRate;
  f.latency_ms = latency_ms;
  const Eigen::MatrixXd pose_free = model_.to_params(features);
  f.params = pose_free.row(0) + model_.mean_offset();
  const Shape shape = model_.output_landmarks(f.params, model_.background_pose());
  f.landmarks.resize(2 * shape.rows());
  for (Eigen::Index i = 0; i < shape.rows(); ++i) f.landmarks.segment(2 * i, 2) = shape.row(i);
  const Eigen::RowVectorXd controls = normalise_mouth(mouth_measures(model_, pose_free), range_).row(0);
  const double open = controls[kLipOpening], round = controls[kLipRounding];
  const bool quiet = row(static_cast<long long>(u))[0] < kQuietC0;
  f.cue = quiet && open < cues_.open_c ? (cues_.extended_shapes.find('X') != std::string::npos ? 'X' : 'A')
          : open < kClosed           ? 'A'
                                     : shape_of_mouth(open, round, cues_);
  return f;
}

std::vector<StreamFrame> StreamAnimator::push(const float* samples, std::size_t count) {
  if (finished_) throw std::logic_error("StreamAnimator::push after finish");
  take(mfcc_.push(samples, count));
  std::vector<StreamFrame> out;
  const auto ahead = static_cast<std::size_t>(network_->lookahead());
  while (rows_ > emitted_ + ahead) out.push_back(frame(emitted_++, lookahead_ms()));
  forget();
  return out;
}

std::vector<StreamFrame> StreamAnimator::finish() {
  if (finished_) throw std::logic_error("StreamAnimator::finish twice");
  finished_ = true;
  take(mfcc_.finish());
  std::vector<StreamFrame> out;
  // The last frames had less audio after them than the look-ahead: what there was.
  const double seconds = static_cast<double>(mfcc_.samples()) / mfcc_.options().sample_rate;
  while (emitted_ < rows_) {
    const double after = seconds - static_cast<double>(emitted_ + 1) / kFrameRate;
    out.push_back(frame(emitted_, std::clamp(after * 1000.0, 0.0, lookahead_ms())));
    ++emitted_;
  }
  return out;
}

void samples_of_s16le(const char* bytes, std::size_t samples, std::vector<float>& out) {
  out.resize(samples);
  for (std::size_t i = 0; i < samples; ++i) {
    std::int16_t v;
    std::memcpy(&v, bytes + 2 * i, 2);
    out[i] = static_cast<float>(v) / 32768.0f;
  }
}

void stream_media(StreamAnimator& animator, const MediaSource& media, bool realtime,
                  const std::function<void(const std::vector<StreamFrame>&)>& emit) {
  const int rate = animator.sample_rate();
  const Audio audio = decode_audio(media, rate);
  const std::size_t piece = static_cast<std::size_t>(rate) / 25;
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t at = 0; at < audio.samples.size(); at += piece) {
    const std::size_t n = std::min(piece, audio.samples.size() - at);
    if (realtime)
      std::this_thread::sleep_until(start + std::chrono::microseconds(static_cast<long long>((at + n) * 1e6 / rate)));
    emit(animator.push(audio.samples.data() + at, n));
  }
  emit(animator.finish());
}

}  // namespace talkhead
