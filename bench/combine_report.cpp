// Validation figures of a method's output combined or smoothed (docs/methods.md, "Smoothing and
// ensembles: tried, not adopted"): what `talkhead eval` reports for the method, with its
// normalised features first changed as asked.
//
//   build/bin/combine_report MODEL CORPUS SPLIT [--method NAME] [--recognize]
//                            [--mix METHOD:W] [--with MODEL2]... [--lowpass HZ]
//
//   --mix METHOD:W   (1 - W) of the method's features plus W of METHOD's (same model)
//   --with MODEL2    the mean with MODEL2's same method (a model of the same AAM: another seed)
//   --lowpass HZ     the zero-phase low-pass of the SSGPDM's synthesis (model/filter.hpp), last
//
// Prints one line: sentences, ACC, inner-lip opening r over speech frames and width r against
// dlib's tracks of the videos (SentenceScore, as eval --json's `acc` and `lips`).
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/cache.hpp"
#include "core/error.hpp"
#include "core/frame_rate.hpp"
#include "eval/evaluate.hpp"
#include "frontend/visual.hpp"
#include "model/filter.hpp"
#include "pipeline/prepared_split.hpp"

using namespace talkhead;

namespace {

struct Request {
  std::string method = "dnn-window", mix_method;
  double mix_weight = 0, lowpass_hz = 0;
  bool recognize = false;
  std::vector<std::string> with;
};

Eigen::MatrixXd combined(const TalkingHeadModel& model, const std::vector<TalkingHeadModel>& others,
                         const SentenceData& s, const Request& r) {
  const auto features = [&](const TalkingHeadModel& m, const std::string& method) {
    return m.animate(method, s.audio, s.labels, {}).features;
  };
  Eigen::MatrixXd f = features(model, r.method);
  if (!r.mix_method.empty()) f = (1 - r.mix_weight) * f + r.mix_weight * features(model, r.mix_method);
  if (!others.empty()) {
    for (const auto& o : others) f += features(o, r.method);
    f /= static_cast<double>(others.size() + 1);
  }
  return r.lowpass_hz > 0 ? zero_phase_lowpass(f, r.lowpass_hz, kFrameRate) : f;
}

}  // namespace

int main(int argc, char** argv) {
  const char* usage =
      "usage: combine_report MODEL CORPUS SPLIT [--method NAME] [--recognize] [--mix METHOD:W] [--with MODEL2]... "
      "[--lowpass HZ]\n";
  if (argc < 4) {
    std::fputs(usage, stderr);
    return 2;
  }
  Request r;
  for (int i = 4; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--recognize") {
      r.recognize = true;
    } else if (a == "--method" && has_value) {
      r.method = argv[++i];
    } else if (a == "--with" && has_value) {
      r.with.push_back(argv[++i]);
    } else if (a == "--lowpass" && has_value) {
      r.lowpass_hz = std::atof(argv[++i]);
    } else if (a == "--mix" && has_value) {
      const std::string v = argv[++i];
      const auto colon = v.find(':');
      if (colon == std::string::npos) {
        std::fputs(usage, stderr);
        return 2;
      }
      r.mix_method = v.substr(0, colon);
      r.mix_weight = std::atof(v.c_str() + colon + 1);
    } else {
      std::fprintf(stderr, "combine_report: unknown option %s\n%s", a.c_str(), usage);
      return 2;
    }
  }
  try {
    const TalkingHeadModel model = TalkingHeadModel::load(argv[1]);
    std::vector<TalkingHeadModel> others;
    for (const auto& path : r.with) others.push_back(TalkingHeadModel::load(path));
    const Cache cache(Cache::default_dir());
    const PreparedSplit test = prepare_split(argv[2], argv[3], {}, cache, false, r.recognize);
    std::vector<SentenceFit> fits = fit_sentences(model.aam(), test.media, cache);
    std::vector<SentenceScore> scores(test.sentences.size());
    for (std::size_t i = 0; i < test.sentences.size(); ++i) {
      trim_to_frames(fits[i], test.sentences[i].frames, test.media[i].string());
      scores[i] = score(model, fits[i], combined(model, others, test.sentences[i], r), test.sentences[i].labels);
    }
    const MethodSummary s = summarise(r.method, scores);
    std::printf("%zu sentences: ACC %.4f, lip opening r over speech frames %.3f, width r %.3f\n", s.sentences, s.acc,
                s.lips.opening_cc_speech, s.lips.width_cc);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "combine_report: %s\n", e.what());
    return 1;
  }
  return 0;
}
