#include "frontend/utterances.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

#include "core/text.hpp"

namespace talkhead {
namespace {

template <typename T>
std::vector<T> slice(const std::vector<T>& v, const UtteranceSpan& s) {
  return std::vector<T>(v.begin() + static_cast<std::ptrdiff_t>(s.first),
                        v.begin() + static_cast<std::ptrdiff_t>(s.first + s.frames));
}

SentenceData piece_of(const SentenceData& d, const UtteranceSpan& s) {
  SentenceData out;
  out.name = fmt::format("{}@{:06d}", d.name, s.first);
  out.frames = s.frames;
  out.audio = d.audio.middleRows(static_cast<Eigen::Index>(s.first), static_cast<Eigen::Index>(s.frames));
  for (const auto& w : d.other_voices)
    out.other_voices.push_back(w.middleRows(static_cast<Eigen::Index>(s.first), static_cast<Eigen::Index>(s.frames)));
  out.labels = slice(d.labels, s);
  out.label_source = d.label_source;
  out.seconds = d.frames ? d.seconds * static_cast<double>(s.frames) / static_cast<double>(d.frames) : 0.0;
  out.first_frame = d.first_frame + s.first;
  return out;
}

}  // namespace

SentenceFit piece_of(const SentenceFit& f, const UtteranceSpan& s) {
  if (s.first + s.frames > f.failed.size() || static_cast<std::size_t>(f.params.rows()) != f.failed.size())
    throw std::invalid_argument("piece_of: the span is past the fit's frames");
  SentenceFit out = f;  // the sentence-level figures (fit error, PSNR, detections) stay
  out.params = f.params.middleRows(static_cast<Eigen::Index>(s.first), static_cast<Eigen::Index>(s.frames));
  out.poses = slice(f.poses, s);
  out.landmarks68 = slice(f.landmarks68, s);
  out.detected68 = f.detected68.empty() ? f.detected68 : slice(f.detected68, s);
  out.failed = slice(f.failed, s);
  return out;
}

namespace {

std::vector<std::string> names_of(const PreparedSplit& split) {
  std::vector<std::string> names;
  for (const auto& s : split.sentences) names.push_back(s.name);
  return names;
}

}  // namespace

std::vector<UtteranceSpan> utterance_spans(const std::vector<FrameLabel>& labels, const std::vector<double>& jumps) {
  const std::size_t n = labels.size();
  if (n == 0) return {};
  if (n <= kWholeUtteranceFrames) return {{0, n}};
  const bool jumps_known = jumps.size() == n;
  std::vector<std::size_t> cuts;  // frames where an utterance starts, after the first
  std::size_t start = 0;
  for (std::size_t k = 0; k < n;) {
    if (labels[k].phone != "SIL") {
      ++k;
      continue;
    }
    std::size_t end = k;
    while (end < n && labels[end].phone == "SIL") ++end;
    std::size_t cut = k + (end - k) / 2;
    if (jumps_known) {  // a jump cut inside the pause, if there is one, keeping silence either side
      std::size_t best = k + 1;
      for (std::size_t j = k + 1; j < end; ++j)
        if (jumps[j] > jumps[best]) best = j;
      if (best < end && jumps[best] >= kJumpCutShare) cut = best;
    }
    if (end - k >= kMinPauseFrames && k > 0 && end < n && cut - start >= kMinUtteranceFrames &&
        n - cut >= kMinUtteranceFrames) {
      cuts.push_back(cut);
      start = cut;
    }
    k = end;
  }
  std::vector<UtteranceSpan> out;
  std::size_t first = 0;
  for (std::size_t c : cuts) {
    out.push_back({first, c - first});
    first = c;
  }
  out.push_back({first, n - first});
  return out;
}

std::vector<double> face_jumps(const SentenceFit& fit) {
  const auto& points = fit.detected68.empty() ? fit.landmarks68 : fit.detected68;
  std::vector<double> out(points.size(), 0.0);
  for (std::size_t k = 1; k < points.size(); ++k) {
    if (fit.failed.size() == points.size() && (fit.failed[k] || fit.failed[k - 1])) continue;
    const Shape& p = points[k];
    if (p.rows() == 0 || points[k - 1].rows() != p.rows()) continue;
    const double size = std::sqrt((p.rowwise() - p.colwise().mean()).rowwise().squaredNorm().mean());
    if (size <= 0) continue;
    out[k] = (p - points[k - 1]).rowwise().norm().mean() / size;
  }
  return out;
}

UtteranceCuts utterance_cuts(const PreparedSplit& split, const std::vector<SentenceFit>* fits) {
  if (fits && fits->size() != split.sentences.size())
    throw std::invalid_argument("utterance_cuts: one fit per sentence is needed");
  UtteranceCuts out;
  for (std::size_t i = 0; i < split.sentences.size(); ++i) {
    const SentenceData& d = split.sentences[i];
    out[d.name] = utterance_spans(d.labels, fits ? face_jumps((*fits)[i]) : std::vector<double>{});
  }
  return out;
}

std::size_t utterance_count(const std::vector<SentenceData>& sentences) {
  std::size_t n = 0;
  for (const auto& s : sentences)
    for (const auto& span : utterance_spans(s.labels)) n += !has_unmatched_speech(s.labels, span);
  return n;
}

bool has_unmatched_speech(const std::vector<FrameLabel>& labels, const UtteranceSpan& s) {
  const auto first = labels.begin() + static_cast<std::ptrdiff_t>(std::min(s.first, labels.size()));
  const auto last = labels.begin() + static_cast<std::ptrdiff_t>(std::min(s.first + s.frames, labels.size()));
  return std::any_of(first, last, [](const FrameLabel& l) { return l.word == kUnmatchedWord; });
}

void cut_into_utterances(PreparedSplit& split, std::vector<SentenceFit>* fits, const UtteranceCuts* cuts) {
  const UtteranceCuts own = cuts ? UtteranceCuts{} : utterance_cuts(split, fits);
  if (!cuts) cuts = &own;
  if (fits && fits->size() != split.sentences.size())
    throw std::invalid_argument("cut_into_utterances: one fit per sentence is needed");
  PreparedSplit out;
  out.skipped = split.skipped;
  std::vector<SentenceFit> cut_fits;
  for (std::size_t i = 0; i < split.sentences.size(); ++i) {
    const SentenceData& d = split.sentences[i];
    const std::size_t n = d.labels.size();
    if (static_cast<std::size_t>(d.audio.rows()) != n)
      throw std::invalid_argument("cut_into_utterances: features and labels differ in length");
    if (fits) {
      const SentenceFit& f = (*fits)[i];
      if (static_cast<std::size_t>(f.params.rows()) != n || f.poses.size() != n || f.landmarks68.size() != n ||
          f.failed.size() != n || (!f.detected68.empty() && f.detected68.size() != n))
        throw std::invalid_argument("cut_into_utterances: a fit of another length than its labels");
    }
    std::vector<UtteranceSpan> spans;
    if (const auto it = cuts->find(d.name); it != cuts->end()) {
      const auto& c = it->second;
      if (!c.empty() && c.back().first + c.back().frames == n) spans = c;
    }  // else: not among the cuts (or of another length), left out
    for (const auto& s : spans) {
      if (has_unmatched_speech(d.labels, s)) continue;
      out.sentences.push_back(spans.size() == 1 ? d : piece_of(d, s));
      out.media.push_back(split.media[i]);
      if (i < split.positions.size()) out.positions.push_back(split.positions[i]);
      if (fits) cut_fits.push_back(spans.size() == 1 ? (*fits)[i] : piece_of((*fits)[i], s));
    }
  }
  split = std::move(out);
  if (fits) *fits = std::move(cut_fits);
}

std::vector<std::size_t> held_out_indices(const std::vector<std::string>& names, std::uint64_t seed) {
  if (names.size() < kMinSentencesToHoldOut) return {};
  const auto count = std::max<std::size_t>(2, static_cast<std::size_t>(std::lround(kHeldOutShare * names.size())));
  std::vector<std::pair<std::uint64_t, std::size_t>> order;
  for (std::size_t i = 0; i < names.size(); ++i) order.emplace_back(fnv1a64(std::to_string(seed) + "|" + names[i]), i);
  std::sort(order.begin(), order.end());
  std::vector<std::size_t> out;
  for (std::size_t k = 0; k < count; ++k) out.push_back(order[k].second);
  std::sort(out.begin(), out.end());
  return out;
}

PreparedSplit hold_out_utterances(PreparedSplit& split, std::vector<SentenceFit>* fits,
                                  std::vector<SentenceFit>* held_fits, std::uint64_t seed) {
  if (fits && fits->size() != split.sentences.size())
    throw std::invalid_argument("hold_out_utterances: one fit per utterance is needed");
  const std::vector<std::size_t> held = held_out_indices(names_of(split), seed);
  PreparedSplit out, kept;
  out.skipped = kept.skipped = split.skipped;
  std::vector<SentenceFit> kept_fits;
  for (std::size_t i = 0, h = 0; i < split.sentences.size(); ++i) {
    const bool is_held = h < held.size() && held[h] == i;
    h += is_held;
    PreparedSplit& to = is_held ? out : kept;
    to.sentences.push_back(std::move(split.sentences[i]));
    to.media.push_back(split.media[i]);
    if (i < split.positions.size()) to.positions.push_back(split.positions[i]);
    if (fits) (is_held ? *held_fits : kept_fits).push_back(std::move((*fits)[i]));
  }
  split = std::move(kept);
  if (fits) *fits = std::move(kept_fits);
  return out;
}

}  // namespace talkhead
