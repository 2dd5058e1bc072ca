#include "pipeline/training.hpp"

#include <chrono>
#include <stdexcept>

#include "eval/evaluate.hpp"

namespace talkhead {

TalkingHeadModel train_model(const PreparedSplit& train, const TrainOptions& options, const Cache& cache,
                             TrainReport* report, const PreparedSplit& validation, const PreparedSplit& recognised) {
  if (!recognised.sentences.empty() && recognised.media != validation.media)
    throw std::invalid_argument("train_model: validation and recognised sentences differ");
  TalkingHeadModel model =
      TalkingHeadModel::train(train.sentences, train.media, options, cache, report, validation.sentences, validation.media);
  if (validation.sentences.empty()) return model;
  const auto t0 = std::chrono::steady_clock::now();
  model.set_method_scores(score_methods(model, validation.sentences, recognised.sentences, validation.media, cache));
  if (report) {
    report->scoring_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    report->seconds += report->scoring_seconds;
  }
  return model;
}

}  // namespace talkhead
