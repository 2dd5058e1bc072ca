#include "pipeline/lip_sync.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"
#include "core/frame_rate.hpp"
#include "core/text.hpp"
#include "pipeline/animator.hpp"
#include "pipeline/media_tools.hpp"

namespace talkhead {
namespace {

bool has_speech(const PhoneAlignment& phones) {
  return std::any_of(phones.begin(), phones.end(), [](const PhoneSegment& p) { return p.phone != "SIL"; });
}

// The frames' labels as the phone segments the visemes are timed by.
PhoneAlignment phones_of_frames(const std::vector<FrameLabel>& frames) {
  PhoneAlignment out;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const double a = static_cast<double>(k) / kFrameRate, b = static_cast<double>(k + 1) / kFrameRate;
    if (!out.empty() && out.back().phone == frames[k].phone && out.back().word == frames[k].word) out.back().end = b;
    else out.push_back({a, b, frames[k].phone, frames[k].word});
  }
  return out;
}

// One JSON object of named arrays, numbers with four decimals.
std::string named_arrays(const std::vector<std::string>& names, const Eigen::MatrixXd& m, const char* indent) {
  std::string out = "{";
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    out += fmt::format("{}\n{}  \"{}\": [", j ? "," : "", indent, names[static_cast<std::size_t>(j)]);
    for (Eigen::Index k = 0; k < m.rows(); ++k) out += fmt::format("{}{:.4f}", k ? ", " : "", m(k, j));
    out += "]";
  }
  return out + "\n" + indent + "}";
}

std::vector<std::string> control_names() {
  return {mouth_control_names().begin(), mouth_control_names().end()};
}
std::vector<std::string> viseme_names() { return {ovr_viseme_names().begin(), ovr_viseme_names().end()}; }

}  // namespace

LipSync lip_sync_of_media(const MediaSource& media, const LabelSource& source,
                          const LabelerOptions& labeler, const CueOptions& cues) {
  cues.validate();
  const MediaLabels labels = label_media(media, source, labeler);
  if (!has_speech(labels.phones)) throw InputError(media.name(), "no speech found: every phone is silence");
  LipSync s;
  s.seconds = labels.seconds;
  s.track.mouth = cues_from_phones(labels.phones, labels.seconds, cues);
  s.track.visemes = viseme_cues(labels.phones, labels.seconds);
  s.visemes = viseme_weights(s.track.visemes, media_frame_count(media, labels.seconds), kFrameRate);
  return s;
}

Eigen::MatrixXd mouth_measures(const TalkingHeadModel& model, const Eigen::MatrixXd& params) {
  const auto& aam = model.aam();
  const auto& ids = aam.points().indices;
  Eigen::MatrixXd marks(params.rows(), 2 * static_cast<Eigen::Index>(ids.size()));
  for (Eigen::Index k = 0; k < params.rows(); ++k) {
    const Shape shape = aam.shape_of((params.row(k) + model.mean_offset()).transpose());
    for (Eigen::Index i = 0; i < shape.rows(); ++i) marks.block(k, 2 * i, 1, 2) = shape.row(i);
  }
  return measure_mouth(marks, {ids.begin(), ids.end()});
}

MouthRange speaker_mouth_range(const TalkingHeadModel& model) {
  return MouthRange::of(mouth_measures(model, model.to_params(model.reference_features())));
}

LipSync lip_sync_following_model(const Animator& animator, const MediaSource& media, const LabelSource& labels,
                                 const std::string& method, const LabelerOptions& labeler, const CueOptions& cues,
                                 const ProgressHook& progress) {
  AnimateOptions o;
  o.progress = progress;
  o.method = method;
  o.render = false;
  o.fit_input_video = false;
  o.frontend.labeler = labeler;
  return lip_sync_of_animation(animator.animate(media, labels, o), animator.model(), animator.mouth_range(), cues);
}

LipSync lip_sync_of_animation(const Animation& a, const TalkingHeadModel& model, const MouthRange& range,
                              const CueOptions& cues) {
  cues.validate();
  const PhoneAlignment phones = phones_of_frames(a.input.labels);
  if (!has_speech(phones)) throw InputError(a.input.name, "no speech found: every phone is silence");
  const Eigen::MatrixXd measures = mouth_measures(model, a.synthesis.params);
  LipSync s;
  s.seconds = a.input.seconds > 0 ? a.input.seconds : static_cast<double>(a.input.frames) / kFrameRate;
  s.controls = normalise_mouth(measures, range).leftCols(kMouthControls);
  s.arkit = arkit_weights(measures, range);
  s.track.mouth = cues_from_mouth(a.input.labels, s.controls, kFrameRate, s.seconds, cues);
  s.track.visemes = viseme_cues(phones, s.seconds);
  s.visemes = viseme_weights(s.track.visemes, a.input.labels.size(), kFrameRate);
  return s;
}

