#include "pipeline/reports.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include "core/error.hpp"
#include "core/shard.hpp"
#include "frontend/utterances.hpp"

namespace talkhead {
namespace {

nlohmann::json maybe(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }
double number_or_nan(const nlohmann::json& j) {
  return j.is_number() ? j.get<double>() : std::numeric_limits<double>::quiet_NaN();
}

LipScore lips_of(const nlohmann::json& j) {
  return {number_or_nan(j.at("opening_cc")), number_or_nan(j.at("opening_cc_speech")),
          number_or_nan(j.at("width_cc")), number_or_nan(j.at("lmd_px"))};
}

nlohmann::json validation_json(const TalkingHeadModel& model) {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& s : model.method_scores())
    rows.push_back({{"method", s.method},
                    {"labels", to_string(s.labels)},
                    {"acc", s.acc},
                    {"amse", s.amse},
                    {"lips", lips_json(s.lips)},
                    {"sentences", s.sentences}});
  return rows;
}

// The method synth takes for a voice unlike the speaker's; null for a model that judges no voice.
nlohmann::json foreign_voice_default(const TalkingHeadModel& model) {
  if (!model.voice_profile().calibrated()) return nullptr;
  return model.default_method(LabelOrigin::aligned, true);
}

}  // namespace

nlohmann::json lips_json(const LipScore& l) {
  return {{"opening_cc", maybe(l.opening_cc)},
          {"opening_cc_speech", maybe(l.opening_cc_speech)},
          {"width_cc", maybe(l.width_cc)},
          {"lmd_px", maybe(l.lmd_px)}};
}

nlohmann::json synthesis_json(const DirectorySynthesis& d, const std::filesystem::path& out) {
  const AnimationSummary& s = d.summary;
  nlohmann::json j = {{"frames", s.frames},
                      {"method", s.method},
                      {"method_chosen_by", s.chosen_by},
                      {"voice_ratio", s.voice_ratio ? nlohmann::json(*s.voice_ratio) : nlohmann::json()},
                      {"frequency_warp", s.frequency_warp ? nlohmann::json(*s.frequency_warp) : nlohmann::json()},
                      {"labels", to_string(s.labels)},
                      {"unseen_phone_frames", s.unseen_phone_frames},
                      {"video", d.video.string()},
                      {"warnings", d.warnings}};
  if (!d.exports.empty()) {
    j["exports"] = nlohmann::json::array();
    for (const auto& p : d.exports) j["exports"].push_back(p.string());
  }
  if (s.face_psnr_db) j["face_psnr_db"] = *s.face_psnr_db;
  if (s.score) {
    j["mse"] = s.score->mse;
    j["cc"] = s.score->cc;
    j["lip_rmse_px"] = s.score->lip_rmse_px;
    j["lips"] = lips_json(s.score->lips);
    j["compare"] = (out / "compare.mp4").string();
  }
  return j;
}

nlohmann::json training_json(const TrainReport& report, const TalkingHeadModel& model) {
  nlohmann::json j = {{"sentences", report.sentences},
                      {"utterances", report.utterances},
                      {"frames", report.frames},
                      {"states", report.states},
                      {"trained_states", report.trained},
                      {"seconds", report.seconds},
                      {"stages",
                       {{"aam_and_fits", report.frontend_seconds},
                        {"state_models", report.sgpdm_seconds},
                        {"validation_scores", report.scoring_seconds}}},
                      {"methods", nlohmann::json::array()},
                      {"default_aligned", model.default_method(LabelOrigin::aligned)},
                      {"default_recognised", model.default_method(LabelOrigin::recognised)},
                      {"default_foreign_voice", foreign_voice_default(model)},
                      {"validation", nlohmann::json::array()}};
  for (const auto& name : model.methods()) {
    nlohmann::json m = {{"name", name}, {"settings", model.method(name).settings()}};
    for (const auto& [trained, seconds] : report.method_seconds)
      if (trained == name) m["seconds"] = seconds;
    j["methods"].push_back(std::move(m));
  }
  j["validation"] = validation_json(model);
  j["held_out"] = report.held_out;  // the training sentences held out to validate (no --validation)
  j["coverage"] = coverage_json(report.coverage);
  j["files"] = nlohmann::json::array();
  for (const auto& f : report.files)
    j["files"].push_back({{"name", f.name},
                          {"seconds", f.seconds},
                          {"speech_seconds", f.speech_seconds},
                          {"unmatched_seconds", f.unmatched_seconds},
                          {"warning", file_speech_warning(f)}});
  j["tasks"] = nlohmann::json::array();
  for (const auto& t : report.tasks)
    j["tasks"].push_back({{"id", t.id}, {"inputs", t.inputs}, {"start", t.start}, {"seconds", t.seconds}, {"bytes", t.bytes}});
  double critical = 0;
  const auto path = critical_path(report.tasks, &critical);
  j["critical_path"] = {{"seconds", critical}, {"tasks", path}};
  return j;
}

