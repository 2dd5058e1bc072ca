#include "pipeline/media_tools.hpp"

#include <algorithm>
#include <optional>

#include "core/error.hpp"
#include "core/frame_rate.hpp"
#include "face/landmarks.hpp"
#include "media/media.hpp"
#include "render/render.hpp"

namespace talkhead {

MediaLabels label_media(const MediaSource& media, const LabelSource& source,
                        const LabelerOptions& options, bool per_frame) {
  AudioReader audio(media, 16000);  // a piece at a time: an hour of speech is 230 MB of samples
  Labeler labeler(options);
  MediaLabels out;
  out.phones = labeler.label(audio, source, media.name());
  out.seconds = audio.skip_to_end();
  if (per_frame) out.frames = frame_labels(out.phones, media_frame_count(media, out.seconds));
  return out;
}

std::vector<RgbImage> render_on_media(const AppearanceModel& aam, const Eigen::MatrixXd& params,
                                      std::vector<Similarity> poses, const std::filesystem::path& background) {
  Video bg = decode_video(background, {kFrameRate, true});
  if (bg.frames.empty()) throw InputError(background.string(), "no video frames for a background");
  const RgbImage& frame = bg.frames.front().image;
  if (poses.empty()) {
    LandmarkDetector detector;
    auto marks = detector.detect(frame);
    if (!marks) throw InputError(background.string(), "no face in the first frame to place the rendering");
    poses.push_back(aam.project(frame, aam.points().select(*marks)).pose);
  }
  return render_faces(aam, params, poses, frame);
}

void write_video(const std::filesystem::path& out, const std::vector<RgbImage>& frames,
                 const std::filesystem::path& audio_media) {
  std::optional<Audio> audio;
  if (!audio_media.empty()) audio = decode_audio(audio_media, 16000);
  write_mp4(out, frames, kFrameRate, audio ? &*audio : nullptr);
}

}  // namespace talkhead
