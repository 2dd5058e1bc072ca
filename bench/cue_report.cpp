// Mouth-cue report over a corpus split (the acceptance figures of docs/results.md).
//
//   build/bin/cue_report MODEL CORPUS SPLIT [--recognize] [--method NAME] [--audio-dir DIR]
//                        [--open-c X --open-d X --round-e X --round-f X]
//
// For every sentence of SPLIT with a GRID .align: the phones by forced alignment of its word
// timings (or by recognition with --recognize), the cues from the phones alone and from the
// model's synthesised mouth (`talkhead cues` without and with --model), and the AAM fit of
// its video as the real mouth. Reports, for both kinds of cues:
//  - silence: frames 3 or more frames from a phone boundary inside silence that are X,
//  - P B M frames that are A, F V frames that are G,
//  - the correlation over speech frames (pooled over the split) of the shapes' openness
//    (X, A = 0 < B < E, F, G, H < C < D) with the real inner-lip opening,
// and the correlation of the synthesised lip opening itself with the real one. With
// --audio-dir, each sentence is heard from DIR/NAME.wav instead of its video's sound (another
// voice of the same length, as bench/shifted-voices makes), against the same real mouth.
// Sentences run in parallel (OpenMP); figures do not depend on the thread count.
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "core/error.hpp"
#include "core/frame_rate.hpp"
#include "corpus/corpus.hpp"
#include "frontend/visual.hpp"
#include "pipeline/animator.hpp"
#include "pipeline/lip_sync.hpp"

using namespace talkhead;

namespace {

struct Frames {
  std::vector<std::string> phone;
  std::vector<char> from_phones, from_model;
  std::vector<double> real_open, synth_open;
};

char shape_at(const std::vector<MouthCue>& cues, double t) {
  for (const auto& c : cues)
    if (c.start <= t && t < c.end) return c.shape;
  return cues.back().shape;
}

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) ma += a[i] / n, mb += b[i] / n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0.0;
}

Frames sentence_frames(const Animator& animator, const MouthRange& range, const SentenceFiles& s, bool recognize,
                       const CueOptions& cues, const std::string& method, const std::string& audio_dir) {
  const LabelSource source = recognize ? LabelSource{} : LabelSource::from_file(*s.align);
  AnimateOptions o;
  o.method = method;
  o.render = false;
  const std::filesystem::path heard =
      audio_dir.empty() ? s.media : std::filesystem::path(audio_dir) / (s.media.stem().string() + ".wav");
  const Animation a = animator.animate(heard, source, o);
  // The real mouth is the video's, whatever voice is heard (the animator's fit of it).
  std::optional<SentenceFit> truth = a.truth;
  if (heard != s.media) {
    LandmarkDetector detector;
    truth = fit_sentence(animator.model().aam(), s.media, detector);
  }
  if (!truth) throw InputError(s.media.string(), "no fit of the video");
  if (truth->landmarks68.size() < a.input.labels.size())
    throw InputError(heard.string(), "is longer than the video " + s.media.string());
  const LipSync model = lip_sync_of_animation(a, animator.model(), range, cues);
  const LipSync phones = lip_sync_of_media(heard, source, {}, cues);
  std::vector<int> ids(68);
  for (int i = 0; i < 68; ++i) ids[i] = i;
  Eigen::MatrixXd real(truth->landmarks68.size(), 136);
  for (std::size_t k = 0; k < truth->landmarks68.size(); ++k)
    for (int i = 0; i < 68; ++i) real.block(static_cast<Eigen::Index>(k), 2 * i, 1, 2) = truth->landmarks68[k].row(i);
  const Eigen::MatrixXd real_m = measure_mouth(real, ids), synth_m = mouth_measures(animator.model(), a.synthesis.params);
  Frames f;
  for (std::size_t k = 0; k < a.input.labels.size(); ++k) {
    const double t = (static_cast<double>(k) + 0.5) / kFrameRate;
    f.phone.push_back(a.input.labels[k].phone);
    f.from_phones.push_back(shape_at(phones.track.mouth, t));
    f.from_model.push_back(shape_at(model.track.mouth, t));
    f.real_open.push_back(real_m(static_cast<Eigen::Index>(k), kLipOpening));
    f.synth_open.push_back(synth_m(static_cast<Eigen::Index>(k), kLipOpening));
  }
  return f;
}

struct Tally {
  long silence = 0, silence_x = 0, pbm = 0, pbm_a = 0, fv = 0, fv_g = 0;
  std::vector<double> openness, real;
};

