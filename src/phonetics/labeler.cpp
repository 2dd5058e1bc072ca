#include "phonetics/labeler.hpp"

#include <cctype>
#include <map>
#include <mutex>

#include "core/error.hpp"
#include "core/atomic_file.hpp"
#include "core/text.hpp"
#include "corpus/label_files.hpp"
#include "corpus/labels.hpp"

namespace talkhead {

std::shared_ptr<const PronouncingDictionary> shared_dictionary(const std::filesystem::path& path) {
  static std::mutex mutex;
  static std::map<std::filesystem::path, std::shared_ptr<const PronouncingDictionary>> loaded;
  const auto p = path.empty() ? PronouncingDictionary::default_path() : path;
  std::lock_guard lock(mutex);
  auto& slot = loaded[p];
  if (!slot) {
    if (!std::filesystem::exists(p))
      throw InputError(p.string(), "pronouncing dictionary not found (install pocketsphinx-en-us or set TALKHEAD_DICT)");
    slot = std::make_shared<const PronouncingDictionary>(PronouncingDictionary::load(p));
  }
  return slot;
}

LabelSource LabelSource::from_file(const std::filesystem::path& path) {
  LabelSource s;
  s.value = path.string();
  switch (label_file_kind(path)) {
    case LabelFileKind::align:
      s.kind = Kind::align;
      break;
    case LabelFileKind::lab:
      s.kind = Kind::lab;
      break;
    case LabelFileKind::textgrid:
      s.kind = Kind::textgrid;
      break;
  }
  return s;
}

LabelSource LabelSource::from_transcript_file(const std::filesystem::path& path) {
  LabelSource s;
  s.kind = Kind::transcript;
  for (const auto& w : read_transcript(path)) s.value += w + " ";
  return s;
}

std::string LabelSource::describe() const {
  static const char* names[] = {"align", "lab", "textgrid", "transcript", "recognize"};
  std::string content;
  if (kind == Kind::transcript) content = value;
  else if (kind != Kind::recognize) content = hex64(fnv1a64(read_file(value)));
  return std::string(names[static_cast<int>(kind)]) + ":" + content;
}

Labeler::Labeler(LabelerOptions options) : options_(std::move(options)) {}
Labeler::~Labeler() = default;

const AlignStats& Labeler::align_stats() const { return aligner_ ? aligner_->stats() : no_stats_; }

PhoneAlignment Labeler::label(const Audio& audio, const LabelSource& source, const std::string& media_origin) {
  AudioReader reader(audio, media_origin);
  return label(reader, source, media_origin);
}

PhoneAlignment Labeler::label(AudioReader& audio, const LabelSource& source, const std::string& media_origin) {
  using Kind = LabelSource::Kind;
  auto aligner = [&]() -> PhoneAligner& {
    if (!aligner_) {
      dictionary_ = shared_dictionary(options_.dictionary);
      aligner_ = std::make_unique<PhoneAligner>(dictionary_, options_.aligner);
    }
    return *aligner_;
  };
  switch (source.kind) {
    case Kind::lab:
    case Kind::textgrid: return phones_from_label_file(source.value);
    case Kind::align: return aligner().align_words(audio, read_grid_align(source.value), source.value);
    case Kind::transcript: return aligner().align_transcript(audio, words_of(source.value), media_origin);
    case Kind::recognize:
      if (!recognizer_) recognizer_ = std::make_unique<PhoneRecognizer>(options_.recognizer);
      return recognizer_->recognize(audio, media_origin);
  }
  throw std::logic_error("unknown label source");
}

}  // namespace talkhead
