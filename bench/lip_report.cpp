// Lips of syntheses against dlib's 68 points tracked on real video (docs/results.md).
//
//   build/bin/lip_report MODEL LIST [--cache DIR]
//
// LIST has one line per synthesis: VIDEO <TAB> SYNTH [<TAB> LABELS], where VIDEO is the real
// recording whose lips are the truth, SYNTH an output directory of `talkhead synth` (its
// landmarks.csv and the poses of its params.csv; synth may have been given that video, other
// audio, or audio alone) and LABELS, optional, a .align/.lab/.TextGrid whose words mark the
// speech frames. Relative paths are read from the list's directory; '#' starts a comment.
//
// As `talkhead eval`, the synthesis' points are moved from the pose synth drew them at to the
// video's mean pose: the fitted pose of each frame follows the jaw, and would lend even a
// still mouth the real one's opening.
//
// The video is tracked by dlib's detector and shape predictor as the AAM fit does it
// (fit_sentences, cached by video and MODEL's AAM): the truth is dlib's own 68 points, not the
// AAM's. Per line and over the list (means of the per-sentence figures, NaN-free ones only):
// inner-lip opening r over every frame and over speech frames, mouth width r, and the mouth
// landmark distance (LMD); also the same for MODEL's AAM fit of the video, the ceiling any
// synthesis through that AAM meets. One JSON object per line on stdout, then the summary.
#include <cmath>
#include <fstream>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "core/cache.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"
#include "core/frame_rate.hpp"
#include "face/procrustes.hpp"
#include "corpus/label_files.hpp"
#include "eval/evaluate.hpp"
#include "model/talking_head.hpp"
#include "pipeline/reports.hpp"

using namespace talkhead;

