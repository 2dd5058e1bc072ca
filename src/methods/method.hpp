// What every synthesis method is: a way of turning a line's audio and phone labels into face
// parameters. Every method, the paper's SSGPDM algorithms included, implements Method; the
// one table of them (names, aliases, what they read, how they are trained and stored) is
// methods/registry.hpp.
//
// Contract: predict() takes a line's MFCC rows normalised as the model normalises them
// (frames x coefficients) and one phone per row, and returns frames x visual features in the
// talking head's normalised units. A Method is immutable after training or reading, predict()
// is const and safe to call from several threads, and its result does not depend on the
// number of threads. Inputs of another size than the method was trained on: InputError.
#pragma once
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "core/binary.hpp"

namespace talkhead {

// Synthesis settings. Only the SSGPDM's algorithms read them (the other methods have none).
struct SynthesisOptions {
  bool smoothness = true;       // section 4.2.3's term across state switches
  // Eq. (12): a run's first latent point has the prior N(mu, Sigma) of its state's training
  // runs' first points (Sgpdm::first_point_nll). Off by default: no gain on validation
  // (docs/methods.md).
  bool first_point_prior = false;
  double lowpass_hz = 4.0;      // zero-phase low-pass cutoff; 0 = off
  int iterations = 0;           // optimiser iterations per point/sequence; 0 = the model's (10)
  // Throws InputError("options", ...) unless 0 <= lowpass_hz < 12.5 (the 25 Hz Nyquist rate)
  // and iterations >= 0.
  void validate() const;
};

// What a trained method learns from: per sentence, normalised audio, visual features, phones.
struct MethodTrainingData {
  std::vector<Eigen::MatrixXd> audio, visual;
  std::vector<std::vector<std::string>> phones;
  // Empty, or one per sentence: its audio as another voice of the speaker would give it
  // (FrontEndOptions::voice_shifts), normalised as `audio`. The networks
  // learn from each copy too, with its sentence's visual features and phones; the other
  // methods ignore them.
  std::vector<Eigen::MatrixXd> other_voices;
};

// Sentences [first, end) of `d`, then each of them in its other voice, when `d` has them:
// what a network learns from (a sentence it holds out keeps its copy out too). Requires
// first <= end <= d.audio.size().
MethodTrainingData with_other_voices(const MethodTrainingData& d, std::size_t first, std::size_t end);

class Method {
 public:
  virtual ~Method() = default;
  // The method's name, a row of the registry's table.
  virtual std::string name() const = 0;
  virtual Eigen::MatrixXd predict(const Eigen::MatrixXd& audio, const std::vector<std::string>& phones,
                                  const SynthesisOptions& options) const = 0;
  // A short description of the chosen settings, e.g. "k=4 lambda=10".
  virtual std::string settings() const = 0;
  // Whether the method's sizes match a model of `audio_dims` coefficients and `params` visual
  // parameters (what predict() relies on; checked when a model file is read).
  virtual bool fits(Eigen::Index audio_dims, Eigen::Index params) const = 0;
  // How far predict()'s frame t looks: it depends only on the inputs of frames t-c..t+c (c the
  // value returned), so a long line can be predicted a piece at a time, each with c frames of
  // margin, and give the same frames. -1: on the whole line (a sequence model).
  virtual int context_frames() const = 0;
  // Appends the method's record to a model file (its name, then its parameters); the registry
  // row's read() reads it back. The SSGPDM's algorithms have no record of their own: their
  // state models are the talking head's own records (model/model_file.cpp), so they write
  // nothing.
  virtual void write(BinaryWriter& w) const = 0;
};

using MethodPtr = std::shared_ptr<const Method>;

// The phones of the training sentences, sorted; index alphabet.size() is "unseen".
std::vector<std::string> phone_alphabet(const MethodTrainingData& data);
// A phone alphabet in a method's record (count, then each phone), and back: at most 10000
// phones, or the reader fails naming the file.
void write_alphabet(BinaryWriter& w, const std::vector<std::string>& alphabet);
std::vector<std::string> read_alphabet(BinaryReader& r);
// The first `n` columns of normalised audio rows (the MFCC's lowest cepstra, c0 first); all
// of them when n is 0. InputError("network", ...) when n exceeds the columns.
Eigen::MatrixXd leading_coefficients(const Eigen::MatrixXd& audio, int n);
// How many columns those are (the same InputError when n exceeds them).
Eigen::Index leading_count(int n, Eigen::Index columns);
// A network record's coefficient count, 1..1000 (the record's reader fails otherwise).
int read_coefficient_count(BinaryReader& r);
// A network's training check: it may read 0 (all) or 1..`columns` coefficients
// (InputError("options", ...) otherwise).
void check_coefficients(int n, Eigen::Index columns);
// Per-frame inputs: the audio rows, or (one_hot) each frame's phone as a one-hot row over
// `alphabet` (sorted) plus a last column for a phone outside it.
Eigen::MatrixXd frame_inputs(const Eigen::MatrixXd& audio, const std::vector<std::string>& phones,
                             const std::vector<std::string>& alphabet, bool one_hot);

}  // namespace talkhead
