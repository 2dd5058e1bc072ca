#include "corpus/inspect.hpp"

#include <exception>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "corpus/labels.hpp"
#include "media/media.hpp"
#include "media/media_policy.hpp"
#include "core/frame_rate.hpp"

namespace talkhead {
namespace {

void check_end(const Segments& segs, double duration, const std::string& file) {
  if (!segs.empty() && segs.back().end > duration + kLabelOverrunTolerance)
    throw InputError(file, "labels end at " + std::to_string(segs.back().end) + " s, past the end of the media (" +
                               std::to_string(duration) + " s)");
}

}  // namespace

SentenceReport inspect_sentence(const SentenceFiles& s) {
  SentenceReport r;
  r.name = s.name;
  try {
    try {
      Video v = decode_video(s.media, {kFrameRate, false});
      r.has_video = true;
      r.frames = v.frames.size();
      r.fps = v.fps;
      r.duration = v.duration();
    } catch (const InputError& e) {
      if (e.problem().find("no decodable video") == std::string::npos) throw;
    }
    const MediaSource media(s.media);
    r.has_audio = has_audio_stream(media);
    if (!r.has_audio)
      throw InputError(media.name(), r.has_video ? "has no decodable audio stream" : "has neither audio nor video");
    const double audio_seconds = decode_audio(media).duration();
    if (r.has_video) {
      r.frames = reconcile_frames(media, r.frames, audio_seconds, kFrameRate);  // as training will
      r.duration = static_cast<double>(r.frames) / kFrameRate;
    } else {
      r.duration = audio_seconds;
    }
    if (s.align) { check_end(read_grid_align(*s.align), r.duration, s.align->string()); r.label_kinds.push_back("align"); }
    if (s.lab) { check_end(read_htk_lab(*s.lab), r.duration, s.lab->string()); r.label_kinds.push_back("lab"); }
    if (s.textgrid) {
      TextGrid g = read_textgrid(*s.textgrid);
      for (auto& t : g.tiers) check_end(t.intervals, r.duration, s.textgrid->string());
      r.label_kinds.push_back("textgrid");
    }
    if (s.transcript) { read_transcript(*s.transcript); r.label_kinds.push_back("transcript"); }
  } catch (const InputError& e) {
    r.problem = e.what();
  }
  return r;
}

std::vector<SentenceReport> inspect_corpus(const std::vector<SentenceFiles>& sentences) {
  std::vector<SentenceReport> out(sentences.size());
  std::vector<std::exception_ptr> errors(sentences.size());
  Progress progress("inspecting", sentences.size());
#pragma omp parallel for schedule(dynamic)
  for (std::size_t i = 0; i < sentences.size(); ++i) {
    try {
      out[i] = inspect_sentence(sentences[i]);
    } catch (...) {  // nothing may leave the parallel region
      errors[i] = std::make_exception_ptr(item_error(sentences[i].media.string(), "inspecting it"));
    }
    progress.tick();
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  return out;
}

}  // namespace talkhead
