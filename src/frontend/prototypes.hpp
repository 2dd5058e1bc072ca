// Which frames the appearance model is built from (the paper's prototypes: frames of every
// phone class, marked up automatically).
//
// Contract: draw_prototype_candidates is deterministic for a seed and independent of the
// thread count. cover_mouth_shapes is deterministic (ties go to the earlier candidate): it
// keeps at most `keep[g]` candidates of each group g, every one of them if the group has no
// more, and never a candidate without a shape.
#pragma once
#include <cstdint>
#include <optional>
#include <vector>

#include "face/landmarks.hpp"
#include "frontend/frontend.hpp"

namespace talkhead {

struct FrameRef {
  std::size_t sentence = 0;  // index into the sentence list
  std::size_t frame = 0;
  bool operator==(const FrameRef&) const = default;
};

struct PrototypeOptions {
  int per_phone = 4;        // prototypes per phone class
  int silence = 4;          // prototypes of silence
  std::uint64_t seed = 1;
  int unlabelled = 184;     // prototypes when there are no labels
  // Candidate frames drawn at random per prototype; the prototypes are the candidates that
  // cover the mouth's shapes best (cover_mouth_shapes). 1: the plain random draw. Why: 136
  // random frames are a thin sample of a face; a take and the same frames as sentence files
  // drew AAMs 0.04 of ACC apart by the draw's luck alone.
  int candidates = 3;
  // Throws InputError("options", ...) unless per_phone >= 1, silence >= 0, unlabelled >= 3,
  // 1 <= candidates <= 20.
  void validate() const;
};

// One class of frames (a phone, silence, or every frame when there are no labels): candidate
// frames in draw order, and how many of them become prototypes.
struct PrototypeGroup {
  std::string phone;  // empty when unlabelled
  std::vector<FrameRef> candidates;
  std::size_t keep = 0;
};

// Per phone seen in the labels, `per_phone` prototypes (`silence` for SIL) from `candidates`
// times as many frames drawn at random (fewer if the phone has fewer frames); with no labels
// at all, `unlabelled` from every frame.
std::vector<PrototypeGroup> draw_prototype_candidates(const std::vector<SentenceData>& sentences,
                                                      const PrototypeOptions& options);

// Greedy cover of the mouth's shapes: each step keeps the candidate, of a group with room
// left, that most lowers the summed distance of all candidates (every group's) to their nearest
// kept one, distances capped at the median distance to the mean mouth (a candidate nearer to
// no kept one than that is uncovered). So like frames are represented once and the next kept
// frame goes where mouths are not yet covered; a lone odd frame (a failed markup) is kept
// only when its group has nothing better. A mouth is points 48-67 and the jaw's 4-12 after
// the whole face's similarity pose is removed (generalised Procrustes over the candidates' 68
// points): head pose does not count, nor eyes and brows. shapes[i]: 68 points, or none (no
// face); group[i] < keep.size(). Returns the indices kept, ascending.
std::vector<std::size_t> cover_mouth_shapes(const std::vector<std::optional<Shape>>& shapes,
                                            const std::vector<std::size_t>& group,
                                            const std::vector<std::size_t>& keep);

}  // namespace talkhead
