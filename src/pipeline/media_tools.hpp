// One-call media work for the tools around the main path: labelling a media file, and drawing
// AAM parameters onto a recording's frame as a video. The CLI's `label` and `aam render`
// are clients of these.
//
// Contract: InputError naming the file for unreadable media, no video frames, or no face to
// place a rendering; outputs are written atomically.
#pragma once
#include <filesystem>
#include <vector>

#include "face/aam.hpp"
#include "phonetics/labeler.hpp"

namespace talkhead {

struct MediaLabels {
  PhoneAlignment phones;             // segments in seconds
  std::vector<FrameLabel> frames;    // one per video frame (media_frame_count), when asked
  double seconds = 0;                // the audio's duration
};

MediaLabels label_media(const MediaSource& media, const LabelSource& source,
                        const LabelerOptions& options = {}, bool per_frame = false);

// Frames of `params` (rows) drawn on the first video frame of `background`: at poses[k] (one
// per row, or one for all), or with `poses` empty at the pose of the face found in that frame.
std::vector<RgbImage> render_on_media(const AppearanceModel& aam, const Eigen::MatrixXd& params,
                                      std::vector<Similarity> poses, const std::filesystem::path& background);

// An MP4 of `frames` at the frame rate, with the audio of `audio_media` (none when empty).
void write_video(const std::filesystem::path& out, const std::vector<RgbImage>& frames,
                 const std::filesystem::path& audio_media = {});

}  // namespace talkhead
