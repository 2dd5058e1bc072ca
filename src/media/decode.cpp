// Video decoding (libavformat/libavcodec, libswscale) under the media policy's bounds: frame
// times checked as they arrive, frame sizes and the memory of the decoded frames capped.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>

#include "core/error.hpp"
#include "media/ffmpeg_util.hpp"
#include "media/media.hpp"
#include "media/media_policy.hpp"

namespace talkhead {
using namespace ffmpeg;

namespace {

// Sends one packet (or nullptr to flush) and hands every decoded frame to `sink`.
template <typename Sink>
void decode_packet(AVCodecContext* dec, AVPacket* pkt, AVFrame* frame, const std::string& path, Sink&& sink) {
  int err = ffmpeg::lib().avcodec_send_packet(dec, pkt);
  if (err < 0 && err != AVERROR_EOF && err != AVERROR(EAGAIN))
    throw InputError(path, "corrupt stream (" + error_text(err) + ")");
  while (true) {
    err = ffmpeg::lib().avcodec_receive_frame(dec, frame);
    if (err == AVERROR(EAGAIN) || err == AVERROR_EOF) return;
    if (err < 0) throw InputError(path, "corrupt stream (" + error_text(err) + ")");
    sink(frame);
    ffmpeg::lib().av_frame_unref(frame);
  }
}

// Reads all packets of one stream through the decoder, then flushes it.
template <typename Sink>
void for_each_frame(AVFormatContext* fmt, AVCodecContext* dec, int stream, const std::string& path, Sink&& sink) {
  PacketPtr pkt(ffmpeg::lib().av_packet_alloc());
  FramePtr frame(ffmpeg::lib().av_frame_alloc());
  int err;
  while ((err = ffmpeg::lib().av_read_frame(fmt, pkt.get())) >= 0) {
    if (pkt->stream_index == stream) decode_packet(dec, pkt.get(), frame.get(), path, sink);
    ffmpeg::lib().av_packet_unref(pkt.get());
  }
  if (err != AVERROR_EOF) throw InputError(path, "truncated or corrupt file (" + error_text(err) + ")");
  decode_packet(dec, nullptr, frame.get(), path, sink);
}

bool has_stream(const MediaSource& source, AVMediaType type) {
  FormatPtr fmt = open_input(source);
  return ffmpeg::lib().av_find_best_stream(fmt.get(), type, -1, -1, nullptr, 0) >= 0;
}

// The stream's frame rate, or `fallback` when the container states none that makes sense.
double stream_rate(const AVStream* st, double fallback) {
  for (AVRational r : {st->r_frame_rate, st->avg_frame_rate}) {
    if (r.num <= 0 || r.den <= 0) continue;
    const double fps = av_q2d(r);
    if (std::isfinite(fps) && fps >= 1 && fps <= 1000) return fps;
  }
  return fallback;
}

struct DecodedFrame {
  double time;
  RgbImage image;
};

// Frame times as they arrive: finite, increasing, without jumps beyond the policy's bound,
// within the source's maximum duration. Out-of-order or repeated times are dropped (counted).
class FrameClock {
 public:
  FrameClock(const MediaSource& source, double source_fps) : source_(source), step_(1.0 / source_fps) {}
  // The time of a frame stamped `stamp` (NaN when it has none), or nullopt to drop it.
  std::optional<double> next(double stamp) {
    const double t = std::isfinite(stamp) ? stamp : (count_ ? last_ + step_ : 0.0);
    if (count_ && t <= last_ + 1e-9 * step_) {
      ++dropped_;
      return std::nullopt;
    }
    if (count_ && t - last_ > kMaxTimestampJumpSeconds)
      throw InputError(source_.name(), "video timestamps jump by " + seconds_text(t - last_) + " after frame " +
                                           std::to_string(count_) + " (more than " +
                                           seconds_text(kMaxTimestampJumpSeconds) + "): a corrupt or spliced file");
    if (count_ && t - first_ > source_.max_seconds()) throw too_long(source_);
    if (!count_) first_ = t;
    last_ = t;
    ++count_;
    return t;
  }
  std::size_t dropped() const { return dropped_; }

