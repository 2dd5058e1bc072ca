// Internal to the pipeline: what Animator's whole-line and piece-at-a-time paths share.
#pragma once
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>

#include "core/csv.hpp"
#include "face/aam.hpp"
#include "pipeline/animation.hpp"

namespace talkhead {

// Calls the options' progress hook; throws Cancelled when it asks to stop.
void report_progress(const AnimateOptions& o, const std::string& stage, double fraction);

struct MethodChoice {
  std::string method, chosen_by;      // as Animation's
  std::optional<double> voice_ratio;  // as Animation's
  std::optional<double> frequency_warp;  // as Animation's: the phones are to be aligned again with it
};
// The method asked for, or the model's best for labels of this origin, with why it was chosen
// (an unknown name is InputError("method", ...): called before any work).
MethodChoice choose_method(const TalkingHeadModel& model, const std::string& asked, LabelOrigin origin);
// The same once the line's features are known: without a method asked for and with aligned
// labels, its voice judged (TalkingHeadModel::voice_ratio), and a voice unlike the speaker's
// (VoiceProfile::is_foreign) animated by the best method that hears no voice
// (TalkingHeadModel::default_method). Both paths of an Animator choose by it.
// With `choose_warp` (AnimateOptions::choose_frequency_warp), a voice so animated has its
// phones aligned again with the frequency warp, of 1 and kAlignmentWarps, at which the voice
// lies nearest the speaker's: `judged_audio_at(warp)` gives the MFCC the voice is judged on (the
// rows of `audio`) with the filterbank so warped. The profile tells a voice's formants higher
// or lower than the speaker's, not by how much; the warps were chosen on s1's validation
// sentences re-voiced (docs/methods.md).
inline constexpr double kAlignmentWarps[] = {0.88, 1.24};
using WarpedAudio = std::function<FeatureMatrix(double warp)>;
MethodChoice choose_method(const TalkingHeadModel& model, const std::string& asked, LabelOrigin origin,
                           const FeatureMatrix& audio, const std::vector<FrameLabel>& labels,
                           const WarpedAudio& judged_audio_at, bool choose_warp);

// The line's labels aligned again with `choice`'s frequency warp, when it has one other than
// that of `first` (the options of the line's first alignment), the media's audio read from its
// start; `labels` as they are otherwise, or when the warped alignment fails (with a warning;
// chosen_by then says so). Sets choice.frequency_warp to the warp the returned labels were
// aligned with, and leaves it unset for labels the aligner did not make (aligned_by_the_aligner).
std::vector<FrameLabel> labels_for_choice(MethodChoice& choice, std::vector<FrameLabel> labels,
                                          const LabelSource& source, const LabelerOptions& first,
                                          const MediaSource& media);

// Whether the line's phones come from the aligner (a transcript or word timings), which a
// frequency warp changes; phones read from a file or recognised are not aligned.
inline bool aligned_by_the_aligner(const LabelSource& source) {
  return source.kind == LabelSource::Kind::transcript || source.kind == LabelSource::Kind::align;
}

// An animation's two tables, params.csv and landmarks.csv, written a frame at a time, so that
// a line of any length needs memory for one row, not for the tables. add() frames in order;
// commit() renames both files into place; destroyed before commit(), it leaves neither file.
class FrameTables {
 public:
  FrameTables(const AppearanceModel& aam, const std::filesystem::path& out_dir);
  // The next frame: AAM parameters with the face offset added, the pose it is drawn at, the
  // VLMM state of its labels, and its landmarks (landmark_row of params and pose).
  void add(const Eigen::RowVectorXd& params, const Similarity& pose, int state, const Eigen::RowVectorXd& landmarks);
  void commit();

 private:
  const std::vector<int>& ids_;  // the AAM's points' dlib numbers
  CsvWriter params_, landmarks_;
  std::vector<double> row_;
  long long frame_ = 0;
};

// The AAM's points of `params` drawn at `pose`, flattened (x0, y0, x1, y1, ...).
Eigen::RowVectorXd landmark_row(const AppearanceModel& aam, const Eigen::RowVectorXd& params, const Similarity& pose);

}  // namespace talkhead
