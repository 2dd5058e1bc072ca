#include "audio/mfcc_stream.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <sphinxbase/ckd_alloc.h>

#include "audio/sphinx_fe.hpp"
#include "core/error.hpp"

namespace talkhead {

struct MfccStream::Front {
  detail::FrontEndPtr fe;
  int ncep = 0, first = 0;
};

MfccStream::MfccStream(MfccOptions options) : options_(std::move(options)), fe_(std::make_unique<Front>()) {
  options_.validate();
  if (options_.cepstral_mean_norm) throw InputError("options", "streamed MFCC cannot subtract a sentence mean");
  hop_ = std::llround(options_.hop_s * options_.sample_rate);
  win_ = std::llround(options_.window_s * options_.sample_rate);
  lead_ = (win_ - hop_) / 2;
  int nfft = 1;
  while (nfft < win_) nfft *= 2;
  fe_->ncep = options_.include_c0 ? options_.num_ceps : options_.num_ceps + 1;
  fe_->first = options_.include_c0 ? 0 : 1;
  fe_->fe = detail::make_front_end(options_, fe_->ncep, nfft);
  fe_start_utt(fe_->fe.get());
}

MfccStream::~MfccStream() = default;

std::size_t MfccStream::lookahead_samples() const { return static_cast<std::size_t>(win_ - hop_ - lead_); }

FeatureMatrix MfccStream::feed(const std::vector<short>& pcm) {
  std::vector<FeatureMatrix::Scalar> out;
  const int16* p = pcm.data();
  std::size_t left = pcm.size();
  const int capacity = 64;
  // sphinxbase's own 2-D layout: it may treat the rows as one block.
  std::unique_ptr<mfcc_t*, void (*)(mfcc_t**)> rows(
      static_cast<mfcc_t**>(ckd_calloc_2d(capacity, fe_->ncep, sizeof(mfcc_t))),
      [](mfcc_t** r) { ckd_free_2d(reinterpret_cast<void**>(r)); });
  while (left > 0) {
    int32 n = capacity, index = 0;
    if (fe_process_frames(fe_->fe.get(), &p, &left, rows.get(), &n, &index) < 0)
      throw InputError("audio", "MFCC computation failed");
    for (int i = 0; i < n; ++i)
      for (int c = 0; c < options_.num_ceps; ++c) out.push_back(MFCC2FLOAT(rows.get()[i][c + fe_->first]));
    if (n == 0 && left > 0 && left < static_cast<std::size_t>(hop_)) break;  // kept inside fe for the next frame
  }
  const auto count = static_cast<Eigen::Index>(out.size() / options_.num_ceps);
  FeatureMatrix m(count, options_.num_ceps);
  std::copy(out.begin(), out.end(), m.data());
  rows_ += static_cast<std::size_t>(count);
  return m;
}

FeatureMatrix MfccStream::push(const float* samples, std::size_t count) {
  if (finished_) throw std::logic_error("MfccStream::push after finish");
  std::vector<short> pcm;
  for (std::size_t i = 0; i < count; ++i) {
    const float s = samples[i];
    peak_ = std::max(peak_, static_cast<double>(std::abs(s)));
    if (head_.size() < static_cast<std::size_t>(2 * win_)) head_.push_back(s);
    if (!started_) pending_.push_back(s);
    else pcm.push_back(detail::to_pcm(s));
    tail_.push_back(detail::to_pcm(s));
  }
  samples_ += count;
  if (tail_.size() > static_cast<std::size_t>(2 * (win_ + 1))) tail_.erase(tail_.begin(), tail_.end() - (win_ + 1));
  // The mirrored lead needs samples 1..lead: until they have come nothing is fed.
  if (!started_ && samples_ > static_cast<std::size_t>(lead_)) {
    started_ = true;
    for (long long i = 0; i < lead_; ++i) pcm.push_back(detail::to_pcm(pending_[detail::mirror(i - lead_, pending_.size())]));
    for (float s : pending_) pcm.push_back(detail::to_pcm(s));
    pending_.clear();
    pending_.shrink_to_fit();
  }
  return started_ ? feed(pcm) : FeatureMatrix(0, options_.num_ceps);
}

FeatureMatrix MfccStream::rows_since(std::size_t first, const FeatureMatrix& all) const {
  const auto n = all.rows() - static_cast<Eigen::Index>(first);
  return n > 0 ? FeatureMatrix(all.bottomRows(n)) : FeatureMatrix(0, all.cols());
}

FeatureMatrix MfccStream::finish() {
  if (finished_) throw std::logic_error("MfccStream::finish twice");
  finished_ = true;
  if (samples_ == 0) throw InputError("audio", "no audio samples");
  if (peak_ < 1.0 / 32768) throw InputError("audio", "audio is silent (all samples zero)");
  Audio whole;
  whole.sample_rate = options_.sample_rate;
  const Mfcc mfcc(options_);
  if (samples_ <= head_.size()) {  // short audio: the whole computation, as Mfcc does it
    whole.samples = head_;
    const FeatureMatrix all = mfcc.compute(whole, mfcc.frames_for(whole), "audio");
    FeatureMatrix rest = rows_since(rows_, all);
    rows_ = static_cast<std::size_t>(all.rows());
    return rest;
  }
  const auto frames = static_cast<long long>(mfcc.frames_for(samples_));
  const long long total = (frames - 1) * hop_ + win_;
  const long long fed = lead_ + static_cast<long long>(samples_);
  std::vector<short> pcm;
  const long long n = static_cast<long long>(samples_), kept = static_cast<long long>(tail_.size());
  for (long long i = n; i < n + (total - fed); ++i) {
    const long long j = static_cast<long long>(detail::mirror(i, samples_));  // an index near the end
    pcm.push_back(tail_[static_cast<std::size_t>(j - (n - kept))]);
  }
  FeatureMatrix rest = feed(pcm);
  if (rows_ > static_cast<std::size_t>(frames)) rest.conservativeResize(rest.rows() - static_cast<Eigen::Index>(rows_ - frames), Eigen::NoChange);
  rows_ = static_cast<std::size_t>(frames);
  return rest;
}

}  // namespace talkhead