 private:
  const MediaSource& source_;
  double step_;
  double first_ = 0, last_ = 0;
  std::size_t count_ = 0, dropped_ = 0;
};

bool regular(const std::vector<double>& times, double source_fps) {
  for (std::size_t i = 1; i < times.size(); ++i)
    if (std::abs((times[i] - times[i - 1]) * source_fps - 1.0) > 0.5) return false;
  return true;
}

// Chooses which source frames make the output sequence at target_fps.
std::vector<std::size_t> select_frames(const std::vector<double>& times, double source_fps, double target_fps) {
  std::vector<std::size_t> keep;
  if (times.empty()) return keep;
  const bool even = regular(times, source_fps);
  if (even && std::abs(source_fps - 2.0 * target_fps) < 0.01 * target_fps) {
    for (std::size_t i = 0; i < times.size(); i += 2) keep.push_back(i);
    return keep;
  }
  if (even && std::abs(source_fps - target_fps) < 0.01 * target_fps) {
    for (std::size_t i = 0; i < times.size(); ++i) keep.push_back(i);
    return keep;
  }
  // Nearest in time; times increase and no gap exceeds the policy's jump, so this is bounded.
  const double t0 = times.front();
  const double span = times.back() - t0 + 1.0 / source_fps;
  const auto n = static_cast<std::size_t>(std::max(1LL, std::llround(span * target_fps)));
  std::size_t j = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = t0 + k / target_fps;
    while (j + 1 < times.size() && std::abs(times[j + 1] - t) <= std::abs(times[j] - t)) ++j;
    keep.push_back(j);
  }
  return keep;
}

// Converts a decoded frame to packed RGB.
class RgbConverter {
 public:
  explicit RgbConverter(const std::string& name) : name_(name) {}
  RgbImage operator()(const AVFrame* f) {
    // swscale's SIMD paths write past a tightly packed row, so convert into a padded frame
    // and copy the rows out.
    if (!rgb_ || rgb_->width != f->width || rgb_->height != f->height) {
      rgb_.reset(ffmpeg::lib().av_frame_alloc());
      rgb_->format = AV_PIX_FMT_RGB24;
      rgb_->width = f->width;
      rgb_->height = f->height;
      if (ffmpeg::lib().av_frame_get_buffer(rgb_.get(), 64) < 0) throw InputError(name_, "out of memory");
    }
    sws_.reset(ffmpeg::lib().sws_getCachedContext(sws_.release(), f->width, f->height,
                                                  static_cast<AVPixelFormat>(f->format), f->width, f->height,
                                                  AV_PIX_FMT_RGB24, SWS_BILINEAR, nullptr, nullptr, nullptr));
    if (!sws_) throw InputError(name_, "unsupported pixel format");
    ffmpeg::lib().sws_scale(sws_.get(), f->data, f->linesize, 0, f->height, rgb_->data, rgb_->linesize);
    RgbImage out;
    out.width = f->width;
    out.height = f->height;
    out.data.resize(static_cast<std::size_t>(f->width) * f->height * 3);
    for (int y = 0; y < f->height; ++y)
      std::copy_n(rgb_->data[0] + static_cast<std::ptrdiff_t>(y) * rgb_->linesize[0], f->width * 3,
                  out.data.data() + static_cast<std::size_t>(y) * f->width * 3);
    return out;
  }

 private:
  const std::string& name_;
  SwsPtr sws_;
  FramePtr rgb_;
};

void check_frame_size(const std::string& name, int width, int height, long long max_pixels) {
  if (width <= 0 || height <= 0 || static_cast<long long>(width) * height > max_pixels)
    throw InputError(name, "video frames of " + std::to_string(width) + "x" + std::to_string(height) +
                               " pixels (at most " + std::to_string(max_pixels) + " pixels a frame)");
}

// The output frames' memory, checked before they are made (a frame repeated by the
// resampling is a copy).
void check_frames_memory(const std::string& name, std::size_t frames, int width, int height, double max_bytes) {
  const double bytes = static_cast<double>(frames) * width * height * 3;
  if (bytes > max_bytes)
    throw InputError(name, std::to_string(frames) + " video frames of " + std::to_string(width) + "x" +
                               std::to_string(height) + " need " + std::to_string(std::llround(bytes / (1 << 20))) +
                               " MiB decoded, more than the " +
                               std::to_string(std::llround(max_bytes / (1 << 20))) +
                               " MiB a video may take (its audio alone is animated in pieces)");
}


}  // namespace

