// Talking-head model file (version 12; versions 7 to 11 are read too): one binary record (core/binary.hpp), magic
// "THMODEL\0", then the state models' SGPDM records one after another, each with its own
// checksum (the file ends with the last), so that a load checks the model record's bytes and
// leaves the state models, four fifths of the file, for their first use. The model record's
// payload: switching kind, pose-normalisation flag, audio and label context (v2), audio mean
// and sd, visual scale, mean
// offset, background frame (width, height, RGB bytes), its pose and its 68 landmarks (v5: 0
// or 68 rows), the VLMM as JSON text,
// the AAM record, per state its fallback and the size of its SGPDM record after the model record
// (0: untrained), then the trained methods (name and parameters each), the methods' validation
// scores (v3), and a sample of the state models' training frames (v7: the speaker's mouth
// range without reading the state models), and the training sentences' AAM fit PSNRs (v8:
// whether a video's face is the speaker's). Version 9: a model may hold no state models at all
// (trained with --methods naming other methods alone): every state's record is then empty.
// Version 10: the versions of the libraries that shaped its numbers (model/versions.hpp), JSON.
// Version 11: each validation score holds its lip measures against dlib's tracks (4 doubles,
// NaN where unknown). Version 12: a network's record may name how many of the MFCC
// coefficients it reads (methods/window_networks.cpp, stream_network.cpp). Version 13: the
// speaker's voice profile (audio/voice_profile.hpp; empty matrices for none).
#include <algorithm>
#include <cmath>
#include <exception>
#include <optional>

#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/binary.hpp"
#include "core/parallel.hpp"
#include "core/error.hpp"
#include "model/talking_head.hpp"

