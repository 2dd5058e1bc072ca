#include "pipeline/reports.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace talkhead {

nlohmann::json synthesis_json(const DirectorySynthesis& d, const std::filesystem::path& out) {
  const AnimationSummary& s = d.summary;
  nlohmann::json j = {{"frames", s.frames},
                      {"method", s.method},
                      {"method_chosen_by", s.chosen_by},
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
    j["compare"] = (out / "compare.mp4").string();
  }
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

nlohmann::json evaluation_json(const Evaluation& e, LabelOrigin labels) {
  nlohmann::json j = {{"sentences", e.sentences}, {"labels", to_string(labels)}, {"methods", nlohmann::json::array()}};
  for (const auto& m : e.methods)
    j["methods"].push_back({{"name", m.name}, {"amse", m.amse}, {"amse_sd", m.amse_sd}, {"acc", m.acc},
                            {"acc_sd", m.acc_sd}, {"nmse", m.nmse}, {"lip_rmse_px", m.lip_rmse_px},
                            {"acc_speech", m.acc_speech}, {"acc_silence", m.acc_silence},
                            {"acc_by_param", m.acc_by_param},
                            {"synthesis_s_per_sentence", m.synthesis_seconds / std::max<std::size_t>(1, m.sentences)}});
  return j;
}

nlohmann::json methods_json(const TalkingHeadModel& model) {
  nlohmann::json j = {{"methods", model.methods()},
                      {"types", nlohmann::json::array()},
                      {"default_aligned", model.default_method(LabelOrigin::aligned)},
                      {"default_recognised", model.default_method(LabelOrigin::recognised)},
                      {"validation", nlohmann::json::array()}};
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
  for (const auto& s : model.method_scores())
    j["validation"].push_back({{"method", s.method}, {"labels", to_string(s.labels)}, {"acc", s.acc},
                               {"amse", s.amse}, {"sentences", s.sentences}});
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

}  // namespace talkhead
