// A corpus split prepared for training or evaluation: the sentences a split file names, their
// features and per-frame labels (cached), and their media files in the same order.
//
// Contract: throws InputError naming the corpus or split for a missing corpus, an unknown
// sentence or an empty selection; a sentence that cannot be read throws its InputError unless
// skip_bad, which leaves it out and lists it in `skipped`.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "core/shard.hpp"
#include "frontend/frontend.hpp"

namespace talkhead {

// `split` empty: every sentence of the corpus. `recognise`: label every sentence by phone
// recognition, ignoring its label files. `shard`: only the sentences whose name it holds (a
// shard may be empty; the whole split may not).
PreparedSplit prepare_split(const std::filesystem::path& corpus, const std::filesystem::path& split,
                            const FrontEndOptions& options, const Cache& cache, bool skip_bad = false,
                            bool recognise = false, const Shard& shard = {});

}  // namespace talkhead