std::string stream_frame_json(const StreamFrame& f, std::optional<double> processing_ms) {
  std::string line =
      fmt::format(R"({{"frame":{},"t":{:.2f},"latency_ms":{:.1f},"params":[)", f.index, f.time, f.latency_ms);
  for (Eigen::Index i = 0; i < f.params.size(); ++i) line += fmt::format("{}{:.6g}", i ? "," : "", f.params[i]);
  line += "],\"landmarks\":[";
  for (Eigen::Index i = 0; i < f.landmarks.size() / 2; ++i)
    line += fmt::format("{}[{:.2f},{:.2f}]", i ? "," : "", f.landmarks[2 * i], f.landmarks[2 * i + 1]);
  line += fmt::format("],\"cue\":\"{}\"", f.cue);
  if (processing_ms) line += fmt::format(",\"processing_ms\":{:.2f}", *processing_ms);
  return line + "}";
}

namespace {

nlohmann::json sentence_json(const SentenceScore& s, double seconds, const std::string& name, std::size_t position) {
  return {{"name", name},
          {"position", position},
          {"mse", s.mse},
          {"cc", s.cc},
          {"nmse", s.nmse},
          {"lip_rmse_px", s.lip_rmse_px},
          {"cc_by_param", std::vector<double>(s.cc_by_param.data(), s.cc_by_param.data() + s.cc_by_param.size())},
          {"cc_speech", maybe(s.cc_speech)},
          {"cc_silence", maybe(s.cc_silence)},
          {"lips", lips_json(s.lips)},
          {"seconds", seconds}};
}

SentenceScore sentence_score(const nlohmann::json& j) {
  SentenceScore s;
  s.mse = j.at("mse").get<double>();
  s.cc = j.at("cc").get<double>();
  s.nmse = j.at("nmse").get<double>();
  s.lip_rmse_px = j.at("lip_rmse_px").get<double>();
  const auto by_param = j.at("cc_by_param").get<std::vector<double>>();
  s.cc_by_param = Eigen::Map<const Eigen::VectorXd>(by_param.data(), static_cast<Eigen::Index>(by_param.size()));
  s.cc_speech = number_or_nan(j.at("cc_speech"));
  s.cc_silence = number_or_nan(j.at("cc_silence"));
  if (j.contains("lips")) s.lips = lips_of(j.at("lips"));  // shards of an older talkhead have none
  return s;
}

}  // namespace

nlohmann::json evaluation_json(const Evaluation& e, LabelOrigin labels, const std::vector<std::string>& names,
                               const std::vector<std::size_t>& positions) {
  nlohmann::json j = {{"sentences", e.sentences}, {"labels", to_string(labels)}, {"methods", nlohmann::json::array()}};
  for (std::size_t k = 0; k < e.methods.size(); ++k) {
    const MethodSummary& m = e.methods[k];
    nlohmann::json row = {{"name", m.name}, {"amse", m.amse}, {"amse_sd", m.amse_sd}, {"acc", m.acc},
                          {"acc_sd", m.acc_sd}, {"nmse", m.nmse}, {"lip_rmse_px", m.lip_rmse_px},
                          {"acc_speech", m.acc_speech}, {"acc_silence", m.acc_silence},
                          {"acc_by_param", m.acc_by_param}, {"lips", lips_json(m.lips)},
                          {"synthesis_s_per_sentence", m.synthesis_seconds / std::max<std::size_t>(1, m.sentences)}};
    if (!names.empty() && k < e.scores.size()) {
      row["per_sentence"] = nlohmann::json::array();
      for (std::size_t i = 0; i < e.scores[k].size() && i < names.size(); ++i)
        row["per_sentence"].push_back(sentence_json(e.scores[k][i], e.seconds[k][i], names[i],
                                                    i < positions.size() ? positions[i] : i));
    }
    j["methods"].push_back(std::move(row));
  }
  return j;
}