std::vector<std::string> export_names() {
  std::vector<std::string> names;
  for (const auto& e : cue_exporters()) names.push_back(e->name());
  names.push_back("mouth");
  return names;
}

std::vector<std::string> parse_exports(const std::string& list) {
  const auto known = export_names();
  std::vector<std::string> out;
  for (const auto& field : split(list, ',')) {
    const std::string name = trim(field);
    if (name == "all") return known;
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      std::string all;
      for (const auto& n : known) all += (all.empty() ? "" : ", ") + n;
      throw InputError("export", "no export '" + name + "' (exports: " + all + ", or all)");
    }
    if (std::find(out.begin(), out.end(), name) == out.end()) out.push_back(name);
  }
  if (out.empty()) throw InputError("export", "the list names no export");
  return out;
}

std::vector<std::string> mouth_columns() {
  std::vector<std::string> c = {"frame", "time"};
  for (const auto& n : control_names()) c.push_back(n);
  for (const auto& n : viseme_names()) c.push_back("viseme_" + n);
  for (const auto& n : arkit_names()) c.push_back(n);
  return c;
}

Eigen::MatrixXd mouth_table(const LipSync& s) {
  const Eigen::Index n = s.controls.rows();
  Eigen::MatrixXd t(n, 2 + s.controls.cols() + s.visemes.cols() + s.arkit.cols());
  for (Eigen::Index k = 0; k < n; ++k) {
    t(k, 0) = static_cast<double>(k);
    t(k, 1) = static_cast<double>(k) / kFrameRate;
  }
  t.middleCols(2, s.controls.cols()) = s.controls;
  t.middleCols(2 + s.controls.cols(), s.visemes.cols()) = s.visemes;
  t.rightCols(s.arkit.cols()) = s.arkit;
  return t;
}

std::string mouth_json(const LipSync& s) {
  return fmt::format("{{\n  \"fps\": {},\n  \"frames\": {},\n  \"controls\": {},\n  \"visemes\": {},\n  \"arkit\": {}\n}}\n",
                     kFrameRate, s.controls.rows(), named_arrays(control_names(), s.controls, "  "),
                     named_arrays(viseme_names(), s.visemes, "  "), named_arrays(arkit_names(), s.arkit, "  "));
}

void ExportOptions::validate() const {
  cues.validate();
  if (!(dat_fps > 0 && dat_fps <= 1000)) throw InputError("export", "the .dat frame rate must be in (0, 1000]");
  const auto known = export_names();
  for (const auto& n : names)
    if (std::find(known.begin(), known.end(), n) == known.end()) throw InputError("export", "no export '" + n + "'");
}

std::vector<std::filesystem::path> write_exports(const LipSync& s, const ExportOptions& options,
                                                 const MediaSource& media, const std::filesystem::path& out) {
  options.validate();
  const auto& exports = options.names;
  const double dat_fps = options.dat_fps;
  const bool mouth = std::find(exports.begin(), exports.end(), "mouth") != exports.end();
  if (mouth && s.controls.rows() == 0) throw InputError("export", "mouth controls need a model's animation");
  // Every text first, so that a bad name writes nothing.
  std::vector<std::pair<std::filesystem::path, std::string>> files;
  for (const auto& name : exports)
    if (name != "mouth") {
      const CueExporter& e = cue_exporter(name);
      files.emplace_back(out / ("cues" + e.extension()), e.text(s.track, {media.name(), s.seconds, dat_fps, options.cues.idle_shape()}));
    }
  if (mouth) files.emplace_back(out / "mouth.json", mouth_json(s));
  std::filesystem::create_directories(out);
  std::vector<std::filesystem::path> written;
  for (const auto& [path, text] : files) {
    write_file_atomic(path, text);
    written.push_back(path);
  }
  if (mouth) {
    write_csv(out / "mouth.csv", mouth_columns(), mouth_table(s));
    written.push_back(out / "mouth.csv");
  }
  return written;
}

}  // namespace talkhead
