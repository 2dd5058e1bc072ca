// The paper's model (sections 4 and 5) as synthesis methods: a VLMM over per-frame phones
// whose states each own a shared GPDM of audio (MFCC) and visual (pose-normalised AAM)
// features, and Algorithms 1 and 2 that synthesise a face from them. SsgpdmVlmm holds the
// switching states and their state models (trained and stored with the talking head,
// model/train.cpp and model/model_file.cpp); SsgpdmMethod is one algorithm over them, the
// Method that the registry's ssgpdm-* rows name.
//
// The smoothness term, as read here: when the latent points of a run of frames of state pi_t
// are inferred, the visual features z_{t-1} already synthesised for the frame before the run
// (from the previous state's model, eq. 14) are added as an observation of the run's first
// latent point under pi_t's visual GP, i.e. the objective gains -log p(z_{t-1} | x_first,
// Z_pi_t, X_pi_t). This pulls the new state's first frame towards the previous frame's face,
// which is the continuity the paper asks of it (its formula names the previous state's GP and
// point, which would make the factor a constant of the optimisation).
//
// Contract: immutable once the talking head is trained or read; every function is const and
// may run concurrently; results do not depend on the number of threads. Every state without a
// model of its own uses its longest trained suffix state's (ultimately the start state's), so
// synthesis never lacks a model.
#pragma once
#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "methods/method.hpp"
#include "model/state_models.hpp"
#include "vlmm/vlmm.hpp"

namespace talkhead {

enum class Switching { vlmm, phoneme };
enum class SsgpdmAlgorithm { optimise, predict };

struct SsgpdmVlmm {
  Switching switching = Switching::vlmm;
  Vlmm vlmm;
  StateModels models;        // per state (read on first use when loaded from a file)
  std::vector<int> fallback;  // per state: the state whose model serves it
  // What the state models see of a frame: the normalised MFCC of frames t-k..t+k
  // (audio_context), then the visemes of frames t-K, t-K+step, ..., t+K (label_context, 0: off).
  int audio_context = 0, label_context = 0, label_step = 3;
  Eigen::Index visual_params = 0;  // the AAM's parameters
  Eigen::Index audio_dims = 0;     // MFCC coefficients per frame

  // Per frame, the VLMM state of its phones; `unseen` receives the number of frames whose
  // phone the model never saw.
  std::vector<int> frame_states(const std::vector<std::string>& phones, std::size_t* unseen) const;
  // The state models' inputs of each frame; row t depends on frames t-c..t+c only, c =
  // input_context(). `audio`: normalised MFCC rows, one phone per row.
  Eigen::MatrixXd state_inputs(const Eigen::MatrixXd& audio, const std::vector<std::string>& phones) const;
  int input_context() const { return std::max(audio_context, label_context); }
  // The width of state_inputs() for `audio_dims` MFCC coefficients.
  Eigen::Index input_width(Eigen::Index audio_dims) const;
  // The model serving state s (read from the file on first use).
  const gp::Sgpdm& sgpdm(int state) const { return models.at(static_cast<std::size_t>(fallback.at(state))); }
  // Visual features before the low-pass of frames whose state-model inputs are the rows of `Y`
  // and whose VLMM states are `states`, in whole runs of a state; `previous` is the raw
  // features of the frame before them (what the smoothness term holds the first run to),
  // null at a line's start.
  Eigen::MatrixXd synthesise_runs(const Eigen::MatrixXd& Y, const std::vector<int>& states,
                                  const Eigen::RowVectorXd* previous, SsgpdmAlgorithm algorithm,
                                  const SynthesisOptions& options) const;
  // A whole line: synthesise_runs() over it, then the low-pass. InputError for a line with no
  // frames, no speech, labels of another length, or audio of another width than audio_dims.
  Eigen::MatrixXd synthesise(const Eigen::MatrixXd& audio, const std::vector<std::string>& phones,
                             SsgpdmAlgorithm algorithm, const SynthesisOptions& options) const;
};

class SsgpdmMethod : public Method {
 public:
  SsgpdmMethod(std::shared_ptr<const SsgpdmVlmm> model, SsgpdmAlgorithm algorithm)
      : model_(std::move(model)), algorithm_(algorithm) {}
  std::string name() const override;
  Eigen::MatrixXd predict(const Eigen::MatrixXd& audio, const std::vector<std::string>& phones,
                          const SynthesisOptions& options) const override {
    return model_->synthesise(audio, phones, algorithm_, options);
  }
  std::string settings() const override;
  bool fits(Eigen::Index audio_dims, Eigen::Index params) const override {
    return audio_dims == model_->audio_dims && params == model_->visual_params;
  }
  int context_frames() const override { return -1; }  // runs and the low-pass span the line
  void write(BinaryWriter&) const override {}          // the state models are the model's records

  SsgpdmAlgorithm algorithm() const { return algorithm_; }
  const SsgpdmVlmm& model() const { return *model_; }

 private:
  std::shared_ptr<const SsgpdmVlmm> model_;
  SsgpdmAlgorithm algorithm_;
};

}  // namespace talkhead
