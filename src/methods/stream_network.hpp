// dnn-stream: a sliding-window network from the MFCC that sees only `lookahead` frames of the
// future, so that it can animate live audio. Frame u is predicted from the
// normalised MFCC of frames u - past() .. u + lookahead(): a window network of half-width K
// centred on frame u + lookahead - K, trained to give frame u (its targets shifted by
// K - lookahead frames), with one output frame per window (no averaging over future windows).
//
// Contract: as every Method; predict_window() of the rows a sentence's frame u sees (edges
// replicated: rows clamp(u - past() + j, 0, T - 1)) equals row u of predict() up to float
// rounding of the batched product, and depends on nothing else.
#pragma once
#include <algorithm>

#include "methods/method.hpp"
#include "nn/window_network.hpp"

namespace talkhead {

class StreamNetwork : public Method {
 public:
  // `coefficients`: it reads the first N MFCC coefficients of every frame (0: all).
  StreamNetwork(int lookahead, int coefficients, nn::WindowNetwork net);
  std::string name() const override { return "dnn-stream"; }
  std::string settings() const override;
  bool fits(Eigen::Index audio_dims, Eigen::Index params) const override;
  Eigen::MatrixXd predict(const Eigen::MatrixXd& audio, const std::vector<std::string>& phones,
                          const SynthesisOptions&) const override;
  void write(BinaryWriter& w) const override;
  int context_frames() const override { return std::max(past(), lookahead()); }

  int lookahead() const { return lookahead_; }
  int past() const { return 2 * net_.options().input_context - lookahead_; }
  // One frame from its past() + lookahead() + 1 rows of normalised audio, oldest first.
  Eigen::RowVectorXd predict_window(const Eigen::MatrixXd& window) const;

 private:
  int shift() const { return net_.options().input_context - lookahead_; }
  int lookahead_;
  int coefficients_;
  nn::WindowNetwork net_;
};

// `options.output_context` must be 0, 0 <= lookahead <= options.input_context and 0 <=
// coefficients <= the audio's columns (the first N MFCC coefficients it reads; 0: all)
// (InputError("options", ...)).
MethodPtr train_stream_network(const MethodTrainingData& train, const MethodTrainingData& validation,
                                 const nn::WindowNetworkOptions& options, int lookahead, int coefficients = 0);
// Reads the record write() made after the name.
MethodPtr read_stream_network(BinaryReader& r);

}  // namespace talkhead
