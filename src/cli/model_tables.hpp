// The tables train, methods, eval and demo print: the stored validation scores and Table 1.
#pragma once
#include <ostream>

#include <talkhead/talkhead.hpp>

namespace talkhead::cli {

// The model's stored validation ACC per method and label kind, and the defaults they choose.
void print_method_scores(std::ostream& out, const TalkingHeadModel& model);

// The Table 1 text table.
void print_evaluation(const Evaluation& e, bool recognised);

}  // namespace talkhead::cli
