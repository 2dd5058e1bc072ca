// The talking head of the paper (sections 4 and 5): a VLMM over per-frame phone labels whose
// states each own a shared GPDM of audio (MFCC) and visual (pose-normalised AAM) features,
// trained from a corpus, and synthesis of visual features for new speech.
//
// Contract: a TalkingHeadModel holds everything synthesis needs (AAM, the SSGPDM-VLMM of
// model/ssgpdm_vlmm.hpp, the trained methods of methods/registry.hpp, normalisations, a
// background frame) and is immutable after train() or load(); animate() is const and may run
// concurrently. Results do not depend on the number of threads.
#pragma once
#include <functional>
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "audio/voice_profile.hpp"
#include "core/task_graph.hpp"
#include "face/aam.hpp"
#include "frontend/coverage.hpp"
#include "frontend/frontend.hpp"
#include "frontend/visual.hpp"
#include "methods/registry.hpp"
#include "metrics/lip_measures.hpp"
#include "model/ssgpdm_vlmm.hpp"

namespace talkhead {

struct TrainOptions {
  Switching switching = Switching::vlmm;
  VlmmOptions vlmm;
  gp::SgpdmOptions sgpdm;
  AamOptions aam;
  PrototypeOptions prototypes;
  // Frames per state model: whole sub-sequences are drawn (fixed seed) up to this many frames.
  // 100 vs 200 on validation: ACC 0.339 vs 0.353 (one standard error) at half the training time.
  int max_frames_per_state = 100;
  // A state needs this many frames (and two sub-sequences) for a model of its own.
  int min_frames_per_state = 12;
  std::uint64_t seed = 1;
  bool pose_normalise = true;
  // With no validation sentences: validate on utterances held out of the training ones
  // (frontend/utterances.hpp's hold_out_utterances with `seed`; none when there are fewer
  // than kMinSentencesToHoldOut), as long takes are too few to hold whole files out.
  bool hold_out_utterances = false;
  // Audio context of the state models: Y is the standardised MFCC of frames t-k..t+k (k = 0:
  // the paper's single frame). Chosen on validation (docs/methods.md).
  int audio_context = 0;
  // Phonetic context of the state models: Y also holds the visemes (13 one-hot classes) of the
  // frames t-K, t-K+step, ..., t+K, so a state's GP sees the coming and the past phones as the
  // ridge baselines do. 0 = off (the paper: the state alone carries the phones).
  int label_context = 0;
  int label_step = 3;
  // The other methods' options: which are trained, the sliding-window networks' settings.
  MethodOptions methods;
  // Whether the state models (the SSGPDM's methods) are trained: always, unless
  // methods.only names other methods alone (`train --methods dnn-window`).
  bool trains_state_models() const;
  // Every part's validate(), and 2 <= min_frames_per_state <= max_frames_per_state. Throws
  // InputError("options", ...). train() calls it before any work.
  void validate() const;
  // Sets the paper's own configuration (sections 3-4), for reproducing it beside the best
  // one: SCG (the paper's optimiser) for the state models, 4 prototypes per phone plus 1 of
  // silence, VLMM switching, and, where the defaults already are the paper's, set again so
  // that this stays the paper's if a default changes: 6-D latent space, dynamics SNR 100, PCA
  // initialisation, one MFCC frame and no viseme context per state, no back-constraints,
  // exact GPs. Other fields are left as they are (the paper does not say: the 100-frame cap
  // per state model, the iteration budget, the seeds, the other methods).
  void use_paper_configuration();
};

// How one state model's training went (for diagnosing the SSGPDM's training).
struct StateTrainReport {
  int state = 0;
  int frames = 0, sequences = 0;
  int iterations = 0, evaluations = 0;
  bool converged = false;  // stopped by the tolerance, not the iteration limit
  double initial_objective = 0, final_objective = 0;
};

struct TrainReport {
  std::size_t sentences = 0, frames = 0, states = 0, trained = 0, fallen_back = 0, no_face_frames = 0;
  // What training counted in: the sentences, a long take cut into several (frontend/utterances.hpp).
  std::size_t utterances = 0;
  DataCoverage coverage;          // of the training utterances (not the held-out ones)
  std::vector<FileSpeech> files;  // each training file's speech, in training order
  double seconds = 0;             // everything
  double frontend_seconds = 0;    // AAM build and fits (cached fits are fast)
  double sgpdm_seconds = 0;       // the per-state SGPDMs
  double scoring_seconds = 0;     // every method on the validation sentences
  std::vector<std::pair<std::string, double>> method_seconds;  // each trained method's
  std::vector<StateTrainReport> state_models;  // every trained state, in state order
  // Every task of the training graph (model/training_graph.hpp), as it ran. The stage
  // figures above are sums of their tasks' seconds, which may have run side by side.
  std::vector<TaskTiming> tasks;
  // The training sentences held out to validate when no validation split was given.
  std::vector<std::string> held_out;
  bool held_out_utterances = false;  // held_out names utterances cut from the takes (NAME@FIRST)
};

// Where a sentence's phone labels came from: its transcript or alignment, or phone recognition.
enum class LabelOrigin { aligned, recognised };
const char* to_string(LabelOrigin origin);

// A method's score on the validation sentences, measured at training and stored in the model:
// what synthesis without a named method chooses by.
struct MethodScore {
  std::string method;
  LabelOrigin labels = LabelOrigin::aligned;
  double acc = 0, amse = 0;
  std::size_t sentences = 0;
  LipScore lips;  // means over the sentences (lip_measures.hpp); unknown in files before version 11
};

struct SynthesisResult {
  std::string method;                   // the method that made it
  std::vector<int> frame_state;         // per frame: the VLMM state of its labels
  std::vector<int> model_state;         // per frame: the state whose SGPDM was used (after fallback); -1
                                        // for a method without state models
  Eigen::MatrixXd features;             // frames x params, normalised units (as ground truth)
  Eigen::MatrixXd params;               // frames x params, AAM combined parameters (pose-normalised)
  std::size_t unseen_phone_frames = 0;  // frames whose phone the model never saw
};

class TalkingHeadModel {
 public:
  // `sentences`: prepared training data; `media`: their media files (same order).
  // `validation` (may be empty) chooses the methods' settings and stops the networks. The
  // methods' validation scores are measured by the caller (pipeline/training.hpp).
  static TalkingHeadModel train(const std::vector<SentenceData>& sentences,
                                const std::vector<std::filesystem::path>& media, const TrainOptions& options,
                                const Cache& cache, TrainReport* report = nullptr,
                                const std::vector<SentenceData>& validation = {},
                                const std::vector<std::filesystem::path>& validation_media = {});