void count(Tally& t, const Frames& f, const std::vector<char>& shapes) {
  const std::size_t n = f.phone.size();
  for (std::size_t k = 0; k < n; ++k) {
    const std::string& p = f.phone[k];
    if (p == "SIL") {
      bool inside = true;
      for (std::size_t j = k >= 3 ? k - 3 : 0; j <= std::min(n - 1, k + 3); ++j) inside = inside && f.phone[j] == "SIL";
      if (inside) t.silence++, t.silence_x += shapes[k] == 'X';
      continue;
    }
    if (p == "P" || p == "B" || p == "M") t.pbm++, t.pbm_a += shapes[k] == 'A';
    if (p == "F" || p == "V") t.fv++, t.fv_g += shapes[k] == 'G';
    t.openness.push_back(shape_openness(shapes[k]));
    t.real.push_back(f.real_open[k]);
  }
}

void print(const char* name, const Tally& t) {
  auto pct = [](long a, long b) { return b ? 100.0 * static_cast<double>(a) / static_cast<double>(b) : 0.0; };
  std::printf("%-12s X in silence %5.1f%% (%ld/%ld)  A of P B M %5.1f%% (%ld/%ld)  G of F V %5.1f%% (%ld/%ld)  "
              "openness r %.3f over %zu speech frames\n",
              name, pct(t.silence_x, t.silence), t.silence_x, t.silence, pct(t.pbm_a, t.pbm), t.pbm_a, t.pbm,
              pct(t.fv_g, t.fv), t.fv_g, t.fv, correlation(t.openness, t.real), t.real.size());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: cue_report MODEL CORPUS SPLIT [--recognize] [--method NAME] [--audio-dir DIR] "
                         "[--open-c X --open-d X --round-e X --round-f X]\n");
    return 2;
  }
  bool recognize = false;
  std::string method, audio_dir;
  CueOptions cues;
  for (int i = 4; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&] { return i + 1 < argc ? std::atof(argv[++i]) : 0.0; };
    if (a == "--recognize") recognize = true;
    else if (a == "--open-c") cues.open_c = value();
    else if (a == "--open-d") cues.open_d = value();
    else if (a == "--round-e") cues.round_e = value();
    else if (a == "--round-f") cues.round_f = value();
    else if (a == "--method" && i + 1 < argc) method = argv[++i];
    else if (a == "--audio-dir" && i + 1 < argc) audio_dir = argv[++i];
    else {
      std::fprintf(stderr, "cue_report: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  try {
    cues.validate();
    const Animator animator = Animator::load(argv[1]);
    const MouthRange& range = animator.mouth_range();
    const Corpus corpus = scan_corpus(argv[2]);
    std::vector<SentenceFiles> split;
    for (const auto& s : read_split(argv[3], corpus))
      if (s.align) split.push_back(s);
    std::vector<Frames> frames(split.size());
    std::vector<std::string> errors(split.size());
#pragma omp parallel for schedule(dynamic)
    for (std::size_t i = 0; i < split.size(); ++i) {
      try {
        frames[i] = sentence_frames(animator, range, split[i], recognize, cues, method, audio_dir);
      } catch (const std::exception& e) {
        errors[i] = e.what();
      }
    }
    Tally from_phones, from_model;
    std::vector<double> synth, real;
    for (std::size_t i = 0; i < split.size(); ++i) {
      if (!errors[i].empty()) {
        std::fprintf(stderr, "cue_report: %s: %s\n", split[i].name.c_str(), errors[i].c_str());
        continue;
      }
      count(from_phones, frames[i], frames[i].from_phones);
      count(from_model, frames[i], frames[i].from_model);
      for (std::size_t k = 0; k < frames[i].phone.size(); ++k)
        if (frames[i].phone[k] != "SIL") synth.push_back(frames[i].synth_open[k]), real.push_back(frames[i].real_open[k]);
    }
    std::printf("%zu sentences (%s phones); thresholds open_c %.2f open_d %.2f round_e %.2f round_f %.2f\n",
                split.size(), recognize ? "recognised" : "aligned", cues.open_c, cues.open_d, cues.round_e, cues.round_f);
    print("phones", from_phones);
    print("--model", from_model);
    std::printf("synthesised lip opening vs real: r %.3f over %zu speech frames\n", correlation(synth, real), real.size());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cue_report: %s\n", e.what());
    return 1;
  }
  return 0;
}
