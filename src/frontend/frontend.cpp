#include "frontend/frontend.hpp"

#include <cmath>
#include <exception>
#include <optional>
#include <sstream>

#include "core/binary.hpp"
#include "core/error.hpp"
#include "core/failpoint.hpp"
#include "core/parallel.hpp"
#include "core/progress.hpp"
#include "core/text.hpp"
#include "frontend/utterances.hpp"
#include "corpus/label_files.hpp"
#include "media/media.hpp"

namespace talkhead {
namespace {

constexpr const char* kFormat = "talkhead-sentence 1";

const char* kind_name(LabelSource::Kind k) {
  static const char* names[] = {"align", "lab", "textgrid", "transcript", "recognize"};
  return names[static_cast<int>(k)];
}

}  // namespace

std::optional<LabelSource> label_source_of(const SentenceFiles& s, bool recognize_unlabelled) {
  if (s.lab || s.textgrid || s.align) return LabelSource::from_file(best_label_file(s));
  if (s.transcript) return LabelSource::from_transcript_file(*s.transcript);
  if (recognize_unlabelled) return LabelSource{LabelSource::Kind::recognize, ""};
  return std::nullopt;
}

FrontEnd::FrontEnd(FrontEndOptions options, Cache cache)
    : options_(std::move(options)), cache_(std::move(cache)), labeler_(options_.labeler) {}

std::string FrontEnd::key_of(const SentenceFiles& s, const LabelSource& source) const {
  const auto& l = options_.labeler;
  // 2: the media policy (frame counts reconciled, frame times checked) decides what is cached.
  return std::string("sentence2|") + file_checksum(s.media) + "|" + source.describe() + "|" +
         Mfcc(options_.mfcc).settings_key() + "|" + l.dictionary.string() + "|" + l.aligner.acoustic_model.string() +
         "|" + std::to_string(l.aligner.retry_margin_frames) + alignment_warp_key(l.aligner) + "|" + l.recognizer.phone_lm.string() +
         (l.recognizer.context_independent ? "|ci" : "|cd") +
         // A transcript longer than this is aligned in windows.
         (source.kind == LabelSource::Kind::transcript ? "|" + transcript_alignment_key(l.aligner) : "") +
         // Longer speech is recognised in windows.
         (source.kind == LabelSource::Kind::recognize ? "|r" + std::to_string(l.recognizer.single_pass_seconds) : "");
}

SentenceData FrontEnd::compute(const MediaSource& media, const LabelSource& source, const std::string& name) {
  SentenceData d;
  d.name = name;
  d.label_source = kind_name(source.kind);
  Audio audio = decode_audio(media, options_.mfcc.sample_rate);
  d.frames = media_frame_count(media, audio.duration());
  d.seconds = audio.duration();
  d.audio = Mfcc(options_.mfcc).compute(audio, d.frames, media.name());
  std::optional<Audio> resampled;  // the labeller's rate, when the MFCC's is another
  if (options_.mfcc.sample_rate != 16000) resampled = decode_audio(media, 16000);
  d.labels = frame_labels(labeler_.label(resampled ? *resampled : audio, source, media.name()), d.frames);
  return d;
}

SentenceData FrontEnd::sentence(const SentenceFiles& s) {
  auto source = label_source_of(s, options_.recognize_unlabelled);
  if (!source) throw InputError(s.media.string(), "no label file, and recognition of unlabelled sentences is off");
  const std::string key = key_of(s, *source);
  std::optional<SentenceData> d;
  if (auto bytes = cache_.get(key)) {
    try {
      d = deserialise(*bytes, s.media.string());
      ++hits_;
    } catch (const InputError&) {
      // an entry of an older layout: recompute and overwrite
    }
  }
  if (!d) {
    d = compute(s.media, *source, s.name);
    cache_.put(key, serialise(*d));
  }
  add_other_voices(*d, s.media);  // outside the try: its errors are the media's, not the entry's
  return std::move(*d);
}

std::size_t voice_of(const std::string& name, std::uint64_t seed, std::size_t voices) {
  return voices ? fnv1a64("voice|" + std::to_string(seed) + "|" + name) % voices : 0;
}

void FrontEnd::add_other_voices(SentenceData& d, const std::filesystem::path& media) {
  const auto& shifts = options_.voice_shifts;
  if (shifts.empty()) return;
  // A file of one utterance learns in one voice: only that one is made (shifting is most of
  // the cost); a longer one is cut later, each utterance choosing its own.
  std::vector<VoiceShift> wanted = shifts;
  if (d.frames <= kWholeUtteranceFrames) wanted = {shifts[voice_of(d.name, options_.voice_seed, shifts.size())]};
  const Mfcc mfcc(options_.mfcc);
  const std::string checksum = file_checksum(media);
  std::optional<Audio> audio;  // decoded at the first voice the cache lacks
  for (const VoiceShift& shift : wanted) {
    const std::string key = "voice1|" + checksum + "|" + mfcc.settings_key() + "|" + voice_shifter_version() + "|" +
                            shift.text() + "|" + std::to_string(d.frames);
    if (auto bytes = cache_.get(key)) {
      try {
        BinaryReader r(*bytes, 0, bytes->size(), media.string(), "shifted voice cache entry");
        FeatureMatrix m = r.matrix();
        if (static_cast<std::size_t>(m.rows()) == d.frames && m.cols() == d.audio.cols() && r.at_end()) {
          d.other_voices.push_back(std::move(m));
          continue;
        }
      } catch (const InputError&) {
        // damaged or of another layout: recompute and overwrite
      }
    }
    if (!audio) audio = decode_audio(MediaSource(media), options_.mfcc.sample_rate);
    d.other_voices.push_back(mfcc.compute(shift_voice(*audio, shift), d.frames, media.string()));
    BinaryWriter w;
    w.put_matrix(d.other_voices.back());
    cache_.put(key, w.bytes());
  }
}

SentenceData FrontEnd::media(const MediaSource& media, const LabelSource& source) {
  return compute(media, source, media.stem());
}

std::string serialise(const SentenceData& d) {
  std::ostringstream out;
  out.precision(17);
  out << kFormat << '\n' << d.name << '\n' << d.frames << ' ' << d.audio.cols() << ' ' << d.label_source << '\n';
  for (Eigen::Index r = 0; r < d.audio.rows(); ++r) {
    for (Eigen::Index c = 0; c < d.audio.cols(); ++c) out << (c ? " " : "") << d.audio(r, c);
    out << '\n';
  }
  for (const auto& l : d.labels) out << l.phone << ' ' << l.word << '\n';
  return out.str();
}

SentenceData deserialise(const std::string& bytes, const std::string& origin) {
  auto bad = [&](const std::string& what) { return InputError(origin, "cache entry " + what); };
  std::istringstream in(bytes);
  std::string format;
  std::getline(in, format);
  if (format != kFormat) throw bad("has another format");
  SentenceData d;
  std::getline(in, d.name);
  long long cols = 0, frames = 0;
  in >> frames >> cols >> d.label_source;
  if (!in || frames <= 0 || cols <= 0 || frames > 10'000'000 || cols > 1000) throw bad("has a bad header");
  // Every value takes at least two characters and every label line four: a header may not ask
  // for more than the entry holds (found by fuzz_model_files: a 38-byte entry asked for 3.6 GB).
  if (frames * cols > static_cast<long long>(bytes.size() / 2) || frames > static_cast<long long>(bytes.size() / 4))
    throw bad("claims more frames than it holds");
  d.frames = static_cast<std::size_t>(frames);
  d.audio.resize(frames, cols);
  for (Eigen::Index r = 0; r < frames; ++r)
    for (Eigen::Index c = 0; c < cols; ++c) in >> d.audio(r, c);
  d.labels.resize(d.frames);
  for (auto& l : d.labels) in >> l.phone >> l.word;
  if (!in || !d.audio.allFinite()) throw bad("is truncated or not finite");
  return d;
}

PrepareReport prepare(const std::vector<SentenceFiles>& sentences, const FrontEndOptions& options, const Cache& cache,
                      bool skip_bad) {
  std::vector<std::optional<SentenceData>> done(sentences.size());
  std::vector<std::exception_ptr> errors(sentences.size());
  std::size_t hits = 0;
  Progress progress("features+labels", sentences.size());
  SerialBlas serial;
#pragma omp parallel reduction(+ : hits)
  {
    std::optional<FrontEnd> frontend;  // made in the loop, where its errors are caught
#pragma omp for schedule(dynamic)
    for (std::size_t i = 0; i < sentences.size(); ++i) {
      try {
        failpoint("prepare");
        if (!frontend) frontend.emplace(options, cache);
        done[i] = frontend->sentence(sentences[i]);
      } catch (...) {  // nothing may leave the parallel region
        errors[i] = std::make_exception_ptr(item_error(sentences[i].media.string(), "preparing its features and labels"));
      }
      progress.tick();
    }
    if (frontend) hits += frontend->cache_hits();
  }
  PrepareReport report;
  report.cache_hits = hits;
  for (std::size_t i = 0; i < sentences.size(); ++i) {
    if (errors[i]) {
      if (!skip_bad) std::rethrow_exception(errors[i]);
      try {
        std::rethrow_exception(errors[i]);
      } catch (const InputError& e) {
        report.skipped.push_back(e.what());
      }
    } else {
      report.sentences.push_back(std::move(*done[i]));
    }
  }
  return report;
}

}  // namespace talkhead