  // Synthesis by any method the model holds (methods(); a name or an alias of the registry):
  // the SSGPDM's algorithms use `options`, the other methods ignore them. InputError("method",
  // ...) for a name it does not hold, InputError naming the model file for non-finite output.
  SynthesisResult animate(const std::string& method, const FeatureMatrix& audio,
                          const std::vector<FrameLabel>& labels, const SynthesisOptions& options = {}) const;
  // animate() by the paper's method: ssgpdm-<switching>-optimise (Algorithm 1).
  SynthesisResult synthesize(const FeatureMatrix& audio, const std::vector<FrameLabel>& labels,
                             const SynthesisOptions& options = {}) const;
  // The method the model holds under `name` (its name or an alias): InputError("method", ...)
  // listing the model's methods otherwise.
  const Method& method(const std::string& name) const;
  // The same, or null.
  const Method* find_method(const std::string& name) const;
  // The frames either side a method's frame t depends on (Method::context_frames): a
  // sentence animated a piece at a time with this margin gives the same frames, except for
  // SynthesisResult::frame_state, which needs the labels before the piece (frame_states()).
  // -1 for a method that needs the whole sentence; InputError as method().
  int context_frames(const std::string& method) const { return this->method(method).context_frames(); }
  // Per frame, the VLMM state of the labels (SynthesisResult::frame_state); `unseen` receives
  // the number of frames whose phone the model never saw.
  std::vector<int> frame_states(const std::vector<FrameLabel>& labels, std::size_t* unseen) const;
  // What the state models see of each frame (SsgpdmVlmm::state_inputs of the normalised MFCC).
  Eigen::MatrixXd state_audio(const FeatureMatrix& audio, const std::vector<FrameLabel>& labels) const;
  const SsgpdmVlmm& ssgpdm() const { return *ssgpdm_; }
  // Every method's name, in the registry's order: "ssgpdm-<vlmm|phoneme>-<optimise|predict>",
  // then the trained ones'.
  std::vector<std::string> methods() const;
  // The methods with records of their own in the model file (all but the SSGPDM's), in order.
  const std::vector<MethodPtr>& trained_methods() const { return trained_; }
  // Validation scores stored at training (empty for a model trained without validation).
  const std::vector<MethodScore>& method_scores() const { return method_scores_; }
  // Stores scores measured on validation sentences (eval/evaluate.hpp's score_methods), before
  // the model is shared; InputError("method scores", ...) for a method the model does not hold.
  void set_method_scores(std::vector<MethodScore> scores);
  // The method with the best stored validation ACC for labels of this origin; without scores,
  // paper_method(), or for a model without state models the first method it holds (in
  // registry order).
  // `foreign_voice` (voice_profile().is_foreign(voice_ratio(...))): with labels from a
  // transcript or alignment, the best by the same scores among the methods that hear no voice
  // (hears_no_voice(): dnn-window-phones, phone-regression), when the model holds one with a
  // score: the phones were found in the speech, but the voice would drive the audio methods
  // worse than its words drive the face.
  std::string default_method(LabelOrigin labels, bool foreign_voice = false) const;
  // How the speaker's voice profile judges a line (audio/voice_profile.hpp): the ratio of its
  // distance to the speaker's own, over the speech frames (those whose label is not SIL) of
  // its first kVoiceJudgedFrames (a minute), so that a line judges alike whole or in pieces;
  // nullopt for a model without a calibrated profile (before version 13, or trained without
  // held-out utterances) or for less than a second of speech there.
  static constexpr std::size_t kVoiceJudgedFrames = 1500;
  std::optional<double> voice_ratio(const FeatureMatrix& audio, const std::vector<FrameLabel>& labels) const;
  const VoiceProfile& voice_profile() const { return voice_; }
  // The rows of `audio` whose label is a phone, not SIL (what voice_ratio() and the profile's
  // training judge a voice by); rows past either's end are not read.
  static Eigen::MatrixXd speech_frames(const FeatureMatrix& audio, const std::vector<FrameLabel>& labels);
  // Whether it holds the SSGPDM (state models); a model trained with `--methods` naming
  // other methods alone does not.
  bool has_state_models() const;
  // The paper's method for this model's switching: ssgpdm-<vlmm|phoneme>-optimise (Algorithm 1).
  std::string paper_method() const;

