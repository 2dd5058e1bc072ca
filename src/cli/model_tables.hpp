// The tables train, methods, eval and demo print: the stored validation scores and Table 1.
#pragma once
#include <ostream>
#include <string>

#include <talkhead/talkhead.hpp>

namespace talkhead::cli {

// The model's stored validation ACC per method and label kind, and the defaults they choose.
void print_method_scores(std::ostream& out, const TalkingHeadModel& model);

// "6.2 minutes of speech in 12.5 minutes; 33 of 39 phones, 12 of 12 visemes (never spoken:
// ER NG ...)": what train and corpus info --speech say of the data.
std::string coverage_line(const DataCoverage& c);

// The Table 1 text table.
void print_evaluation(const Evaluation& e, bool recognised);

}  // namespace talkhead::cli
