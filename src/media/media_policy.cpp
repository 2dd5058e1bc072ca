#include "media/media_policy.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "core/frame_rate.hpp"

namespace talkhead {

double length_tolerance_seconds(double longer_seconds) { return std::max(2.0, 0.02 * longer_seconds); }

std::string seconds_text(double seconds) { return fmt::format("{:.2f} s", seconds); }

std::size_t reconcile_frames(const MediaSource& source, std::size_t video_frames, double audio_seconds, double fps) {
  const double video_seconds = static_cast<double>(video_frames) / fps;
  const double apart = std::abs(video_seconds - audio_seconds);
  const double agree = kAgreeingFrames / kFrameRate + 1e-9;  // 80 ms, whatever `fps` counts
  if (audio_seconds + agree >= video_seconds && audio_seconds <= video_seconds + agree) return video_frames;
  const double tolerance = length_tolerance_seconds(std::max(video_seconds, audio_seconds));
  const std::string lengths =
      "audio (" + seconds_text(audio_seconds) + ") and video (" + seconds_text(video_seconds) + ") differ by " +
      seconds_text(apart);
  if (apart > tolerance)
    throw InputError(source.name(), lengths + ", more than the " + seconds_text(tolerance) +
                                        " allowed (max(2 s, 2 %) of the longer)");
  const std::size_t frames =
      audio_seconds >= video_seconds
          ? video_frames
          : std::min(video_frames, static_cast<std::size_t>(std::ceil(audio_seconds * fps - 1e-9)));
  source.warn(lengths + ": both trimmed to their overlap of " + std::to_string(frames) + " frames");
  return frames;
}

void check_against_header(const MediaSource& source, const std::string& kind, double decoded_seconds,
                          double header_seconds) {
  if (!(header_seconds > 0) || decoded_seconds + kAgreeingFrames / kFrameRate >= header_seconds) return;
  const double tolerance = length_tolerance_seconds(header_seconds);
  const std::string what = "the " + kind + " ends at " + seconds_text(decoded_seconds) + " although its header states " +
                           seconds_text(header_seconds);
  if (header_seconds - decoded_seconds > tolerance) throw InputError(source.name(), what + ": a truncated file");
  source.warn(what + ": read to where it ends");
}

std::size_t audio_reservation(double claimed_seconds, double max_seconds, std::size_t bytes, int rate) {
  const double claimed = std::min(claimed_seconds, max_seconds);
  if (!(claimed > 0) || bytes == 0) return 0;
  return static_cast<std::size_t>(std::min(claimed * rate * 1.01 + 4096, 8.0 * static_cast<double>(bytes)));
}

InputError too_long(const MediaSource& source) {
  return InputError(source.name(), "is longer than the " + seconds_text(source.max_seconds()) +
                                       " a medium may last (--max-media-seconds)");
}

}  // namespace talkhead