  // Ground truth of a sentence in the model's units: AAM fit, pose-normalised, scaled.
  // `fit` returns the raw fit too (for rendering and landmarks).
  Eigen::MatrixXd ground_truth(const SentenceFit& fit) const;
  // MFCC rows standardised as the model's methods see them (InputError("audio features", ...)
  // for another coefficient count).
  Eigen::MatrixXd normalise_audio(const FeatureMatrix& audio) const;
  // AAM parameters (pose-normalised) of normalised features; InputError naming the model file
  // when they are not finite.
  Eigen::MatrixXd to_params(const Eigen::MatrixXd& features) const;

  // Visual features (normalised units) of the state models' training frames: a sample of the
  // speaker's training video, thinned evenly to at most kReferenceFrames rows. Kept in the
  // model file, so it needs no state model read.
  static constexpr std::size_t kReferenceFrames = 4000;
  const Eigen::MatrixXd& reference_features() const;

  // How well the AAM fits the speaker's own training videos: each training sentence's mean
  // fit PSNR (dB, inside the face), sorted; empty for a model file of version 7.
  const std::vector<double>& training_fit_psnr() const { return training_fit_psnr_; }
  // The fit PSNR below which a video's face is not taken for the model's speaker: the 10th
  // percentile of training_fit_psnr() less kFaceMarginDb (none for an empty one). The margin
  // was chosen on s1's validation videos (docs/reliability.md): they fit at 37.7-39.1 dB
  // against a threshold of 31.2, while the same videos mirrored, recoloured or stretched fit
  // at 22-28 dB.
  static constexpr double kFaceMarginDb = 7.0;

  // The versions of talkhead and the libraries that shaped the model's numbers, as its
  // training recorded them (model/versions.hpp); empty for a model file before version 10.
  const std::map<std::string, std::string>& built_with() const { return built_with_; }
  std::optional<double> face_psnr_threshold() const;