bool has_audio_stream(const MediaSource& source) { return has_stream(source, AVMEDIA_TYPE_AUDIO); }
bool has_video_stream(const MediaSource& source) { return has_stream(source, AVMEDIA_TYPE_VIDEO); }

double stated_media_seconds(const MediaSource& source) {
  FormatPtr fmt = open_input(source);
  double seconds = 0;
  for (unsigned i = 0; i < fmt->nb_streams; ++i) seconds = std::max(seconds, stated_seconds(fmt.get(), fmt->streams[i]));
  return seconds;
}

std::size_t media_frame_count(const MediaSource& source, double audio_seconds, double fps) {
  if (!has_video_stream(source)) return static_cast<std::size_t>(std::ceil(audio_seconds * fps - 1e-9));
  const Video v = decode_video(source, {fps, false});
  if (v.frames.empty()) throw InputError(source.name(), "video stream has no frames");
  return reconcile_frames(source, v.frames.size(), audio_seconds, fps);
}

namespace {

// What one reading of a video stream learnt, beside its frames.
struct VideoStreamInfo {
  double source_fps = 0;
  int width = 0, height = 0;
  double header_seconds = 0;  // stated_seconds
  std::size_t dropped = 0;    // frames with out-of-order times
};

// Reads the first video stream once, handing every frame the clock accepts to
// accept(index among the accepted, time, frame), under the frame-size bound.
template <typename Accept>
VideoStreamInfo read_video_stream(const MediaSource& source, const VideoDecodeOptions& options, Accept&& accept) {
  const std::string& name = source.name();
  if (!(options.target_fps > 0)) throw InputError(name, "target frame rate must be positive");
  FormatPtr fmt = open_input(source);
  int stream = -1;
  CodecPtr dec = open_decoder(fmt.get(), AVMEDIA_TYPE_VIDEO, name, &stream);
  const AVStream* st = fmt->streams[stream];
  check_frame_size(name, dec->width > 0 ? dec->width : 1, dec->height > 0 ? dec->height : 1, options.max_frame_pixels);
  VideoStreamInfo info;
  info.source_fps = stream_rate(st, options.target_fps);
  info.header_seconds = stated_seconds(fmt.get(), st);
  const double tb = st->time_base.den > 0 && st->time_base.num > 0 ? av_q2d(st->time_base) : 0.0;
  const double start = st->start_time != AV_NOPTS_VALUE && tb > 0 ? st->start_time * tb : 0.0;
  FrameClock clock(source, info.source_fps);
  std::size_t accepted = 0;
  for_each_frame(fmt.get(), dec.get(), stream, name, [&](AVFrame* f) {
    const int64_t pts = f->best_effort_timestamp;
    const auto t = clock.next(pts != AV_NOPTS_VALUE && tb > 0 ? pts * tb - start : NAN);
    if (!t) return;
    check_frame_size(name, f->width, f->height, options.max_frame_pixels);
    if (accepted && (f->width != info.width || f->height != info.height))
      throw InputError(name, "video frames change size mid-stream");
    info.width = f->width;
    info.height = f->height;
    accept(accepted++, *t, f);
  });
  if (!accepted) throw InputError(name, "video stream holds no frames");
  info.dropped = clock.dropped();
  if (info.dropped)
    source.warn(std::to_string(info.dropped) + " video frames with out-of-order timestamps were dropped");
  return info;
}

// The video's rates and size, without frames.
Video described(const VideoStreamInfo& info, const VideoDecodeOptions& options) {
  Video video;
  video.source_fps = info.source_fps;
  video.fps = options.target_fps;
  video.width = info.width;
  video.height = info.height;
  return video;
}

// Thrown by a sink that wants no more frames; caught where the reading began.
struct StopReading {};

}  // namespace

