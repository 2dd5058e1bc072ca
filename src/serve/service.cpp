#include "serve/service.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <optional>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.hpp"
#include "corpus/corpus.hpp"
#include "corpus/labels.hpp"

namespace talkhead::serve {
namespace {

using json = nlohmann::json;

std::string dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

Answer json_answer(const json& j) { return {200, "application/json", dump(j), {}}; }

std::string value_or(const Query& q, const std::string& key, const std::string& fallback = "") {
  const auto it = q.find(key);
  return it == q.end() ? fallback : it->second;
}

bool is_cue_format(const std::string& f) {
  const auto& all = cue_exporters();
  return std::any_of(all.begin(), all.end(), [&](const auto& e) { return e->name() == f; });
}

char cue_at(const std::vector<MouthCue>& cues, double t) {
  auto it = std::upper_bound(cues.begin(), cues.end(), t, [](double x, const MouthCue& c) { return x < c.start; });
  return it == cues.begin() ? 'X' : std::prev(it)->shape;
}

// The JSON of format=frames: every frame's parameters, landmarks, state and mouth shape.
json frames_json(const Animation& a, const LipSync& sync, const TalkingHeadModel& model) {
  const RgbImage& bg = model.background();
  json j = {{"method", a.method},         {"method_chosen_by", a.chosen_by},
            {"voice_ratio", a.voice_ratio ? json(*a.voice_ratio) : json()},
            {"frequency_warp", a.frequency_warp ? json(*a.frequency_warp) : json()},
            {"labels", to_string(a.labels)}, {"fps", kFrameRate},
            {"frames", a.params.rows()},  {"width", bg.width},
            {"height", bg.height},        {"landmark_ids", model.output_landmark_ids()},
            {"warnings", a.warnings},     {"data", json::array()},
            {"cues", json::array()}};
  for (const auto& c : sync.track.mouth) j["cues"].push_back({{"t", c.start}, {"shape", std::string(1, c.shape)}});
  json& data = j["data"];
  for (Eigen::Index k = 0; k < a.params.rows(); ++k) {
    const Similarity& pose = a.poses.size() == static_cast<std::size_t>(a.params.rows()) ? a.poses[k] : a.poses.at(0);
    const Shape s = model.output_landmarks(a.params.row(k), pose);
    json points = json::array();
    for (Eigen::Index p = 0; p < s.rows(); ++p) points.push_back({s(p, 0), s(p, 1)});
    const double t = static_cast<double>(k) / kFrameRate;
    const auto& states = a.synthesis.frame_state;
    data.push_back({{"frame", k},
                    {"t", t},
                    {"params", std::vector<double>(a.params.row(k).data(), a.params.row(k).data() + a.params.cols())},
                    {"landmarks", std::move(points)},
                    {"state", static_cast<std::size_t>(k) < states.size() ? states[k] : -1},
                    {"cue", std::string(1, cue_at(sync.track.mouth, t))}});
  }
  return j;
}

std::string read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + p.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A directory for one answer's files, removed when the answer is made.
class ScratchDir {
 public:
  explicit ScratchDir(const std::filesystem::path& root) {
    static std::atomic<unsigned long> counter{0};
    path_ = root / fmt::format("answer-{}-{}", ::getpid(), counter++);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// The method asked for: a registry name the model holds, or InputError("method", ...).
void check_method(const Animator& animator, const std::string& method) {
  if (method.empty() || animator.model().find_method(method)) return;
  std::string held;
  for (const auto& m : animator.methods()) held += (held.empty() ? "" : ", ") + m;
  if (!find_method_type(method))
    throw InputError("method", "no method is called '" + method + "'; methods: " + method_type_list());
  throw InputError("method", "the model has no method '" + method + "'; it has " + held);
}

}  // namespace

Answer error_answer(unsigned status, const std::string& message) {
  return {status, "application/json", dump({{"error", message}}), {}};
}

std::string transcript_of_alignment(const std::filesystem::path& align) {
  std::string words;
  for (const auto& s : read_grid_align(align))
    if (s.label != "sil" && s.label != "sp") words += (words.empty() ? "" : " ") + s.label;
  return words;
}

std::vector<std::string> Service::formats() {
  std::vector<std::string> f{"frames"};
  for (const auto& e : cue_exporters()) f.push_back(e->name());
  f.push_back("mouth");
  f.push_back("mp4");
  return f;
}

Service::Service(const Animator& animator, ServiceOptions options)
    : animator_(animator), options_(std::move(options)) {
  can_stream_ = animator_.model().find_method("dnn-stream") != nullptr;
  if (!options_.samples.empty()) {
    for (const auto& s : scan_corpus(options_.samples).sentences)
      if (s.align) samples_.push_back({s.name, transcript_of_alignment(*s.align), s.media});
  }
  if (options_.temp_dir.empty()) options_.temp_dir = std::filesystem::temp_directory_path();
}

Answer Service::health() const {
  const RgbImage& bg = animator_.model().background();
  return json_answer({{"status", "ok"},
                      {"version", TALKHEAD_VERSION},
                      {"methods", animator_.methods()},
                      {"formats", formats()},
                      {"stream", can_stream_},
                      {"frame", {{"width", bg.width}, {"height", bg.height}}},
                      {"landmark_ids", animator_.model().output_landmark_ids()},
                      {"max_seconds", options_.max_seconds},
                      {"max_body_bytes", options_.max_body_bytes}});
}

Answer Service::samples() const {
  json list = json::array();
  for (const auto& s : samples_) list.push_back({{"name", s.name}, {"transcript", s.transcript}});
  return json_answer({{"samples", list},
                      {"attribution",
                       "GRID audiovisual sentence corpus (Cooke, Barker, Cunningham & Shao 2006), speaker 1, "
                       "CC BY 4.0"}});
}

Answer Service::sample(const std::string& name) const {
  for (const auto& s : samples_)
    if (s.name == name) {
      const std::string ext = s.media.extension().string();
      return {200, ext == ".wav" ? "audio/wav" : "video/mpeg", read_bytes(s.media), {}};
    }
  return error_answer(404, "no sample is called '" + name + "'");
}

Answer Service::animate(const Query& query, std::string body, const std::atomic<bool>* stop) const {
  const std::string format = value_or(query, "format", "frames");
  const auto known = formats();
  if (std::find(known.begin(), known.end(), format) == known.end()) {
    std::string list;
    for (const auto& f : known) list += (list.empty() ? "" : ", ") + f;
    throw InputError("format", "'" + format + "' is not a format; formats: " + list);
  }
  const std::string cues_from = value_or(query, "cues", "phones");
  if (cues_from != "phones" && cues_from != "model")
    throw InputError("cues", "'" + cues_from + "' is neither phones nor model");
  const std::string method = value_or(query, "method");
  check_method(animator_, method);
  if (body.empty()) throw InputError("body", "is empty: post the media file as the request's body");
  const std::string transcript = value_or(query, "transcript");
  const LabelSource labels = transcript.empty() ? LabelSource{LabelSource::Kind::recognize, ""}
                                                : LabelSource{LabelSource::Kind::transcript, transcript};
  MediaSource media = MediaSource::from_bytes(std::move(body), value_or(query, "name", "upload"));
  media.with_max_seconds(options_.max_seconds);
  const ProgressHook progress = [stop](const std::string&, double) { return !(stop && stop->load()); };

  const CueOptions cues;
  AnimateOptions quick;  // the synthesis alone: no rendering, no fit of an input video
  quick.method = method;
  quick.render = false;
  quick.fit_input_video = false;
  quick.progress = progress;
  if (is_cue_format(format)) {
    const LipSync sync = cues_from == "phones" ? lip_sync_of_media(media, labels, {}, cues)
                                               : lip_sync_following_model(animator_, media, labels, method, {}, cues, progress);
    const CueExporter& e = cue_exporter(format);
    const std::string type = format == "tsv" || format == "dat" ? "text/plain; charset=utf-8"
                             : format == "xml"                  ? "application/xml"
                                                                : "application/json";
    return {200, type, e.text(sync.track, {media.name(), sync.seconds, 24, cues.idle_shape()}), {}};
  }
  if (format == "frames" || format == "mouth") {
    const Animation a = animator_.animate(media, labels, quick);
    const LipSync sync = lip_sync_of_animation(a, animator_.model(), animator_.mouth_range(), cues);
    if (format == "mouth") return {200, "application/json", mouth_json(sync), {}};
    return json_answer(frames_json(a, sync, animator_.model()));
  }
  // mp4: synth's path, into a scratch directory.
  const ScratchDir dir(options_.temp_dir);
  SynthRequest request;
  request.method = method;
  request.progress = progress;
  synthesize_to_directory(animator_, media, labels, request, dir.path());
  return {200, "video/mp4", read_bytes(dir.path() / "video.mp4"), {}};
}

Answer Service::answer(const std::string& verb, const std::string& path, const Query& query, std::string body,
                       const std::atomic<bool>* stop) const {
  const bool get = verb == "GET";
  auto only = [&](bool ok, const char* allowed) -> std::optional<Answer> {
    if (ok) return std::nullopt;
    Answer a = error_answer(405, path + " takes " + allowed);
    a.headers.push_back({"Allow", allowed});
    return a;
  };
  try {
    if (path == "/v1/health") return only(get, "GET").value_or(health());
    if (path == "/v1/methods") return only(get, "GET").value_or(json_answer(methods_json(animator_.model())));
    if (path == "/v1/samples") return only(get, "GET").value_or(samples());
    if (path.rfind("/v1/samples/", 0) == 0) {
      if (auto a = only(get, "GET")) return *a;
      return sample(path.substr(std::string("/v1/samples/").size()));
    }
    if (path == "/v1/animate") {
      if (auto a = only(verb == "POST", "POST")) return *a;
      return animate(query, std::move(body), stop);
    }
    return error_answer(404, "no endpoint " + path);
  } catch (const Cancelled&) {
    Answer a = error_answer(503, "the server is stopping");
    a.headers.push_back({"Retry-After", "5"});
    return a;
  } catch (const InputError& e) {
    // A query that names no format, method or label kind is malformed (400); media or a
    // transcript that cannot be animated is well-formed but unprocessable (422).
    const std::string& f = e.file();
    const bool query = f == "format" || f == "method" || f == "cues" || f == "body";
    return error_answer(query ? 400 : 422, e.what());
  } catch (const std::exception& e) {
    return error_answer(500, std::string("internal error: ") + e.what());
  }
}

}  // namespace talkhead::serve
