// Corpus sentences joined into long takes, as a user's own recordings come (docs/results.md).
//
//   build/bin/make_takes CORPUS SPLIT OUTDIR [--seconds S] [--audio-shorter S] [--also SPLIT2]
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
// (OUTDIR/splits/also.txt). Deterministic: the same input gives the same files.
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
};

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
    else positional.push_back(a);
  }
  if (positional.size() != 3 || !(o.seconds > 0) || !(o.audio_shorter >= 0))
    throw UsageError("make_takes CORPUS SPLIT OUTDIR [--seconds S] [--audio-shorter S] [--also SPLIT2]");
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
    for (const auto& seg : read_grid_align(*s.align)) {
      timings += fmt::format("{} {} {}\n", std::lround((seg.start + offset) * 25000), std::lround((seg.end + offset) * 25000),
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
  auto frame = [&](std::size_t k) {
    std::size_t i = 0;
    while (i + 1 < firsts.size() && firsts[i + 1] <= k) ++i;
    if (i != current) {
      video = decode_video(sentences[i].media);
      current = i;
    }
    const std::size_t local = std::min(k - firsts[i], video.frames.size() - 1);
    return video.frames[local].image;
  };
  std::filesystem::create_directories(o.out / "video");
  write_mp4(o.out / "video" / (name + ".mp4"), frames, frame, kFrameRate, &sound);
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
