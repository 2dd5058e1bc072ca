// The speech inputs the speed figures of docs/performance.md are measured on,
// made from a corpus split's videos:
//
//   build/bin/speech_inputs CORPUS SPLIT OUTDIR [--first N] [--long SECONDS [--repeat R]]
//
// Without --long: OUTDIR/NAME.wav per sentence (16 kHz mono) and OUTDIR/list.tsv, lines
// MEDIA<TAB>TRANSCRIPT (the words of its .align), as `synth --batch` takes them.
// With --long: OUTDIR/long.wav and OUTDIR/long.txt, the sentences one after another (again
// from the first when they run out) until at least SECONDS of speech (0: each once), the
// whole then R times over. --first N: only the split's first N sentences.
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "corpus/labels.hpp"
#include "media/media.hpp"

using namespace talkhead;

namespace {

std::string words_of_align(const std::filesystem::path& align) {
  std::string words;
  for (const auto& w : read_grid_align(align))
    if (w.label != "sil" && w.label != "sp") words += (words.empty() ? "" : " ") + w.label;
  return words;
}

int usage() {
  std::cerr << "usage: speech_inputs CORPUS SPLIT OUTDIR [--first N] [--long SECONDS [--repeat R]]\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) return usage();
  const std::filesystem::path corpus = argv[1], split = argv[2], out = argv[3];
  std::size_t first = 0, repeat = 1;
  double seconds = -1;
  for (int i = 4; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--first") first = std::stoul(argv[i + 1]);
    else if (flag == "--long") seconds = std::stod(argv[i + 1]);
    else if (flag == "--repeat") repeat = std::stoul(argv[i + 1]);
    else return usage();
  }
  try {
    std::vector<std::string> names;
    std::ifstream list(split);
    for (std::string n; list >> n && (first == 0 || names.size() < first);) names.push_back(n);
    if (names.empty()) throw InputError(split.string(), "no sentences");
    std::filesystem::create_directories(out);
    auto audio_of = [&](const std::string& name) { return decode_audio(corpus / "video" / (name + ".mpg"), 16000); };
    auto words = [&](const std::string& name) { return words_of_align(corpus / "align" / (name + ".align")); };
    if (seconds < 0) {
      std::ofstream tsv(out / "list.tsv");
      for (const auto& name : names) {
        write_file_atomic(out / (name + ".wav"), encode_wav(audio_of(name)));
        tsv << (out / (name + ".wav")).string() << '\t' << words(name) << '\n';
      }
      return 0;
    }
    Audio line;
    line.sample_rate = 16000;
    std::string transcript;
    auto append = [&](const std::string& name) {
      const Audio a = audio_of(name);
      line.samples.insert(line.samples.end(), a.samples.begin(), a.samples.end());
      transcript += (transcript.empty() ? "" : " ") + words(name);
    };
    if (seconds == 0)
      for (const auto& name : names) append(name);
    for (std::size_t k = 0; line.duration() < seconds; ++k) append(names[k % names.size()]);
    Audio whole = line;
    std::string all = transcript;
    for (std::size_t r = 1; r < repeat; ++r) {
      whole.samples.insert(whole.samples.end(), line.samples.begin(), line.samples.end());
      all += " " + transcript;
    }
    write_file_atomic(out / "long.wav", encode_wav(whole));
    write_file_atomic(out / "long.txt", all + "\n");
    std::cout << out / "long.wav" << ": " << whole.duration() << " s\n";
  } catch (const std::exception& e) {
    std::cerr << "speech_inputs: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