namespace {

// The shards of one split: the same corpus and split, one N, each I once, every I there.
void check_shards_cover_the_split(const std::vector<std::pair<std::string, nlohmann::json>>& files) {
  std::optional<std::size_t> count;
  std::map<std::size_t, std::string> seen;
  const auto& [first, head] = files.front();
  for (const auto& [file, j] : files) {
    for (const char* key : {"corpus", "split"})
      if (j.value(key, std::string()) != head.value(key, std::string()))
        throw InputError(file, std::string("evaluates another ") + key + " than " + first);
    Shard shard;
    try {
      shard = Shard::parse(j.value("shard", std::string("0/1")));
    } catch (const InputError& e) {
      throw InputError(file, "has a bad shard (" + e.problem() + ")");
    }
    if (count && *count != shard.count)
      throw InputError(file, "is shard " + shard.text() + ", the files before it of " + std::to_string(*count));
    count = shard.count;
    if (auto [it, fresh] = seen.emplace(shard.index, file); !fresh)
      throw InputError(file, "is shard " + shard.text() + ", as " + it->second + " is");
  }
  for (std::size_t i = 0; i < *count; ++i)
    if (!seen.count(i))
      throw InputError(first, "shard " + std::to_string(i) + "/" + std::to_string(*count) +
                                  " of its split is missing from the files to merge");
}

}  // namespace

MergedEvaluation merge_evaluations(const std::vector<std::pair<std::string, nlohmann::json>>& files) {
  struct Row {
    std::string name, file;
    std::vector<SentenceScore> scores;
    std::vector<double> seconds;
  };
  if (files.empty()) throw InputError("--merge", "names no files");
  std::vector<std::string> methods;
  std::optional<std::string> labels, reference;  // the first file with sentences sets them
  std::map<std::size_t, Row> rows;  // by place in the split
  for (const auto& [file, j] : files) {
    try {
      if (j.at("sentences").get<std::size_t>() == 0) continue;  // an empty shard
      std::vector<std::string> names;
      for (const auto& m : j.at("methods")) names.push_back(m.at("name").get<std::string>());
      const std::string l = j.at("labels").get<std::string>();
      if (!reference) {
        reference = file;
        labels = l;
        methods = names;
      }
      if (names != methods) throw InputError(file, "evaluates other methods than " + *reference);
      if (l != *labels) throw InputError(file, "has " + l + " labels, " + *reference + " " + *labels);
      // Every method scores the same sentences, in the same order, as the file's first.
      std::vector<std::pair<std::size_t, std::string>> sentences;
      for (std::size_t k = 0; k < names.size(); ++k) {
        const auto& m = j["methods"][k];
        if (!m.contains("per_sentence"))
          throw InputError(file, "has no per-sentence scores (not written by talkhead eval --json)");
        std::vector<std::pair<std::size_t, std::string>> these;
        for (const auto& s : m["per_sentence"])
          these.emplace_back(s.at("position").get<std::size_t>(), s.at("name").get<std::string>());
        if (k == 0) sentences = these;
        if (these != sentences) throw InputError(file, "scores other sentences by " + names[k] + " than by " + names[0]);
      }
      for (const auto& [position, name] : sentences) {
        if (const auto it = rows.find(position); it != rows.end())
          throw InputError(file, "sentence " + name + " is also in " + it->second.file);
        rows[position] = {name, file, {}, {}};
      }
      for (std::size_t k = 0; k < names.size(); ++k) {
        std::size_t i = 0;
        for (const auto& s : j["methods"][k]["per_sentence"]) {
          Row& r = rows[sentences[i++].first];
          r.scores.push_back(sentence_score(s));
          r.seconds.push_back(s.at("seconds").get<double>());
        }
      }
    } catch (const nlohmann::json::exception& e) {
      throw InputError(file, std::string("is not an evaluation of talkhead eval --json (") + e.what() + ")");
    }
  }
  check_shards_cover_the_split(files);
  MergedEvaluation out;
  out.labels = labels == std::string("recognised") ? LabelOrigin::recognised : LabelOrigin::aligned;
  std::vector<std::vector<SentenceScore>> scores(methods.size());
  std::vector<std::vector<double>> seconds(methods.size());
  for (const auto& [position, r] : rows) {
    out.names.push_back(r.name);
    out.positions.push_back(position);
    for (std::size_t k = 0; k < methods.size(); ++k) {
      scores[k].push_back(r.scores[k]);
      seconds[k].push_back(r.seconds[k]);
    }
  }
  out.evaluation = summarise_evaluation(methods, std::move(scores), std::move(seconds));
  return out;
}

