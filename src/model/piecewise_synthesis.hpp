// Synthesis of a long line a piece at a time, by any method (speech of any length in memory
// that does not grow with it): the caller asks for the frames in consecutive pieces and
// gives, on demand, the MFCC rows and labels of the frames each piece needs.
//
// How each kind of method is cut:
//   - a method whose frame t depends on frames t-c..t+c only (context_frames() >= 0: the window
//     networks, the ridge baselines, mean-face) is synthesised on the piece with c frames of
//     margin either side;
//   - the SSGPDM's methods: their raw features are made run by run in order (a run of one VLMM
//     state is one problem, held to the frame before it by the smoothness term), so pieces
//     end at run boundaries and carry the last frame; the zero-phase low-pass is run over the
//     piece with kFilterMargin raw frames either side (its impulse response has fallen below
//     1e-18 of its peak by then: a second-order Butterworth at 4 Hz of 25 Hz has poles of
//     radius 0.50);
//   - anything else (voice-puppetry's HMM, the whole-corpus sgpdm-sparse) is synthesised whole
//     at the first piece.
// Contract: the features equal those of TalkingHeadModel::animate() on the whole line to
// rounding (BLAS may order a product's sums by its row count; the filter's cut transients are
// below that). InputError as animate() (an unknown method, a line with no speech for the
// SSGPDM). Not thread-safe; the model must outlive it.
#pragma once
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "model/talking_head.hpp"

namespace talkhead {

struct LineInputs {
  FeatureMatrix audio;             // MFCC rows, as the front end gives them
  std::vector<FrameLabel> labels;  // one per row (phones; words are not read)
};
// Frames [first, last) of the line; `first` never goes back by more than a piece's margin.
using LineInputSource = std::function<LineInputs(std::size_t first, std::size_t last)>;

class PiecewiseSynthesis {
 public:
  static constexpr std::size_t kFilterMargin = 64;  // frames (2.6 s)

  // `line`: every frame's labels (for the VLMM states, which need the phones before a piece).
  PiecewiseSynthesis(const TalkingHeadModel& model, std::string method, SynthesisOptions options,
                     const std::vector<FrameLabel>& line, LineInputSource inputs);

  std::size_t frames() const { return states_.size(); }
  // Per frame: the VLMM state of its labels (SynthesisResult::frame_state).
  const std::vector<int>& states() const { return states_; }
  std::size_t unseen_phone_frames() const { return unseen_; }
  // Pose-normalised AAM parameters (SynthesisResult::params) of frames [first, last): `first`
  // is where the previous piece ended (0 at first), first < last <= frames().
  Eigen::MatrixXd params(std::size_t first, std::size_t last);

 private:
  Eigen::MatrixXd windowed(std::size_t first, std::size_t last);
  Eigen::MatrixXd ssgpdm(std::size_t first, std::size_t last);
  void raw_until(std::size_t end);  // the SSGPDM's raw features up to a run boundary >= end

  const TalkingHeadModel& model_;
  std::string method_;
  SynthesisOptions options_;
  LineInputSource inputs_;
  std::vector<int> states_;
  std::size_t unseen_ = 0;
  enum class Kind { window, ssgpdm, whole } kind_ = Kind::whole;
  const SsgpdmMethod* ssgpdm_ = nullptr;  // Kind::ssgpdm: the method, owned by the model
  int context_ = -1;
  std::size_t next_ = 0;
  Eigen::MatrixXd whole_;  // Kind::whole: the line's parameters
  // Kind::ssgpdm: raw features of frames [raw_first_, raw_first_ + raw_.rows()).
  Eigen::MatrixXd raw_;
  std::size_t raw_first_ = 0;
};

}  // namespace talkhead
