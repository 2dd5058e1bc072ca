// Audio and video decoding (libavformat/libavcodec, libswresample, libswscale).
#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "media/ffmpeg_util.hpp"
#include "media/media.hpp"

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

}  // namespace

bool has_audio_stream(const std::filesystem::path& file) {
  FormatPtr fmt = open_input(file.string());
  return ffmpeg::lib().av_find_best_stream(fmt.get(), AVMEDIA_TYPE_AUDIO, -1, -1, nullptr, 0) >= 0;
}

bool has_video_stream(const std::filesystem::path& file) {
  FormatPtr fmt = open_input(file.string());
  return ffmpeg::lib().av_find_best_stream(fmt.get(), AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0) >= 0;
}

std::size_t media_frame_count(const std::filesystem::path& path, double audio_seconds, double fps) {
  if (has_video_stream(path)) {
    const Video v = decode_video(path, {fps, false});
    if (v.frames.empty()) throw InputError(path.string(), "video stream has no frames");
    return v.frames.size();
  }
  return static_cast<std::size_t>(std::ceil(audio_seconds * fps - 1e-9));
}

namespace {

struct DecodedFrame {
  double time;
  RgbImage image;
};

// Chooses which source frames make the output sequence at target_fps.
std::vector<std::size_t> select_frames(const std::vector<double>& times, double source_fps, double target_fps) {
  std::vector<std::size_t> keep;
  if (times.empty()) return keep;
  if (std::abs(source_fps - 2.0 * target_fps) < 0.01 * target_fps) {
    for (std::size_t i = 0; i < times.size(); i += 2) keep.push_back(i);
    return keep;
  }
  if (std::abs(source_fps - target_fps) < 0.01 * target_fps) {
    for (std::size_t i = 0; i < times.size(); ++i) keep.push_back(i);
    return keep;
  }
  double t0 = times.front();
  double span = times.back() - t0 + 1.0 / source_fps;
  std::size_t n = static_cast<std::size_t>(std::llround(span * target_fps));
  std::size_t j = 0;
  for (std::size_t k = 0; k < n; ++k) {
    double t = t0 + k / target_fps;
    while (j + 1 < times.size() && std::abs(times[j + 1] - t) <= std::abs(times[j] - t)) ++j;
    keep.push_back(j);
  }
  return keep;
}

}  // namespace

Video decode_video(const std::filesystem::path& file, const VideoDecodeOptions& options) {
  const std::string path = file.string();
  if (!(options.target_fps > 0)) throw InputError(path, "target frame rate must be positive");
  FormatPtr fmt = open_input(path);
  int stream = -1;
  CodecPtr dec = open_decoder(fmt.get(), AVMEDIA_TYPE_VIDEO, path, &stream);
  AVStream* st = fmt->streams[stream];
  AVRational rate = st->r_frame_rate.num ? st->r_frame_rate : st->avg_frame_rate;
  Video video;
  video.source_fps = rate.den ? av_q2d(rate) : options.target_fps;
  video.fps = options.target_fps;
  double tb = av_q2d(st->time_base);
  double start = st->start_time != AV_NOPTS_VALUE ? st->start_time * tb : 0.0;

  std::vector<DecodedFrame> decoded;
  SwsPtr sws;
  FramePtr rgb;
  for_each_frame(fmt.get(), dec.get(), stream, path, [&](AVFrame* f) {
    int64_t pts = f->best_effort_timestamp;
    double t = pts != AV_NOPTS_VALUE ? pts * tb - start : decoded.size() / video.source_fps;
    DecodedFrame out{t, {}};
    if (options.pixels) {
      // swscale's SIMD paths write past a tightly packed row, so convert into a padded
      // frame and copy the rows out.
      if (!rgb || rgb->width != f->width || rgb->height != f->height) {
        rgb.reset(ffmpeg::lib().av_frame_alloc());
        rgb->format = AV_PIX_FMT_RGB24;
        rgb->width = f->width;
        rgb->height = f->height;
        if (ffmpeg::lib().av_frame_get_buffer(rgb.get(), 64) < 0) throw InputError(path, "out of memory");
      }
      sws.reset(ffmpeg::lib().sws_getCachedContext(sws.release(), f->width, f->height, static_cast<AVPixelFormat>(f->format),
                                     f->width, f->height, AV_PIX_FMT_RGB24, SWS_BILINEAR, nullptr, nullptr,
                                     nullptr));
      if (!sws) throw InputError(path, "unsupported pixel format");
      ffmpeg::lib().sws_scale(sws.get(), f->data, f->linesize, 0, f->height, rgb->data, rgb->linesize);
      out.image.width = f->width;
      out.image.height = f->height;
      out.image.data.resize(static_cast<std::size_t>(f->width) * f->height * 3);
      for (int y = 0; y < f->height; ++y)
        std::copy_n(rgb->data[0] + static_cast<std::ptrdiff_t>(y) * rgb->linesize[0], f->width * 3,
                    out.image.data.data() + static_cast<std::size_t>(y) * f->width * 3);
    }
    video.width = f->width;
    video.height = f->height;
    decoded.push_back(std::move(out));
  });
  if (decoded.empty()) throw InputError(path, "video stream holds no frames");

  std::vector<double> times;
  for (auto& d : decoded) times.push_back(d.time);
  auto keep = select_frames(times, video.source_fps, video.fps);
  for (std::size_t i = 0; i < keep.size(); ++i) {
    VideoFrame vf;
    vf.time = decoded[keep[i]].time;
    // nearest-timestamp resampling may repeat a frame: move only its last use
    bool reused = i + 1 < keep.size() && keep[i + 1] == keep[i];
    vf.image = reused ? decoded[keep[i]].image : std::move(decoded[keep[i]].image);
    video.frames.push_back(std::move(vf));
  }
  return video;
}

}  // namespace talkhead
