// The visual side of a corpus: prototype selection, AAM building on automatic markup, and the
// AAM fit of every frame of a sentence.
//
// Contract: select_prototypes is deterministic for a seed. fit_sentence tracks the face
// (dlib detection on the first frame where one is found, then the shape predictor inside the
// previous frame's box, re-detecting when the fit degrades), refines each frame by AAM search,
// and fills frames with no face from their nearest fitted neighbour (flagged in `failed`).
// A sentence with no face in any frame throws InputError naming the media file.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/cache.hpp"
#include "core/error.hpp"
#include "corpus/corpus.hpp"
#include "face/aam.hpp"
#include "face/landmarks.hpp"
#include "frontend/frontend.hpp"

namespace talkhead {

struct FrameRef {
  std::size_t sentence = 0;  // index into the sentence list
  std::size_t frame = 0;
  bool operator==(const FrameRef&) const = default;
};

struct PrototypeOptions {
  int per_phone = 4;        // frames drawn per phone class
  int silence = 4;          // frames drawn from silence
  std::uint64_t seed = 1;
  int unlabelled = 184;     // frames drawn at random when there are no labels
  // Throws InputError("options", ...) unless per_phone >= 1, silence >= 0, unlabelled >= 3.
  void validate() const;
};

// Draws prototype frames: `per_phone` of each phone seen in the labels (fewer if a phone has
// fewer frames), `silence` of SIL; with no labels at all, `unlabelled` frames at random.
std::vector<FrameRef> select_prototypes(const std::vector<SentenceData>& sentences, const PrototypeOptions& options);

struct AamBuildReport {
  std::size_t prototypes = 0;
  std::size_t no_face = 0;  // prototype frames skipped: the detector found no face
};

// Builds the AAM from the prototype frames of `media[i]` (parallel over sentences).
AppearanceModel build_appearance_model(const std::vector<std::filesystem::path>& media,
                                       const std::vector<FrameRef>& prototypes, const AamOptions& options,
                                       AamBuildReport* report = nullptr);

struct SentenceFit {
  Eigen::MatrixXd params;            // frames x combined parameters (not pose-normalised)
  std::vector<Similarity> poses;     // per frame
  std::vector<Shape> landmarks68;    // per frame: fitted points in dlib numbering (others from the detector)
  // Per frame: dlib's own 68 points (tracked from frame to frame, detected afresh where the
  // AAM's texture error says the track slid off), the face model's independent reference.
  std::vector<Shape> detected68;
  std::vector<bool> failed;          // frames with no face, filled from a neighbour
  double landmark_rmse = 0;          // px, fitted points vs detector, over frames with a face
  double psnr_db = 0;                // mean reconstruction PSNR inside the face
  std::size_t detections = 0;        // frames where the detector (not tracking) ran
};

// What fit_frames throws when no frame holds a face (a caller may go on without the video).
class NoFaceFound : public InputError {
 public:
  explicit NoFaceFound(const std::string& origin) : InputError(origin, "no face found in any frame") {}
};

// Frames between fresh face detections while tracking: a track carried frame to frame drifts
// over a long take (its box follows its own points), so every 3 s the face is detected
// afresh, as it was at the start of every GRID sentence (75 frames).
inline constexpr std::size_t kRedetectFrames = 75;

// A tracked face is taken as lost, and detected afresh, when its fit's texture error exceeds
// kLostTrackCeiling grey levels, or kLostTrackRatio times the frame before's and
// kLostTrackFloor. A good fit's error is about 3; a box tracked across a jump cut onto frames
// the scheduled detection missed slid off the face a frame at a time with an error near 24,
// while in 6000 tracked frames of GRID takes the error rose at most 2.5-fold from one frame to
// the next (from under 1.3 to under 3.1).
inline constexpr double kLostTrackCeiling = 40.0;
inline constexpr double kLostTrackRatio = 3.0;
inline constexpr double kLostTrackFloor = 8.0;

// Where a track of frames ends: the last frame's detector points and its fit's texture error.
struct FaceTrack {
  Shape points;
  double texture_rms = 0;
};

// Fits frames one at a time, in order: what fit_frames gives for the same frames, holding
// none of them after add() returns (a long take's fit needs memory for its parameters and
// points, not its pixels).
class FrameFitter {
 public:
  // `aam` and `detector` must outlive the fitter; `origin` names the media in errors.
  // `track`: where the track of earlier frames ended, its points and its fit's error (a block
  // of a take fitted apart, FrameFitter::track()); none for a video's first frame.
  FrameFitter(const AppearanceModel& aam, LandmarkDetector& detector, std::string origin,
              std::optional<FaceTrack> track = {});
  void add(const RgbImage& frame);
  // The fit of every frame added; InputError for none, NoFaceFound when none held a face.
  // The fitter is spent after it.
  SentenceFit finish();