  const AppearanceModel& aam() const { return aam_; }
  const Vlmm& vlmm() const { return ssgpdm_->vlmm; }
  Switching switching() const { return ssgpdm_->switching; }
  int audio_context() const { return ssgpdm_->audio_context; }
  int label_context() const { return ssgpdm_->label_context; }
  std::size_t state_count() const { return ssgpdm_->models.size(); }
  // The state whose SGPDM serves state s (s itself when it has one).
  int model_of(int state) const { return ssgpdm_->fallback[state]; }
  // Read from the model file on first use (state_models.hpp): InputError naming the file when
  // a state's record turns out damaged then.
  const gp::Sgpdm& sgpdm(int state) const { return ssgpdm_->sgpdm(state); }
  // Mean of the training sentences' pose means: the face offset for speech without video.
  const Eigen::RowVectorXd& mean_offset() const { return mean_offset_; }
  const RgbImage& background() const { return background_; }
  const Similarity& background_pose() const { return background_pose_; }
  // The background frame's 68 points (dlib's markup at training), or no rows when no face was
  // detected there. The model's own points move with the synthesis; the others stay here.
  const Shape& background_landmarks() const { return background_landmarks_; }
  // All 68 points of a synthesised frame drawn at `pose`: `params` (with the face offset) by
  // the AAM, the points the AAM lacks from background_landmarks() moved from the background
  // pose to `pose`; without background landmarks, NaN for the points the AAM lacks. The rule
  // of every 68-point output: Python's landmarks, and live frames (which, for a model without
  // background landmarks, give the AAM's points alone: JSON has no NaN). landmarks.csv holds
  // the AAM's points only.
  Shape landmarks68(const Eigen::RowVectorXd& params, const Similarity& pose) const;
  // The same on the background frame.
  Shape landmarks68(const Eigen::RowVectorXd& params) const { return landmarks68(params, background_pose_); }
  // The points every JSON output gives (live frames, the service's frames; JSON has no NaN):
  // all 68 for a model with background landmarks (every model this talkhead trains), else the
  // AAM's points alone. output_landmarks() are their (x, y) at `pose`, in that order.
  std::vector<int> output_landmark_ids() const;
  Shape output_landmarks(const Eigen::RowVectorXd& params, const Similarity& pose) const;

  void save(const std::filesystem::path& path) const;
  // The model file's bytes (what save() writes).
  std::string bytes() const;
  // The model file, its model record checked by its checksum; the state models' records are
  // left in the file, held open, and read on first use (state_models.hpp), each checked by its
  // own checksum and the checks read() makes.
  static TalkingHeadModel load(const std::filesystem::path& path);
  // A model file's bytes, every part read now; errors name `origin`. Every index and size synthesis
  // relies on is checked here (states against models and fallbacks, AAM triangles against its
  // points, predictor, method and normalisation sizes, finite numbers), so a file that
  // loads can be synthesised from without reading out of bounds; a model whose numbers still
  // give non-finite output makes animate() throw InputError naming the file.
  static TalkingHeadModel read(std::string_view bytes, const std::string& origin);

 private:
  // read(), the state models' records left in `file` (whose bytes `bytes` are) when it is given.
  static TalkingHeadModel read(std::string_view bytes, const std::string& origin,
                               const std::shared_ptr<const OpenFile>& file);

 private:
  friend class TrainingSteps;  // the training's tasks (model/training_graph.cpp) build a model in parts
  // methods_ from the SSGPDM's algorithms and trained_, in the registry's order.
  void assemble_methods(bool state_models);  // the SSGPDM's methods first when it has state models
  // reference_features() drawn from the state models: at most max_frames rows (0: all).
  Eigen::MatrixXd sample_training_frames(std::size_t max_frames) const;
  // Rows k * total / n (k < n = min(total, max_rows); 0: all) of parts whose rows are counted
  // in order: sizes[p] rows in part p, row(p, r) each one. Every sample of training frames.
  static Eigen::MatrixXd evenly_sampled(const std::vector<std::size_t>& sizes, Eigen::Index cols,
                                        std::size_t max_rows,
                                        const std::function<Eigen::RowVectorXd(std::size_t, std::size_t)>& row);

  std::shared_ptr<SsgpdmVlmm> ssgpdm_ = std::make_shared<SsgpdmVlmm>();  // shared with its methods
  AppearanceModel aam_;
  Eigen::RowVectorXd audio_mean_, audio_sd_;
  double visual_scale_ = 1;                       // AAM params / scale = features
  Eigen::RowVectorXd mean_offset_;
  bool pose_normalise_ = true;
  RgbImage background_;
  Similarity background_pose_;
  Shape background_landmarks_;                    // 68 x 2, or 0 rows
  std::vector<MethodPtr> trained_;                // the methods with records of their own
  std::vector<MethodPtr> methods_;                // every method, in the registry's order
  std::vector<MethodScore> method_scores_;
  Eigen::MatrixXd reference_;                     // reference_features()
  std::vector<double> training_fit_psnr_;         // training_fit_psnr()
  std::map<std::string, std::string> built_with_;  // built_with()
  VoiceProfile voice_;                            // voice_profile()
  std::string origin_ = "model";  // the file it was loaded from, for errors
};

}  // namespace talkhead