namespace talkhead {
namespace {
constexpr char kPreparedMagic[8] = {'T', 'H', 'P', 'R', 'E', 'P', '\0', '\0'};
constexpr std::uint32_t kPreparedVersion = 2;  // 2: other voices
}  // namespace

std::string serialise(const PreparedSplit& p) {
  BinaryWriter w;
  w.put<std::uint64_t>(p.sentences.size());
  for (std::size_t i = 0; i < p.sentences.size(); ++i) {
    const SentenceData& d = p.sentences[i];
    w.put_string(d.name);
    w.put<std::uint64_t>(d.frames);
    w.put_matrix(d.audio);
    w.put<std::uint64_t>(d.labels.size());
    for (const auto& l : d.labels) {
      w.put_string(l.phone);
      w.put_string(l.word);
    }
    w.put_string(d.label_source);
    w.put<double>(d.seconds);
    w.put<std::uint64_t>(d.other_voices.size());
    for (const auto& m : d.other_voices) w.put_matrix(m);
    w.put_string(p.media.at(i).string());
    w.put<std::uint64_t>(p.positions.at(i));
  }
  w.put<std::uint64_t>(p.skipped.size());
  for (const auto& s : p.skipped) w.put_string(s);
  std::string out;
  write_record(out, kPreparedMagic, kPreparedVersion, w.bytes());
  return out;
}

PreparedSplit deserialise_prepared(std::string_view bytes, const std::string& origin) {
  std::size_t pos = 0;
  BinaryReader r = read_record(bytes, pos, kPreparedMagic, kPreparedVersion, origin, "prepared sentences");
  PreparedSplit p;
  for (auto n = r.count(1u << 24); n > 0; --n) {
    SentenceData d;
    d.name = r.string();
    d.frames = r.count(10'000'000);
    d.audio = r.matrix();
    for (auto k = r.count(10'000'000); k > 0; --k) {
      FrameLabel l;
      l.phone = r.string();
      l.word = r.string();
      d.labels.push_back(std::move(l));
    }
    d.label_source = r.string();
    d.seconds = r.real();
    for (auto k = r.count(64); k > 0; --k) d.other_voices.push_back(r.matrix());
    if (static_cast<std::size_t>(d.audio.rows()) != d.frames || d.labels.size() != d.frames)
      r.fail("has a sentence whose features and labels differ in length");
    for (const auto& m : d.other_voices)
      if (m.rows() != d.audio.rows() || m.cols() != d.audio.cols()) r.fail("has other voices' features of another size");
    p.sentences.push_back(std::move(d));
    p.media.emplace_back(r.string());
    p.positions.push_back(r.count(1u << 24));
  }
  for (auto n = r.count(1u << 24); n > 0; --n) p.skipped.push_back(r.string());
  if (!r.at_end()) r.fail("has bytes after its last field");
  return p;
}

}  // namespace talkhead
