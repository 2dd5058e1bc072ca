// Many lines of dialogue with one model: a batch list, and its lines run in parallel, one per
// thread, with every failure kept for its line.
//
// Contract: read_batch() throws InputError naming the list (and its line) for an unreadable
// file, a line without a media path, two lines of one output name, or no lines; a line's
// media is not opened here. run_batch() calls `work` once per line, in parallel (OpenMP, as
// many lines at once as threads), and returns per line the error it threw, or empty: an
// InputError's text, or "MEDIA: out of memory while animating it"; any other exception (a
// bug, Cancelled) stops the batch and is rethrown once every line running has ended.
#pragma once
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/shard.hpp"
#include "phonetics/labeler.hpp"

namespace talkhead {

struct BatchLine {
  std::filesystem::path media;
  LabelSource labels;  // the transcript; else a .lab, .TextGrid or .align beside the media; else recognition
  std::string name;    // the media's file name without its extension: its output directory
};

// LIST: one line per utterance, `MEDIA<TAB>TRANSCRIPT` or `MEDIA` alone; relative media paths
// are taken from the list's directory; empty lines and lines starting with # are skipped.
std::vector<BatchLine> read_batch(const std::filesystem::path& list);

// The lines whose name `shard` holds, in the list's order (may be none).
std::vector<BatchLine> lines_of_shard(std::vector<BatchLine> lines, const Shard& shard);

std::vector<std::string> run_batch(const std::vector<BatchLine>& lines,
                                   const std::function<void(const BatchLine&)>& work);

}  // namespace talkhead
