// talkhead: speech-driven facial animation (Deena, Hou & Galata 2010, and sliding-window
// networks). This is the library's one public header: what the CLI, the Python module and an
// external program include. Build against the installed package with CMake:
//
//   find_package(talkhead REQUIRED)                 # after `cmake --install build --prefix P`
//   target_link_libraries(app PRIVATE talkhead::talkhead)
//
// and animate a line with a trained model (`talkhead train`, or the demo's out/demo/model.thm):
//
//   #include <talkhead/talkhead.hpp>
//
//   const auto animator = talkhead::Animator::load("model.thm");
//   const talkhead::LabelSource words{talkhead::LabelSource::Kind::transcript, "bin blue at f two now"};
//   const talkhead::Animation a = animator.animate("line.wav", words);   // the model's best method
//   // a.params: frames x P AAM parameters; a.landmarks: frames x 2*points pixels; a.method
//   animator.write(a, "line.wav", "out/");   // params.csv, landmarks.csv, video.mp4
//
// Every call that reads user input throws talkhead::InputError ("FILE: problem") for bad
// input; options structs have defaults and a validate(). The pieces:
//   Animator, Animation, AnimateOptions   pipeline/animator.hpp: one line in, a face out
//   synthesize_to_directory, SynthRequest pipeline/directory_synthesis.hpp: `synth` as a call
//   StreamAnimator                        pipeline/stream.hpp: live audio, a frame per 40 ms
//   lip_sync_of_media, write_exports      pipeline/lip_sync.hpp: cues, visemes, mouth controls
//   train_from_corpus, TrainRequest       pipeline/training.hpp: `train` as a call
//   evaluate                              eval/evaluate.hpp: the paper's AMSE and ACC
//   method_types, MethodType              methods/registry.hpp: every synthesis method
//   mfcc_of_media, Labeler                audio/features.hpp, phonetics/labeler.hpp: MFCC, phones
//   *_json                                pipeline/reports.hpp: the CLI's JSON
//   label_media, render_on_media          pipeline/media_tools.hpp: a media file's phones, faces drawn
//   read_params_csv                       pipeline/params_csv.hpp: params.csv back
#pragma once

#include "audio/features.hpp"
#include "core/error.hpp"
#include "methods/registry.hpp"
#include "phonetics/labeler.hpp"
#include "pipeline/animator.hpp"
#include "pipeline/batch.hpp"
#include "pipeline/directory_synthesis.hpp"
#include "pipeline/lip_sync.hpp"
#include "pipeline/media_tools.hpp"
#include "pipeline/params_csv.hpp"
#include "pipeline/prepared_split.hpp"
#include "pipeline/reports.hpp"
#include "pipeline/stream.hpp"
#include "pipeline/training.hpp"
#include "model/versions.hpp"