nlohmann::json methods_json(const TalkingHeadModel& model) {
  nlohmann::json j = {{"methods", model.methods()},
                      {"types", nlohmann::json::array()},
                      {"default_aligned", model.default_method(LabelOrigin::aligned)},
                      {"default_recognised", model.default_method(LabelOrigin::recognised)},
                      {"default_foreign_voice", foreign_voice_default(model)},
                      {"voice_profile", model.voice_profile().calibrated()
                                            ? nlohmann::json{{"foreign_above", model.voice_profile().foreign_above()},
                                                             {"own_median_distance", model.voice_profile().own_median()}}
                                            : nlohmann::json()},
                      {"validation", nlohmann::json::array()},
                      {"built_with", model.built_with()}};
  for (const auto& name : model.methods()) {
    const Method& m = model.method(name);
    const MethodType* t = find_method_type(name);
    j["types"].push_back({{"name", name},
                          {"aliases", t ? t->aliases : std::vector<std::string>{}},
                          {"summary", t ? t->summary : std::string()},
                          {"reads_audio", t && t->reads_audio},
                          {"reads_phones", t && t->reads_phones},
                          {"settings", m.settings()},
                          {"context_frames", m.context_frames()}});
  }
  j["validation"] = validation_json(model);
  return j;
}

nlohmann::json method_types_json() {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& t : method_types())
    j.push_back({{"name", t.name},
                 {"aliases", t.aliases},
                 {"summary", t.summary},
                 {"reads_audio", t.reads_audio},
                 {"reads_phones", t.reads_phones},
                 {"state_models", t.state_models}});
  return j;
}

nlohmann::json evaluate_split_json(const std::vector<const TalkingHeadModel*>& models, const PreparedSplit& data,
                                   const std::vector<std::string>& methods, const SynthesisOptions& options,
                                   const Cache& cache, LabelOrigin labels, const std::string& corpus,
                                   const std::string& split, const Shard& shard) {
  // An empty shard (more shards than sentences) evaluates nothing: an empty evaluation.
  const Evaluation e =
      data.sentences.empty() ? Evaluation{} : evaluate(models, data.sentences, data.media, methods, options, cache);
  std::vector<std::string> names;
  for (const auto& s : data.sentences) names.push_back(s.name);
  nlohmann::json j = evaluation_json(e, labels, names, data.positions);
  j["corpus"] = corpus;
  j["split"] = split;
  if (!shard.whole()) j["shard"] = shard.text();
  return j;
}

nlohmann::json coverage_json(const DataCoverage& c) {
  return {{"minutes", c.seconds / 60},         {"speech_minutes", c.speech_seconds / 60},
          {"phones", c.phones},                {"phones_missing", c.phones_missing},
          {"visemes", c.visemes},              {"warning", coverage_warning(c)}};
}

nlohmann::json speech_json(const std::vector<SentenceData>& sentences) {
  nlohmann::json files = nlohmann::json::array();
  std::size_t utterances = 0;
  const std::vector<FileSpeech> speech = file_speech(sentences);
  for (std::size_t i = 0; i < sentences.size(); ++i) {
    nlohmann::json spans = nlohmann::json::array();
    for (const auto& u : utterance_spans(sentences[i].labels)) {
      const bool unmatched = has_unmatched_speech(sentences[i].labels, u);  // left out of training
      spans.push_back({{"first", u.first}, {"frames", u.frames}, {"unmatched", unmatched}});
      utterances += !unmatched;
    }
    files.push_back({{"name", speech[i].name},
                     {"frames", sentences[i].frames},
                     {"speech_seconds", speech[i].speech_seconds},
                     {"unmatched_seconds", speech[i].unmatched_seconds},
                     {"warning", file_speech_warning(speech[i])},
                     {"utterances", std::move(spans)}});
  }
  return {{"coverage", coverage_json(data_coverage(sentences))},
          {"utterances", utterances},
          {"files", std::move(files)}};
}

}  // namespace talkhead
