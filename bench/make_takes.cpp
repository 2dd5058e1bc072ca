// Corpus sentences joined into long takes, as a user's own recordings come (docs/results.md).
//
//   build/bin/make_takes CORPUS SPLIT OUTDIR [--seconds S] [--audio-shorter S] [--also SPLIT2]
//                        [--size WxH] [--fps F] [--crf N]
//
// The sentences of SPLIT, in its order, are joined into takes of at least S seconds (default
// 60; the last take holds what is left): OUTDIR/video/take_NNN.mp4 (their frames one after
// another, H.264, with their sound, AAC) and OUTDIR/txt/take_NNN.txt (their words, the
// transcript a user has). With --audio-shorter S each take's sound ends S seconds before its
// picture, as after careless editing. OUTDIR/reference/take_NNN.align holds the joined GRID
// word timings, for measuring only (training reads txt/, not reference/);
// OUTDIR/takes.tsv lists each take's sentences and first frames; OUTDIR/splits/takes.txt
// lists the takes. --also links the sentences of SPLIT2 into OUTDIR unchanged (video/ and
// align/), so that a training on the takes can validate on those sentences
// (OUTDIR/splits/also.txt). --size WxH makes the takes' frames W x H, each sentence frame
// scaled to fill the height (or the width, if narrower) and centred on black, as footage of
// another camera; --fps F writes F frames a second, frame j showing the sentence frame nearest
// its time j / F. --crf N encodes the video at x264's constant rate factor N (default 20; 0 is
// lossless: the takes differ from the decoded corpus only by a colour conversion; re-encoding
// a minute at 20 measurably costs a model trained on the takes, docs/recordings.md). A
// sentence's word timings are cut to its frames, as its sound is, so a word wholly past them
// is in neither the transcript nor the timings. The same input gives the same files.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <string>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/frame_rate.hpp"
#include "corpus/corpus.hpp"
#include "corpus/labels.hpp"
#include "media/media.hpp"

using namespace talkhead;

namespace {

struct Options {
  std::filesystem::path corpus, split, out, also;
  double seconds = 60, audio_shorter = 0;
  int width = 0, height = 0;  // 0: the corpus' own size
  double fps = kFrameRate;
  int crf = kDefaultCrf;
};

const char* const kUsage =
    "make_takes CORPUS SPLIT OUTDIR [--seconds S] [--audio-shorter S] [--also SPLIT2] [--size WxH] [--fps F] [--crf N]";

void parse_size(const std::string& text, Options& o) {
  const auto x = text.find('x');
  if (x == std::string::npos) throw UsageError("--size wants WxH, e.g. 1280x720");
  o.width = std::stoi(text.substr(0, x));
  o.height = std::stoi(text.substr(x + 1));
  if (o.width < 16 || o.height < 16 || o.width > 4096 || o.height > 4096)
    throw UsageError("--size wants W and H in [16, 4096]");
}

Options parse(int argc, char** argv) {
  Options o;
  std::vector<std::string> positional;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw UsageError(a + " needs a value");
      return argv[++i];
    };
    if (a == "--seconds") o.seconds = std::stod(value());
    else if (a == "--audio-shorter") o.audio_shorter = std::stod(value());
    else if (a == "--also") o.also = value();
    else if (a == "--size") parse_size(value(), o);
    else if (a == "--fps") o.fps = std::stod(value());
    else if (a == "--crf") o.crf = std::stoi(value());
    else positional.push_back(a);
  }
  if (positional.size() != 3 || !(o.seconds > 0) || !(o.audio_shorter >= 0) || !(o.fps >= 1 && o.fps <= 120) ||
      o.crf < 0 || o.crf > 51)
    throw UsageError(kUsage);
  o.corpus = positional[0];
  o.split = positional[1];
  o.out = positional[2];
  return o;
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path);
  out << text;
  if (!out) throw InputError(path.string(), "cannot write");
}

// `image` scaled to fill a width x height canvas' height (or width), centred on black.
RgbImage on_canvas(const RgbImage& image, int width, int height) {
  const double scale = std::min(static_cast<double>(width) / image.width, static_cast<double>(height) / image.height);
  const int w = std::max(1, static_cast<int>(std::lround(image.width * scale)));
  const int h = std::max(1, static_cast<int>(std::lround(image.height * scale)));
  const RgbImage scaled = scale_image(image, w, h);
  RgbImage canvas;
  canvas.width = width;
  canvas.height = height;
  canvas.data.assign(static_cast<std::size_t>(width) * height * 3, 0);
  const int x0 = (width - w) / 2, y0 = (height - h) / 2;
  for (int y = 0; y < h; ++y) std::copy_n(scaled.pixel(0, y), w * 3, canvas.pixel(x0, y0 + y));
  return canvas;
}