  // For fitting a take's blocks of kRedetectFrames frames apart: whether the first frame's
  // fresh detection found no face (then the block's fit depends on the track it was given),
  // and where the track ends.
  bool first_detection_failed() const { return first_detection_failed_; }
  const std::optional<FaceTrack>& track() const { return previous_; }
  // Appends this fitter's frames to `whole` (a fitter of the frames before them); the same as
  // if `whole` had fitted them itself, given the track this one started from.
  void append_to(FrameFitter& whole) &&;

 private:
  const AppearanceModel& aam_;
  LandmarkDetector& detector_;
  std::string origin_;
  SentenceFit out_;                      // poses, points and flags so far (params below)
  std::vector<Eigen::VectorXd> params_;  // per frame
  std::optional<FaceTrack> previous_;    // the last frame's, where the track goes on
  // Per fitted frame, summed in frame order by finish(): the same bytes however the frames
  // were split into blocks.
  std::vector<double> rmse_, psnr_;
  bool first_detection_failed_ = false;
};

// The video's frames decoded and fitted one at a time (media/media.hpp's for_each_video_frame).
SentenceFit fit_sentence(const AppearanceModel& aam, const std::filesystem::path& media, LandmarkDetector& detector);
// The same fit, byte for byte, with its blocks of kRedetectFrames frames fitted on `threads`
// OpenMP threads (each with a detector of its own; 0: every core). Each block starts with a
// fresh detection, so it does not depend on the one before; a block whose first detection
// finds no face is fitted again from the track before it. Holds up to `threads` blocks of
// decoded frames at a time, at most 1 GiB of them (at 720p, 2.8 MB a frame: 0.4 GB for two
// blocks); when not even two blocks fit in that, or with one thread, it fits as fit_sentence.
SentenceFit fit_sentence_in_blocks(const AppearanceModel& aam, const std::filesystem::path& media, int threads);
SentenceFit fit_frames(const AppearanceModel& aam, const std::vector<RgbImage>& frames, LandmarkDetector& detector,
                       const std::string& origin);

// Cuts a fit to the `frames` its sentence's features have: the media policy trims a video
// longer than its audio to their overlap (media/media_policy.hpp). InputError naming `origin`
// when the fit has fewer frames than that.
void trim_to_frames(SentenceFit& fit, std::size_t frames, const std::string& origin);

// Per-sentence pose normalisation (section 3.2): subtracts each parameter's sequence mean;
// returns the mean, which renders the sequence back.
Eigen::RowVectorXd normalise_pose(Eigen::MatrixXd& params);

// A fit's bytes, exactly (the cache's record, and what a task hands on); read back with
// InputError naming `origin` for bytes that are not such a record.
std::string serialise_fit(const SentenceFit& fit);
SentenceFit deserialise_fit(const std::string& bytes, const std::string& origin);

// Fits (cached by media and model bytes) of sentences, in parallel with a progress bar (one
// sentence alone: its blocks in parallel, fit_sentence_in_blocks; the same bytes). A
// sentence that cannot be fitted throws, or with `errors` leaves an empty fit (no rows) and
// its "FILE: problem" in errors[i].
std::vector<SentenceFit> fit_sentences(const AppearanceModel& aam, const std::vector<std::filesystem::path>& media,
                                       const Cache& cache, std::vector<std::string>* errors = nullptr);

}  // namespace talkhead
