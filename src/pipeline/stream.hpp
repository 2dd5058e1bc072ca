// Live animation: audio samples in pieces of any size, each video frame out as
// soon as the audio it needs has come. The method is dnn-stream (methods/stream_network.hpp):
// MFCC row u + lookahead completes 10 ms after frame u + lookahead ends, so a frame is
// decided lookahead * 40 + 10 ms of audio after its end (130 ms at the default 3 frames).
//
// Contract: the frames out, and every number in them, depend on the samples alone, not on
// how they were cut into pieces; they equal the model's offline dnn-stream synthesis of the
// same audio (Animator, audio-only input) up to the float rounding of a batched product.
// InputError("model", ...) for a model without dnn-stream or with MFCC at another rate;
// finish() throws InputError("audio", ...) for no audio or silence; push() after finish()
// is a std::logic_error. A StreamAnimator holds per-stream state: one per stream.
#pragma once
#include <deque>
#include <filesystem>
#include <functional>
#include <memory>
#include <vector>

#include "audio/mfcc_stream.hpp"
#include "cues/mouth_controls.hpp"
#include "cues/mouth_cues.hpp"
#include "methods/stream_network.hpp"
#include "model/talking_head.hpp"

namespace talkhead {

struct StreamFrame {
  std::size_t index = 0;
  double time = 0;                 // the frame's start, seconds
  double latency_ms = 0;           // audio after the frame's end needed to decide it (lookahead_ms(),
                                   // less for the last frames of a stream)
  Eigen::RowVectorXd params;       // AAM parameters with the model's face offset (as params.csv)
  Eigen::RowVectorXd landmarks;    // (x, y) per point of landmark_ids(), in the background frame's
                                   // pixels: all 68 (those the AAM lacks as in the background
                                   // frame), or the model's points for a model without them
  char cue = 'X';                  // Rhubarb's mouth shape of the frame
};

class StreamAnimator {
 public:
  // `model` must outlive the animator.
  explicit StreamAnimator(const TalkingHeadModel& model, const CueOptions& cues = {});
  std::vector<StreamFrame> push(const float* samples, std::size_t count);
  std::vector<StreamFrame> finish();
  // Audio after a frame's end needed to decide it, in milliseconds.
  double lookahead_ms() const;
  // The rate push() takes samples at (the model's MFCC rate).
  int sample_rate() const { return mfcc_.options().sample_rate; }
  // The dlib numbers of the landmarks' points: 0-67 for a model that stores its background
  // frame's landmarks (every model this talkhead trains), else the AAM's points.
  const std::vector<int>& landmark_ids() const { return ids_; }

 private:
  StreamFrame frame(std::size_t u, double latency_ms) const;
  void take(const FeatureMatrix& rows);
  void forget();
  // Normalised MFCC row k, clamped to the rows known (the ends replicated, as offline).
  const Eigen::RowVectorXd& row(long long k) const;

  const TalkingHeadModel& model_;
  const StreamNetwork* network_ = nullptr;
  CueOptions cues_;
  std::vector<int> ids_;
  MouthRange range_;
  MfccStream mfcc_;
  Eigen::RowVectorXd first_;               // row 0 (windows before the start replicate it)
  std::deque<Eigen::RowVectorXd> recent_;  // the last rows a window can reach
  std::size_t rows_ = 0, emitted_ = 0;
  bool finished_ = false;
};

// Raw little-endian 16-bit PCM as push() takes it (v / 32768): `talkhead stream` and the
// service's live streams read their bytes through this one rule, so their frames agree.
// `bytes` holds 2 * `samples` bytes; `out` is resized to `samples`.
void samples_of_s16le(const char* bytes, std::size_t samples, std::vector<float>& out);

// A media file's audio through `animator` in 40 ms pieces, each piece's frames handed to
// `emit` (then finish()'s); with `realtime`, a piece is pushed only when its audio would have
// been heard. InputError naming the file when it cannot be decoded.
void stream_media(StreamAnimator& animator, const MediaSource& media, bool realtime,
                  const std::function<void(const std::vector<StreamFrame>&)>& emit);

}  // namespace talkhead