namespace talkhead {
namespace {
constexpr char kMagic[8] = {'T', 'H', 'M', 'O', 'D', 'E', 'L', '\0'};
// 2: the state models' audio and label context; 3: sliding-window networks, validation scores;
// 4: SGPDM records with inducing points (version 2), the sgpdm-sparse method;
// 5: the background frame's 68 landmarks; 6: XXH3 checksums, SGPDM records with predictors
// (version 4); 7: the state models' records after the model record, each checked on its own;
// 8: the training sentences' fit PSNRs; 9: models without state models; 10: built-with versions;
// 11: lip measures in the validation scores; 12: the networks' MFCC coefficients; 13: the
// voice profile
constexpr std::uint32_t kVersion = 13;
constexpr std::uint32_t kOldestVersion = 7;
}  // namespace

void TalkingHeadModel::save(const std::filesystem::path& path) const { write_file_atomic(path, bytes()); }

std::string TalkingHeadModel::bytes() const {
  BinaryWriter w;
  const SsgpdmVlmm& core = *ssgpdm_;
  w.put<std::uint8_t>(core.switching == Switching::vlmm ? 0 : 1);
  w.put<std::uint8_t>(pose_normalise_);
  w.put<std::int32_t>(core.audio_context);
  w.put<std::int32_t>(core.label_context);
  w.put<std::int32_t>(core.label_step);
  w.put_matrix(audio_mean_);
  w.put_matrix(audio_sd_);
  w.put<double>(visual_scale_);
  w.put_matrix(mean_offset_);
  w.put<std::int32_t>(background_.width);
  w.put<std::int32_t>(background_.height);
  w.put_string(std::string(background_.data.begin(), background_.data.end()));
  for (double v : {background_pose_.a, background_pose_.b, background_pose_.tx, background_pose_.ty}) w.put<double>(v);
  w.put_matrix(Eigen::MatrixXd(background_landmarks_));
  w.put_string(core.vlmm.to_json());
  std::string records;
  aam_.write(records);
  w.put_string(records);
  const auto& models = core.models.all();
  w.put<std::uint64_t>(models.size());
  std::string state_records;
  for (std::size_t s = 0; s < models.size(); ++s) {
    w.put<std::int32_t>(core.fallback[s]);
    const std::size_t before = state_records.size();
    if (models[s]) models[s]->write(state_records);
    w.put<std::uint64_t>(state_records.size() - before);
  }
  w.put<std::uint64_t>(trained_.size());
  for (const auto& b : trained_) b->write(w);
  w.put<std::uint64_t>(method_scores_.size());
  for (const auto& m : method_scores_) {
    w.put_string(m.method);
    w.put<std::uint8_t>(m.labels == LabelOrigin::aligned ? 0 : 1);
    w.put<double>(m.acc);
    w.put<double>(m.amse);
    w.put<std::uint64_t>(m.sentences);
    for (double v : {m.lips.opening_cc, m.lips.opening_cc_speech, m.lips.width_cc, m.lips.lmd_px}) w.put<double>(v);
  }
  w.put_matrix(reference_);
  w.put_matrix(Eigen::Map<const Eigen::VectorXd>(training_fit_psnr_.data(), static_cast<Eigen::Index>(training_fit_psnr_.size())));
  w.put_string(nlohmann::json(built_with_).dump());
  voice_.write(w);
  std::string out;
  write_record(out, kMagic, kVersion, w.bytes());
  out += state_records;
  return out;
}

TalkingHeadModel TalkingHeadModel::load(const std::filesystem::path& path) {
  const auto file = std::make_shared<const OpenFile>(path);
  const MappedFile bytes(*file);
  return read(bytes.bytes(), path.string(), file);
}

TalkingHeadModel TalkingHeadModel::read(std::string_view in, const std::string& origin) {
  TalkingHeadModel m = read(in, origin, nullptr);
  m.ssgpdm_->models.all();  // every check now, as the contract says
  return m;
}

TalkingHeadModel TalkingHeadModel::read(std::string_view in, const std::string& origin,
                                        const std::shared_ptr<const OpenFile>& file) {
  std::size_t pos = 0;
  std::uint32_t version = 0;
  BinaryReader r = read_record(in, pos, kMagic, kOldestVersion, kVersion, &version, origin, "talkhead model");
  TalkingHeadModel m;
  SsgpdmVlmm& core = *m.ssgpdm_;
  auto kind = r.get<std::uint8_t>();
  if (kind > 1) r.fail("has an unknown switching kind");
  core.switching = kind == 0 ? Switching::vlmm : Switching::phoneme;
  m.pose_normalise_ = r.get<std::uint8_t>() != 0;
  core.audio_context = r.get<std::int32_t>();
  core.label_context = r.get<std::int32_t>();
  core.label_step = r.get<std::int32_t>();
  if (core.audio_context < 0 || core.audio_context > 25 || core.label_context < 0 || core.label_context > 25 ||
      core.label_step < 1 || core.label_step > 25)
    r.fail("has a bad audio or label context");
  r.matrix_into(m.audio_mean_);
  r.matrix_into(m.audio_sd_);
  m.visual_scale_ = r.real();
  r.matrix_into(m.mean_offset_);
  m.background_.width = r.get<std::int32_t>();
  m.background_.height = r.get<std::int32_t>();
  std::string pixels = r.string();
  if (m.background_.width <= 0 || m.background_.height <= 0 || m.background_.width > 8192 ||
      m.background_.height > 8192 ||
      pixels.size() != static_cast<std::size_t>(m.background_.width) * m.background_.height * 3)
    r.fail("has a bad background frame");
  m.background_.data.assign(pixels.begin(), pixels.end());
  m.background_pose_ = {r.real(), r.real(), r.real(), r.real()};
  Eigen::MatrixXd marks;
  r.matrix_into(marks);
  if (!(marks.rows() == 0 || (marks.rows() == 68 && marks.cols() == 2)) || !marks.allFinite())
    r.fail("has bad background landmarks");
  m.background_landmarks_ = marks;
  core.vlmm = Vlmm::from_json(r.string(), origin);
  const std::string_view aam = r.view();
  std::size_t apos = 0;
  m.aam_ = AppearanceModel::read(aam, apos, origin, /*verified=*/true);
  core.visual_params = m.aam_.params();
  core.audio_dims = m.audio_mean_.size();
  auto states = r.count(1u << 24);
  if (states != core.vlmm.state_count()) r.fail("has a state count that does not match its VLMM");
  std::vector<StateModels::Extent> records;
  std::uint64_t end = pos;  // of the state records read so far
  for (std::uint64_t s = 0; s < states; ++s) {
    int f = r.get<std::int32_t>();
    if (f < 0 || static_cast<std::uint64_t>(f) >= states) r.fail("has a bad fallback state");
    core.fallback.push_back(f);
    const std::uint64_t size = r.get<std::uint64_t>();
    if (size > in.size() - end) r.fail("is truncated (its state models)");
    records.push_back({end, size});
    end += size;
  }
  if (end != in.size())
    throw InputError(origin, "talkhead model has bytes after its last state model");
  const bool no_state_models =
      std::all_of(records.begin(), records.end(), [](const StateModels::Extent& e) { return e.size == 0; });
  if (no_state_models && version < 9) r.fail("has no state models");
  // With state models, the start state has its own (every other state may fall back to it).
  if (!no_state_models && (records[Vlmm::kStart].size == 0 || core.fallback[Vlmm::kStart] != Vlmm::kStart))
    r.fail("has no model of its start state");
  for (std::uint64_t s = 0; s < states && !no_state_models; ++s)
    if (records[core.fallback[s]].size == 0) r.fail("has a state whose fallback has no model");
  auto nb = r.count(64);
  for (std::uint64_t b = 0; b < nb; ++b) m.trained_.push_back(read_method(r));
  m.assemble_methods(!no_state_models);
  if (m.methods().empty()) r.fail("holds no method");
  const auto methods = m.methods();
  for (auto n = r.count(256); n > 0; --n) {
    MethodScore s;
    s.method = r.string();
    if (std::find(methods.begin(), methods.end(), s.method) == methods.end())
      r.fail("scores a method it does not hold ('" + s.method + "')");
    const auto labels = r.get<std::uint8_t>();
    if (labels > 1) r.fail("has a score of unknown labels");
    s.labels = labels == 0 ? LabelOrigin::aligned : LabelOrigin::recognised;
    s.acc = r.real();
    s.amse = r.real();
    s.sentences = r.count(1u << 24);
    if (version >= 11)
      for (double* v : {&s.lips.opening_cc, &s.lips.opening_cc_speech, &s.lips.width_cc, &s.lips.lmd_px}) {
        *v = r.get<double>();
        if (!std::isnan(*v) && !std::isfinite(*v)) r.fail("has a bad lip score");
      }
    m.method_scores_.push_back(s);
  }
  r.matrix_into(m.reference_);
  if (m.reference_.rows() < 1 || m.reference_.rows() > static_cast<Eigen::Index>(kReferenceFrames) ||
      m.reference_.cols() != m.aam_.params())
    r.fail("has a bad sample of training frames");
  if (version >= 8) {
    Eigen::MatrixXd psnr;
    r.matrix_into(psnr);
    if (psnr.cols() > 1 || psnr.rows() > (1 << 20) || !psnr.allFinite() || (psnr.array() < 0).any() ||
        (psnr.array() > 200).any())
      r.fail("has bad training fit PSNRs");
    m.training_fit_psnr_.assign(psnr.data(), psnr.data() + psnr.size());
    if (!std::is_sorted(m.training_fit_psnr_.begin(), m.training_fit_psnr_.end())) r.fail("has unsorted training fit PSNRs");
  }
  if (version >= 10) {
    const auto j = nlohmann::json::parse(r.string(), nullptr, false);
    if (!j.is_object() || j.size() > 64) r.fail("has bad library versions");
    for (const auto& [k, v] : j.items()) {
      if (!v.is_string()) r.fail("has bad library versions");
      m.built_with_[k] = v.get<std::string>();
    }
  }
  if (version >= 13) {
    m.voice_ = VoiceProfile::read(r);
    if (!m.voice_.empty() && m.voice_.width() != m.audio_mean_.size()) r.fail("has a voice profile of another width");
  }
  if (!r.at_end()) r.fail("has bytes after its last field");
  const auto k = m.aam_.params();
  if (m.audio_mean_.size() != m.audio_sd_.size() || m.mean_offset_.size() != k || !(m.visual_scale_ > 0) ||
      (m.audio_sd_.array() <= 0).any())
    r.fail("has inconsistent normalisations");
  // Each state model, when it is read, must fit the audio and visual sizes checked here.
  StateModels::Check fits = [k, audio = core.input_width(m.audio_mean_.size()), origin](const gp::Sgpdm& g) {
    if (g.visual_params().log_w.size() != k || g.audio_params().log_w.size() != audio)
      throw InputError(origin, "talkhead model has a state model of another audio or visual size");
  };
  if (file) {
    core.models = StateModels(file, std::move(records), std::move(fits));
  } else {  // the records' bytes are the caller's: read them now, from `in`
    StateModels::Models models(records.size());
    for (std::size_t s = 0; s < records.size(); ++s)
      if (records[s].size > 0)
        models[s] = StateModels::read_record(in.substr(records[s].offset, records[s].size), origin, fits);
    core.models = StateModels(std::move(models));
  }
  for (const auto& b : m.trained_)
    if (!b->fits(m.audio_mean_.size(), k)) r.fail("has a method '" + b->name() + "' of another size");
  if (!std::isfinite(m.background_pose_.a) || (m.background_pose_.a == 0 && m.background_pose_.b == 0))
    r.fail("has a degenerate background pose");
  m.origin_ = origin;
  return m;
}

}  // namespace talkhead
