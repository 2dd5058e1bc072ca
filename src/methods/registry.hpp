// The one table of synthesis methods: every way talkhead turns audio and phone labels into a
// face, each a row with its name, aliases, what it reads, and how it is trained and stored.
// The model, the CLI (`talkhead methods`, `synth --method`, eval), Python and the piecewise
// synthesis read this table only. Adding a method is one new file (a Method) and one row.
//
//   ssgpdm-<vlmm|phoneme>-<optimise|predict>  the paper's SSGPDM (model/ssgpdm_vlmm.hpp):
//       per-state shared GPDMs switched by a VLMM (or one state per phone), Algorithm 1
//       (sequential optimisation) or 2 (sequential prediction); its state models are the
//       talking head's own records, trained with it;
//   mean-face, window-regression, phone-regression  (regression.hpp);
//   voice-puppetry     Brand's HMM (voice_puppetry.hpp);
//   dnn-window, dnn-window-audio, dnn-window-phones  sliding-window networks (window_networks.hpp);
//   dnn-stream         the causal network for live audio (stream_network.hpp);
//   sgpdm-sparse       one whole-corpus SGPDM with inducing points (sparse_sgpdm.hpp).
//
// Contract: method_types() lists every row, in the order models hold and write them;
// find_method_type() takes a name or an alias; train_methods() is a function of the data and
// the options (not of the thread count); read_method() checks the record as every reader does.
#pragma once
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "audio/voice_shift.hpp"

#include "methods/method.hpp"
#include "methods/sparse_sgpdm.hpp"
#include "nn/conv_network.hpp"
#include "nn/window_network.hpp"

namespace talkhead {

// How the trained methods are trained (the SSGPDM's options are the talking head's).
struct MethodType;

struct MethodOptions {
  bool networks = true;                    // train dnn-window and dnn-window-audio
  nn::WindowNetworkOptions phone_network;  // dnn-window
  // dnn-window also sees the MFCC window: validation ACC 0.542 against 0.511 for phones alone
  // (docs/methods.md, "Sliding-window networks").
  bool phone_network_audio = true;
  nn::WindowNetworkOptions audio_network;  // dnn-window-audio
  // dnn-stream (stream_network.hpp): the MFCC of 2K - lookahead past frames and
  // `stream_lookahead` coming ones, one output frame per window; smaller than the others, it
  // is the live method.
  bool stream_network_on = true;
  // dnn-window-phones: dnn-window's network from the phones alone, what synth chooses for a
  // voice far from the speaker's (TalkingHeadModel::default_method): on s1's voice it loses
  // 0.028 validation ACC to dnn-window, but it follows every other voice as well as his
  // (espeak-ng's voices: lip r 0.70-0.74 against 0.49-0.54; docs/methods.md).
  bool phones_network_on = true;
  nn::WindowNetworkOptions stream_network = [] {
    nn::WindowNetworkOptions o;
    o.input_context = 8;
    o.output_context = 0;
    o.hidden = 256;
    o.depth = 2;
    return o;
  }();
  int stream_lookahead = 3;                // frames (120 ms)
  // dnn-conv: a temporal convolutional network over the utterance from dnn-window's inputs
  // (the phones and the MFCC); trained only when `train --methods` names it.
  nn::ConvNetworkOptions conv_network;
  // The three networks read the first N MFCC coefficients of each frame (c0, the log energy,
  // first; 0: all 20). The higher cepstra resolve the voice's harmonics, so with all 20 a
  // voice higher or deeper than the speaker's moves the mouth much less like the speaker's
  // own; the first 13 lose nothing on the speaker's voice (docs/methods.md, "Other voices").
  int network_coefficients = 13;
  // Other voices of the speaker for the three networks: each training utterance is learnt a
  // second time from its audio in one of these voices (audio/voice_shift.hpp; chosen by a
  // hash of the seed and its name). Empty: none; at most 16.
  std::vector<VoiceShift> voice_shifts;
  // sgpdm-sparse: off by default (it loses on validation, docs/methods.md "Why the SSGPDM
  // loses", and stores its training data: +37 MB on GRID's 250 sentences).
  bool sparse_sgpdm_on = false;
  SparseSgpdmOptions sparse_sgpdm;
  // `train --methods`: the registry names (no aliases) to train, overriding the flags above;
  // empty: what the flags ask for. The SSGPDM's rows name its state models (trained by the
  // talking head, model/talking_head.hpp: TrainOptions::trains_state_models).
  std::vector<std::string> only;
  // Whether a row is to be trained: named in `only`, or (when it is empty) wanted by the flags.
  bool trains(const MethodType& row) const;

  // The rule every client applies after setting options from its user: the two window
  // networks share one set of options (phone_network's) but each keeps its own input window;
  // the stream network keeps its own window and size and takes the shared training schedule
  // (dropout, learning rate and its schedule, weight decay, batch, epochs, patience); every network gets
  // `seed`.
  void share_network_options(std::uint64_t seed);
  // Every part's validate(); `only` names rows of the registry (InputError("--methods", ...)).
  void validate() const;
};

struct MethodType {
  std::string name;
  std::vector<std::string> aliases;  // other names `synth --method` takes for it
  std::string summary;               // one line, for `talkhead methods`
  bool reads_audio = true, reads_phones = false;
  // The SSGPDM's algorithms: synthesised from the talking head's state models, which
  // SynthesisResult::model_state names per frame. Their rows have no train/read/wanted.
  bool state_models = false;
  // The others: whether `options` ask for it, how it is trained and how its record is read
  // (after its name). `own_core`: it trains on one core, beside the other such methods.
  std::function<bool(const MethodOptions&)> wanted;
  std::function<MethodPtr(const MethodTrainingData& train, const MethodTrainingData& validation,
                          const MethodOptions& options)>
      train;
  std::function<MethodPtr(BinaryReader&)> read;
  bool own_core = false;
  // It learns from MethodTrainingData::other_voices too (the networks); training makes the
  // voices only when such a row is trained.
  bool learns_other_voices = false;
};

// A method that reads the phones and no sound: what a voice unlike the speaker's is animated
// by (TalkingHeadModel::default_method).
inline bool hears_no_voice(const MethodType& t) { return !t.reads_audio && t.reads_phones; }
// Every method, in the order a model holds them.
const std::vector<MethodType>& method_types();
// The row named `name` or with `name` among its aliases (the first such row), or null.
const MethodType* find_method_type(const std::string& name);
// Every row's name, comma-separated (for messages).
std::string method_type_list();

// Trains every trained method `options` ask for, in table order; `validation` picks their
// settings (may be empty: defaults are kept, and the networks stop early on the last tenth of
// the training sentences instead). `seconds`, if given, receives each one's training time.
std::vector<MethodPtr> train_methods(const MethodTrainingData& train, const MethodTrainingData& validation,
                                     const MethodOptions& options = {},
                                     std::vector<std::pair<std::string, double>>* seconds = nullptr);
// One row of the table trained (what train_methods() does for each): InputError naming the
// row when its training fails.
MethodPtr train_method(const MethodType& row, const MethodTrainingData& train, const MethodTrainingData& validation,
                       const MethodOptions& options);
// A trained method's record (its name, then what its row's read() reads); fails on a name no
// trained row has.
MethodPtr read_method(BinaryReader& r);

}  // namespace talkhead