Video decode_video(const MediaSource& source, const VideoDecodeOptions& options) {
  const std::string& name = source.name();
  std::vector<DecodedFrame> decoded;
  RgbConverter to_rgb(name);
  const VideoStreamInfo info = read_video_stream(source, options, [&](std::size_t, double t, AVFrame* f) {
    if (options.pixels) check_frames_memory(name, decoded.size() + 1, f->width, f->height, options.max_decoded_bytes);
    decoded.push_back({t, options.pixels ? to_rgb(f) : RgbImage{}});
  });
  Video video = described(info, options);
  std::vector<double> times;
  for (auto& d : decoded) times.push_back(d.time);
  const auto keep = select_frames(times, video.source_fps, video.fps);
  if (options.pixels) {
    // Frames the resampling skips are let go first, so the decoded and the output frames
    // together stay within the bound the output is held to.
    std::vector<bool> kept(decoded.size(), false);
    for (auto k : keep) kept[k] = true;
    for (std::size_t i = 0; i < decoded.size(); ++i)
      if (!kept[i]) decoded[i].image = RgbImage{};
    check_frames_memory(name, keep.size(), video.width, video.height, options.max_decoded_bytes);
  }
  check_against_header(source, "video", decoded.back().time - decoded.front().time + 1.0 / video.source_fps,
                       info.header_seconds);
  for (std::size_t i = 0; i < keep.size(); ++i) {
    VideoFrame vf;
    vf.time = decoded[keep[i]].time;
    // nearest-timestamp resampling may repeat a frame: move only its last use
    const bool reused = i + 1 < keep.size() && keep[i + 1] == keep[i];
    vf.image = reused ? decoded[keep[i]].image : std::move(decoded[keep[i]].image);
    video.frames.push_back(std::move(vf));
  }
  return video;
}

Video for_each_video_frame(const MediaSource& source, const std::function<bool(std::size_t, VideoFrame&)>& sink,
                           const VideoDecodeOptions& options) {
  // First the times alone, to choose the frames as decode_video does...
  std::vector<double> times;
  const VideoStreamInfo info =
      read_video_stream(source, options, [&](std::size_t, double t, AVFrame*) { times.push_back(t); });
  const auto keep = select_frames(times, info.source_fps, options.target_fps);
  check_against_header(source, "video", times.back() - times.front() + 1.0 / info.source_fps, info.header_seconds);
  const Video video = described(info, options);
  // ...then the pixels of the chosen ones, each handed on as it is converted.
  RgbConverter to_rgb(source.name());
  std::size_t next = 0;  // the next output frame
  try {
    read_video_stream(source, options, [&](std::size_t i, double t, AVFrame* f) {
      if (next >= keep.size() || keep[next] != i) return;
      VideoFrame vf;
      vf.time = t;
      if (options.pixels) vf.image = to_rgb(f);
      for (; next < keep.size() && keep[next] == i; ++next) {
        // a frame the resampling repeats is copied for all but its last use
        const bool repeated = next + 1 < keep.size() && keep[next + 1] == i;
        VideoFrame out = repeated ? VideoFrame(vf) : std::move(vf);
        if (!sink(next, out)) throw StopReading{};
      }
    });
  } catch (const StopReading&) {
    return video;
  }
  if (next < keep.size()) throw InputError(source.name(), "video changed while it was read");
  return video;
}

RgbImage first_video_frame(const MediaSource& source) {
  RgbImage first;
  RgbConverter to_rgb(source.name());
  try {
    read_video_stream(source, {}, [&](std::size_t, double, AVFrame* f) {
      first = to_rgb(f);
      throw StopReading{};
    });
  } catch (const StopReading&) {
  }
  return first;
}

}  // namespace talkhead