// One take: the sentences' frames and sound one after another, their words and timings.
void write_take(const std::vector<SentenceFiles>& sentences, const Options& o, const std::string& name,
                std::string& listing) {
  Audio sound;
  std::vector<std::size_t> firsts;
  std::size_t frames = 0;
  std::string words, timings;
  for (const auto& s : sentences) {
    if (!s.align) throw InputError(s.media.string(), "has no .align to take its words from");
    const Audio a = decode_audio(s.media);
    const std::size_t n = media_frame_count(s.media, a.duration());
    firsts.push_back(frames);
    const double offset = static_cast<double>(frames) / kFrameRate;
    const double seconds = static_cast<double>(n) / kFrameRate;  // a label may run past the frames
    for (const auto& seg : read_grid_align(*s.align)) {
      const double start = std::min(seg.start, seconds), end = std::min(seg.end, seconds);
      if (end <= start) continue;
      timings += fmt::format("{} {} {}\n", std::lround((start + offset) * 25000), std::lround((end + offset) * 25000),
                             seg.label);
      if (seg.label != "sil" && seg.label != "sp") words += (words.empty() ? "" : " ") + seg.label;
    }
    // The sound of exactly its frames, so that the next sentence starts in step.
    std::vector<float> samples = a.samples;
    samples.resize(static_cast<std::size_t>(std::lround(static_cast<double>(n) / kFrameRate * a.sample_rate)), 0.0f);
    sound.sample_rate = a.sample_rate;
    sound.samples.insert(sound.samples.end(), samples.begin(), samples.end());
    frames += n;
  }
  const auto cut = static_cast<std::size_t>(std::lround(o.audio_shorter * sound.sample_rate));
  sound.samples.resize(sound.samples.size() > cut ? sound.samples.size() - cut : 0);
  // Frames decoded a sentence at a time, as the encoder asks for them.
  std::size_t current = sentences.size();
  Video video;
  auto frame = [&](std::size_t j) {
    const auto k = std::min(frames - 1, static_cast<std::size_t>(std::llround(j * kFrameRate / o.fps)));
    std::size_t i = 0;
    while (i + 1 < firsts.size() && firsts[i + 1] <= k) ++i;
    if (i != current) {
      video = decode_video(sentences[i].media);
      current = i;
    }
    const std::size_t local = std::min(k - firsts[i], video.frames.size() - 1);
    return o.width ? on_canvas(video.frames[local].image, o.width, o.height) : video.frames[local].image;
  };
  std::filesystem::create_directories(o.out / "video");
  const auto count = static_cast<std::size_t>(std::llround(frames * o.fps / kFrameRate));
  write_mp4(o.out / "video" / (name + ".mp4"), count, frame, o.fps, &sound, o.crf);
  write_text(o.out / "txt" / (name + ".txt"), words + "\n");
  write_text(o.out / "reference" / (name + ".align"), timings);
  for (std::size_t i = 0; i < sentences.size(); ++i) listing += fmt::format("{}\t{}\t{}\n", name, sentences[i].name, firsts[i]);
}

int run(int argc, char** argv) {
  const Options o = parse(argc, argv);
  const Corpus corpus = scan_corpus(o.corpus);
  const std::vector<SentenceFiles> all = read_split(o.split, corpus);
  std::string listing = "take\tsentence\tfirst_frame\n", takes;
  std::vector<SentenceFiles> group;
  double seconds = 0;
  int count = 0;
  auto flush = [&] {
    if (group.empty()) return;
    const std::string name = fmt::format("take_{:03d}", count++);
    write_take(group, o, name, listing);
    takes += name + "\n";
    std::cerr << "make_takes: " << name << ": " << group.size() << " sentences, " << seconds << " s\n";
    group.clear();
    seconds = 0;
  };
  for (const auto& s : all) {
    group.push_back(s);
    seconds += decode_audio(s.media).duration();
    if (seconds >= o.seconds) flush();
  }
  flush();
  write_text(o.out / "takes.tsv", listing);
  write_text(o.out / "splits" / "takes.txt", takes);
  if (!o.also.empty()) {
    std::string names;
    for (const auto& s : read_split(o.also, corpus)) {
      for (const auto& [from, dir] : {std::pair{s.media, "video"}, std::pair{s.align.value_or(""), "align"}}) {
        if (from.empty()) continue;
        std::filesystem::create_directories(o.out / dir);
        const auto to = o.out / dir / from.filename();
        std::filesystem::remove(to);
        std::filesystem::create_symlink(std::filesystem::absolute(from), to);
      }
      names += s.name + "\n";
    }
    write_text(o.out / "splits" / "also.txt", names);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const UsageError& e) {
    std::cerr << "make_takes: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "make_takes: " << e.what() << "\n";
    return 1;
  }
}
