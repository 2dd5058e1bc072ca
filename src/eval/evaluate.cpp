#include "eval/evaluate.hpp"

#include "frontend/utterances.hpp"

#include <chrono>
#include <map>
#include <stdexcept>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "core/progress.hpp"

namespace talkhead {
namespace {

// Whether the AAM models every mouth point (48-67) the lip measures read.
bool has_mouth(const PointSet& points) {
  int mouth = 0;
  for (int i : points.indices) mouth += i >= 48 && i < 68;
  return mouth == 20;
}

// The frames of a media's fit a sentence covers: all (trimmed to its features), or an
// utterance's stretch of its take.
SentenceFit fit_of(SentenceFit fit, const SentenceData& sentence, const std::string& origin) {
  if (sentence.first_frame == 0) {
    trim_to_frames(fit, sentence.frames, origin);
    return fit;
  }
  if (fit.failed.size() < sentence.first_frame + sentence.frames)
    throw InputError(origin, "the video has fewer frames than the utterance " + sentence.name + " needs");
  return piece_of(fit, {sentence.first_frame, sentence.frames});
}

// Frames inside words: labels other than silence (none without labels).
std::vector<bool> speech_frames(const std::vector<FrameLabel>& labels) {
  std::vector<bool> speech(labels.size());
  for (std::size_t k = 0; k < labels.size(); ++k) speech[k] = labels[k].phone != "SIL";
  return speech;
}

}  // namespace

LipScore lips_against_tracks(const std::vector<LipPoints>& track, const SentenceFit& fit,
                             const std::vector<FrameLabel>& labels) {
  if (fit.detected68.size() != track.size() || fit.failed.size() != track.size()) return {};
  std::vector<bool> found(track.size());
  for (std::size_t k = 0; k < track.size(); ++k) found[k] = !fit.failed[k];
  const auto speech = labels.size() == track.size() ? speech_frames(labels) : std::vector<bool>{};
  return compare_lips(track, fit.detected68, speech, found);
}

LipScore fit_lips(const AppearanceModel& aam, const SentenceFit& fit, const std::vector<FrameLabel>& labels) {
  if (!has_mouth(aam.points())) return {};
  const Similarity pose = mean_similarity(fit.poses, fit.failed);
  const auto& set = aam.points().indices;
  std::vector<LipPoints> track(static_cast<std::size_t>(fit.params.rows()), LipPoints::Zero(68, 2));
  for (Eigen::Index k = 0; k < fit.params.rows(); ++k) {
    const Shape placed = pose.apply(aam.shape_of(fit.params.row(k).transpose()));
    for (std::size_t i = 0; i < set.size(); ++i) track[k].row(set[i]) = placed.row(i);
  }
  return lips_against_tracks(track, fit, labels);
}

SentenceScore score(const TalkingHeadModel& model, const SentenceFit& fit, const Eigen::MatrixXd& features,
                    const std::vector<FrameLabel>& labels) {
  const Eigen::MatrixXd truth = model.ground_truth(fit);
  SentenceScore s;
  s.mse = mse(features, truth);
  s.cc_by_param = correlation_by_param(features, truth);
  s.cc = s.cc_by_param.mean();
  if (labels.size() == static_cast<std::size_t>(features.rows())) {
    std::vector<bool> speech = speech_frames(labels);
    s.cc_speech = mean_correlation_over(features, truth, speech);
    speech.flip();
    s.cc_silence = mean_correlation_over(features, truth, speech);
  }
  s.nmse = normalised_mse(features, truth);
  // Lip points of the synthesised shape, placed with the fit's pose and sentence offset.
  const auto& aam = model.aam();
  Eigen::RowVectorXd offset = fit.params.colwise().mean();
  const Eigen::MatrixXd params = model.to_params(features);
  const auto& set = aam.points().indices;
  // For the lip measures, the synthesis is placed with the sentence's mean pose: the fit's
  // pose of each frame follows the jaw (its scale grows as the mouth opens), so placing it
  // frame by frame would lend even a still mouth the real one's opening.
  const Similarity sentence_pose = mean_similarity(fit.poses, fit.failed);
  std::vector<LipPoints> synthesised(static_cast<std::size_t>(params.rows()), LipPoints::Zero(68, 2));
  double sq = 0;
  std::size_t n = 0;
  for (Eigen::Index k = 0; k < params.rows(); ++k) {
    Eigen::VectorXd c = (params.row(k) + offset).transpose();
    const Shape model_frame = aam.shape_of(c);
    const Shape placed = sentence_pose.apply(model_frame);
    for (std::size_t i = 0; i < set.size(); ++i) synthesised[k].row(set[i]) = placed.row(i);
    if (fit.failed[k]) continue;
    const Shape shape = fit.poses[k].apply(model_frame);
    for (std::size_t i = 0; i < set.size(); ++i)
      if (set[i] >= 48) {
        sq += (shape.row(i) - fit.landmarks68[k].row(set[i])).squaredNorm();
        ++n;
      }
  }
  s.lip_rmse_px = n ? std::sqrt(sq / n) : 0.0;
  if (has_mouth(aam.points())) s.lips = lips_against_tracks(synthesised, fit, labels);
  return s;
}

Evaluation evaluate(const std::vector<const TalkingHeadModel*>& models, const std::vector<SentenceData>& test,
                    const std::vector<std::filesystem::path>& media, std::vector<std::string> methods,
                    const SynthesisOptions& base, const Cache& cache) {
  // Ground truth per model (each has its own AAM), each media file fitted once.
  std::vector<std::filesystem::path> unique;
  std::map<std::filesystem::path, std::size_t> at;
  for (const auto& m : media)
    if (at.emplace(m, unique.size()).second) unique.push_back(m);
  std::vector<std::vector<SentenceFit>> fits;
  for (const auto* m : models) {
    const std::vector<SentenceFit> whole = fit_sentences(m->aam(), unique, cache);
    fits.emplace_back();
    for (std::size_t i = 0; i < test.size(); ++i)
      fits.back().push_back(fit_of(whole[at.at(media[i])], test[i], media[i].string()));
  }
  return evaluate(models, test, media, std::move(methods), base, fits);
}

Evaluation evaluate(const std::vector<const TalkingHeadModel*>& models, const std::vector<SentenceData>& test,
                    const std::vector<std::filesystem::path>& media, std::vector<std::string> methods,
                    const SynthesisOptions& base, const std::vector<std::vector<SentenceFit>>& fits) {
  struct Chosen {
    std::string name;
    const TalkingHeadModel* model;
    std::size_t model_index;
  };
  std::vector<Chosen> chosen;
  if (methods.empty())
    for (const auto* m : models)
      for (const auto& name : m->methods()) methods.push_back(name);
  for (const auto& name : methods) {
    bool found = false;
    for (std::size_t i = 0; i < models.size() && !found; ++i)
      if (const Method* m = models[i]->find_method(name)) {  // a name or an alias
        chosen.push_back({m->name(), models[i], i});
        found = true;
      }
    if (!found) throw InputError(name, "no given model provides this method");
  }
  // A method offered by several models is evaluated once, with the first model's.
  std::vector<Chosen> unique;
  for (auto& m : chosen) {
    bool dup = false;
    for (auto& u : unique) dup |= u.name == m.name;
    if (!dup) unique.push_back(m);
  }
  chosen = unique;
  if (fits.size() != models.size()) throw std::invalid_argument("evaluate: one set of fits per model is needed");
  for (const auto& f : fits) {
    if (f.size() != test.size()) throw std::invalid_argument("evaluate: one fit per sentence is needed");
    for (std::size_t i = 0; i < test.size(); ++i)
      if (f[i].failed.size() != test[i].frames) throw std::invalid_argument("evaluate: a fit of other frames");
  }
  std::vector<std::vector<SentenceScore>> scores(chosen.size(), std::vector<SentenceScore>(test.size()));
  std::vector<std::vector<double>> seconds(chosen.size(), std::vector<double>(test.size()));
  std::vector<std::exception_ptr> errors(chosen.size() * test.size());
  Progress progress("synthesis", chosen.size() * test.size());
  SerialBlas serial;
#pragma omp parallel for collapse(2) schedule(dynamic)
  for (std::size_t j = 0; j < chosen.size(); ++j)
    for (std::size_t i = 0; i < test.size(); ++i) {
      try {
        const auto t0 = std::chrono::steady_clock::now();
        const auto& model = *chosen[j].model;
        const Eigen::MatrixXd features = model.animate(chosen[j].name, test[i].audio, test[i].labels, base).features;
        seconds[j][i] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        scores[j][i] = score(model, fits[chosen[j].model_index][i], features, test[i].labels);
      } catch (...) {  // nothing may leave the parallel region
        errors[j * test.size() + i] =
            std::make_exception_ptr(item_error(media[i].string(), "synthesis by " + chosen[j].name));
      }
      progress.tick();
    }
  for (std::size_t e = 0; e < errors.size(); ++e)
    if (errors[e]) {
      try {
        std::rethrow_exception(errors[e]);
      } catch (const InputError& x) {
        throw InputError(media[e % test.size()].string(), x.problem());
      }
    }
  std::vector<std::string> names;
  for (const auto& c : chosen) names.push_back(c.name);
  return summarise_evaluation(names, std::move(scores), std::move(seconds));
}

Evaluation summarise_evaluation(const std::vector<std::string>& names, std::vector<std::vector<SentenceScore>> scores,
                                std::vector<std::vector<double>> seconds) {
  Evaluation e;
  e.sentences = scores.empty() ? 0 : scores.front().size();
  for (std::size_t j = 0; j < names.size(); ++j) {
    e.methods.push_back(summarise(names[j], scores[j]));
    for (double s : seconds[j]) e.methods.back().synthesis_seconds += s;
  }
  e.scores = std::move(scores);
  e.seconds = std::move(seconds);
  return e;
}

std::vector<MethodScore> score_methods(const TalkingHeadModel& model, const std::vector<SentenceData>& aligned,
                                       const std::vector<SentenceData>& recognised,
                                       const std::vector<std::filesystem::path>& media, const Cache& cache) {
  std::vector<MethodScore> out;
  auto add = [&](const std::vector<SentenceData>& data, LabelOrigin origin) {
    if (data.empty()) return;
    for (const auto& m : evaluate({&model}, data, media, {}, SynthesisOptions{}, cache).methods)
      out.push_back({m.name, origin, m.acc, m.amse, m.sentences, m.lips});
  };
  add(aligned, LabelOrigin::aligned);
  add(recognised, LabelOrigin::recognised);
  return out;
}

}  // namespace talkhead
