// Sliding-window networks as synthesis methods (Taylor et al., SIGGRAPH 2017):
//   dnn-window        from a window of per-frame phone one-hots (optionally with the MFCC);
//   dnn-window-audio  from a window of the model's normalised MFCC, for speech without text;
//   dnn-window-phones from the phones alone, for a voice that is not the speaker's (a
//                     text-to-speech voice): what the sound says of the mouth is the speaker's.
// Each network stops early on the validation sentences (when there are none, on the last
// tenth of the training sentences, which it then does not train on).
//
// Contract: as every Method; the result is a function of the data and the options (seed
// included), whatever the number of threads.
#pragma once
#include <string>

#include "methods/method.hpp"
#include "nn/conv_network.hpp"
#include "nn/window_network.hpp"

namespace talkhead {

// `name` is "dnn-window", "dnn-window-audio" or "dnn-window-phones"; `phones_with_audio`: dnn-window sees the MFCC
// window beside the phones; `coefficients`: the network reads the first N MFCC coefficients
// of every frame (0: all; InputError("options", ...) beyond the audio's columns).
MethodPtr train_window_network(const std::string& name, const MethodTrainingData& train, const MethodTrainingData& validation,
                                 const nn::WindowNetworkOptions& options, bool phones_with_audio = false,
                                 int coefficients = 0);
// Reads the record write() made after the name (already read by read_method).
MethodPtr read_window_network(const std::string& name, BinaryReader& r);

// dnn-conv: a temporal convolutional network (nn/conv_network.hpp) from dnn-window's inputs,
// the phones and the first `coefficients` MFCC coefficients (0: all); held-out utterances as
// for the window networks.
MethodPtr train_conv_network(const MethodTrainingData& train, const MethodTrainingData& validation,
                             const nn::ConvNetworkOptions& options, int coefficients = 0);
MethodPtr read_conv_network(BinaryReader& r);

}  // namespace talkhead
