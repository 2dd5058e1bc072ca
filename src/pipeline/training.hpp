// Training as a user runs it: the talking head with its baselines and networks, then every
// method scored on the validation sentences with their aligned phones and with phones
// recognised from their audio, stored in the model for synthesis to choose by (issue 15).
//
// Contract: as TalkingHeadModel::train; `validation` and `recognised` hold the same sentences
// (recognised may be empty: no recognised-label scores); without validation sentences the
// model holds no scores and synthesis defaults to the paper's method.
#pragma once
#include "model/talking_head.hpp"
#include "pipeline/prepared_split.hpp"

namespace talkhead {

TalkingHeadModel train_model(const PreparedSplit& train, const TrainOptions& options, const Cache& cache,
                             TrainReport* report = nullptr, const PreparedSplit& validation = {},
                             const PreparedSplit& recognised = {});

}  // namespace talkhead