namespace {

struct Line {
  std::filesystem::path video, synthesis, labels;
};

std::vector<Line> read_list(const std::filesystem::path& list) {
  std::ifstream in(list);
  if (!in) throw InputError(list.string(), "cannot read");
  const auto dir = list.parent_path();
  std::vector<Line> out;
  std::string text;
  for (int number = 1; std::getline(in, text); ++number) {
    if (const auto hash = text.find('#'); hash != std::string::npos) text.resize(hash);
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::vector<std::string> fields;
    std::size_t start = 0;
    for (std::size_t tab; (tab = text.find('\t', start)) != std::string::npos; start = tab + 1)
      fields.push_back(text.substr(start, tab - start));
    fields.push_back(text.substr(start));
    for (auto& f : fields) f.erase(f.find_last_not_of(" \r") + 1);
    if (fields.size() < 2 || fields.size() > 3)
      throw InputError(list.string() + ":" + std::to_string(number), "expected VIDEO<TAB>SYNTH_DIR[<TAB>LABELS]");
    auto at = [&](const std::string& p) { return std::filesystem::path(p).is_absolute() ? std::filesystem::path(p) : dir / p; };
    out.push_back({at(fields[0]), at(fields[1]), fields.size() == 3 ? at(fields[2]) : std::filesystem::path()});
  }
  if (out.empty()) throw InputError(list.string(), "lists no synthesis");
  return out;
}

// A synthesis' landmarks.csv as one 68-point shape per frame (points it lacks stay at 0:
// only 48-67 are read), moved from the poses of its params.csv to `pose`.
std::vector<LipPoints> read_synthesis(const std::filesystem::path& dir, const Similarity& pose) {
  const auto path = dir / "landmarks.csv";
  const CsvTable t = read_csv(path);
  const int f = t.column("frame"), p = t.column("point"), x = t.column("x"), y = t.column("y");
  if (f < 0 || p < 0 || x < 0 || y < 0) throw InputError(path.string(), "is not a landmarks.csv (frame, point, x, y)");
  const CsvTable params = read_csv(dir / "params.csv");
  const int a = params.column("pose_a"), b = params.column("pose_b"), tx = params.column("pose_tx"),
            ty = params.column("pose_ty");
  if (a < 0 || b < 0 || tx < 0 || ty < 0) throw InputError((dir / "params.csv").string(), "has no pose columns");
  const auto frames = static_cast<std::size_t>(params.values.rows());
  std::vector<LipPoints> out(frames, LipPoints::Zero(68, 2));
  for (Eigen::Index r = 0; r < t.values.rows(); ++r) {
    const double frame = t.values(r, f), point = t.values(r, p);
    if (frame < 0 || frame >= static_cast<double>(frames) || point < 0 || point > 67 || frame != std::floor(frame) ||
        point != std::floor(point))
      throw InputError(path.string(), "has a row outside params.csv's frames and points 0-67");
    const auto k = static_cast<Eigen::Index>(frame);
    const Similarity drawn{params.values(k, a), params.values(k, b), params.values(k, tx), params.values(k, ty)};
    const Eigen::Vector2d at = pose.apply(drawn.inverse().apply(Eigen::Vector2d(t.values(r, x), t.values(r, y))));
    out[static_cast<std::size_t>(k)].row(static_cast<Eigen::Index>(point)) = at.transpose();
  }
  return out;
}

// Frame labels whose phone is SIL outside words (lip_measures' speech frames).
std::vector<FrameLabel> speech_labels(const std::filesystem::path& path, std::size_t frames) {
  if (path.empty()) return {};
  std::vector<std::string> tokens = frame_tokens(read_label_file(path));
  tokens.resize(frames, "SIL");
  std::vector<FrameLabel> out(frames);
  for (std::size_t k = 0; k < frames; ++k) out[k].phone = tokens[k];
  return out;
}

int run(int argc, char** argv) {
  if (argc != 3 && !(argc == 5 && std::string(argv[3]) == "--cache")) {
    std::cerr << "usage: lip_report MODEL LIST [--cache DIR]\n";
    return 2;
  }
  const std::vector<Line> lines = read_list(argv[2]);  // first: a bad list costs no model load
  const TalkingHeadModel model = TalkingHeadModel::load(argv[1]);
  int mouth = 0;
  for (int i : model.aam().points().indices) mouth += i >= 48 && i < 68;
  if (mouth != 20) throw InputError(argv[1], "its face model lacks mouth points (48-67): its lips cannot be measured");
  const Cache cache = argc == 5 ? Cache(argv[4]) : Cache();
  std::vector<std::filesystem::path> videos;
  for (const auto& l : lines) videos.push_back(l.video);
  const std::vector<SentenceFit> fits = fit_sentences(model.aam(), videos, cache);
  std::vector<SentenceScore> synthesis, ceiling;  // their means as eval's (summarise)
  for (std::size_t i = 0; i < lines.size(); ++i) {
    std::vector<LipPoints> track = read_synthesis(lines[i].synthesis, mean_similarity(fits[i].poses, fits[i].failed));
    const std::size_t frames = fits[i].detected68.size();
    // The media policy may trim a synthesis or a video by a frame or two: compare their overlap.
    if (track.size() + 2 < frames || frames + 2 < track.size())
      throw InputError(lines[i].synthesis.string(), "has " + std::to_string(track.size()) + " frames, its video " +
                                                        std::to_string(frames));
    SentenceFit fit = fits[i];
    const std::size_t n = std::min(frames, track.size());
    trim_to_frames(fit, n, lines[i].video.string());
    track.resize(n);
    const auto labels = speech_labels(lines[i].labels, n);
    const LipScore s = lips_against_tracks(track, fit, labels), c = fit_lips(model.aam(), fit, labels);
    synthesis.emplace_back().lips = s;
    ceiling.emplace_back().lips = c;
    std::cout << nlohmann::json{{"video", lines[i].video.string()}, {"frames", n}, {"synthesis", lips_json(s)},
                                {"aam_fit", lips_json(c)}}
                     .dump()
              << "\n";
  }
  std::cout << nlohmann::json{{"sentences", lines.size()}, {"synthesis", lips_json(summarise("synthesis", synthesis).lips)},
                              {"aam_fit", lips_json(summarise("aam_fit", ceiling).lips)}}
                   .dump()
            << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "lip_report: " << e.what() << "\n";
    return 1;
  }
}
