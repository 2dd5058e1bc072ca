// sgpdm-sparse: one SGPDM over the whole training corpus instead of one per VLMM
// state, made tractable by inducing points (gp/sparse_objective.hpp: the variational bound of
// Titsias 2009, O(N M^2)). The paper calls the full model intractable at O(N^3) on 250
// sentences; with M = 150 it trains in minutes.
//
// Its observation Y per frame: the normalised MFCC of frames t-A..t+A (A = audio_context) and,
// when label_context > 0, the one-hot visemes of frames t-L, t-L+step, ..., t+L. Synthesis is
// Algorithm 1 over the whole sentence: each frame starts at the training latent point of the
// nearest audio, the sequence is optimised under the audio GP and the dynamics, and eq. (14)
// gives the visual features.
//
// Contract: as every Method; training is a function of the data and the options.
#pragma once
#include "gp/sgpdm.hpp"
#include "methods/method.hpp"

namespace talkhead {

struct SparseSgpdmOptions {
  int inducing = 150;
  int latent_dim = 6;
  int iterations = 200;          // training optimiser iterations
  int inference_iterations = 20;  // sequence optimisation per sentence
  int audio_context = 0;
  int label_context = 12;
  int label_step = 3;
  // Throws InputError("options", ...) unless inducing >= 2, the dimension and the iteration
  // counts are in range, and the contexts are in 0..25 with a step in 1..25.
  void validate() const;
};

MethodPtr train_sparse_sgpdm(const MethodTrainingData& train, const SparseSgpdmOptions& options);
// Reads the record write() made after the name (already read by read_method).
MethodPtr read_sparse_sgpdm(BinaryReader& r);

}  // namespace talkhead
