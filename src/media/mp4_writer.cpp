// MP4 writing: H.264 (libx264 through libavcodec) + AAC, interleaved by time.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "media/ffmpeg_util.hpp"
#include "media/media.hpp"

namespace talkhead {
using namespace ffmpeg;

namespace {

struct Output {
  AVFormatContext* fmt = nullptr;
  ~Output() {
    if (fmt) {
      if (fmt->pb) ffmpeg::lib().avio_closep(&fmt->pb);
      ffmpeg::lib().avformat_free_context(fmt);
    }
  }
};

void check(int err, const std::string& path, const char* what) {
  if (err < 0) throw InputError(path, std::string(what) + " (" + error_text(err) + ")");
}

// Drains every packet the encoder has ready into the muxer.
void drain(AVCodecContext* enc, AVStream* st, AVFormatContext* fmt, const std::string& path) {
  PacketPtr pkt(ffmpeg::lib().av_packet_alloc());
  while (true) {
    int err = ffmpeg::lib().avcodec_receive_packet(enc, pkt.get());
    if (err == AVERROR(EAGAIN) || err == AVERROR_EOF) return;
    check(err, path, "encoding failed");
    ffmpeg::lib().av_packet_rescale_ts(pkt.get(), enc->time_base, st->time_base);
    pkt->stream_index = st->index;
    check(ffmpeg::lib().av_interleaved_write_frame(fmt, pkt.get()), path, "writing failed");
  }
}

CodecPtr make_encoder(AVCodecID id, const std::string& path) {
  const AVCodec* codec = ffmpeg::lib().avcodec_find_encoder(id);
  if (!codec) throw InputError(path, std::string("no encoder for ") + ffmpeg::lib().avcodec_get_name(id) + " in this FFmpeg");
  return CodecPtr(ffmpeg::lib().avcodec_alloc_context3(codec));
}

}  // namespace

void write_mp4(const std::filesystem::path& target, const std::vector<RgbImage>& frames, double fps,
               const Audio* audio, int crf) {
  const std::string tpath = target.string();
  if (frames.empty()) throw InputError(tpath, "no frames to write");
  const int w = frames[0].width, h = frames[0].height;
  for (const auto& f : frames)
    if (f.width != w || f.height != h || f.data.size() != static_cast<std::size_t>(w) * h * 3)
      throw InputError(tpath, "frames differ in size");
  // One frame is copied at a time, as the encoder needs it.
  write_mp4(target, frames.size(), [&](std::size_t k) { return frames[k]; }, fps, audio, crf);
}

void write_mp4(const std::filesystem::path& target, std::size_t count, const std::function<RgbImage(std::size_t)>& make,
               double fps, const Audio* audio, int crf) {
  if (!audio) return write_mp4(target, count, make, fps, static_cast<AudioReader*>(nullptr), crf);
  if (audio->samples.empty()) throw InputError(target.string(), "audio track is empty");
  AudioReader reader(*audio, target.string());
  write_mp4(target, count, make, fps, &reader, crf);
}

void write_mp4(const std::filesystem::path& target, std::size_t count, const std::function<RgbImage(std::size_t)>& make,
               double fps, AudioReader* audio, int crf) {
  const std::string tpath = target.string();
  if (count == 0) throw InputError(tpath, "no frames to write");
  if (crf < 0 || crf > 51) throw std::invalid_argument("write_mp4: crf must be in [0, 51]");
  if (!(fps > 0)) throw InputError(tpath, "frame rate must be positive");
  RgbImage current = make(0);
  const int w = current.width, h = current.height;
  if (w <= 0 || h <= 0 || current.data.size() != static_cast<std::size_t>(w) * h * 3)
    throw InputError(tpath, "frame 0 has a bad size");
  const int ew = w + (w & 1), eh = h + (h & 1);  // yuv420p needs even sizes

  AtomicFile file(target);
  const std::string path = file.temp_path().string();
  Output out;
  check(ffmpeg::lib().avformat_alloc_output_context2(&out.fmt, nullptr, "mp4", path.c_str()), tpath, "cannot create MP4");

  CodecPtr venc = make_encoder(AV_CODEC_ID_H264, tpath);
  AVRational vtb = ffmpeg::lib().av_d2q(1.0 / fps, 100000);
  venc->width = ew;
  venc->height = eh;
  venc->pix_fmt = AV_PIX_FMT_YUV420P;
  venc->time_base = vtb;
  venc->framerate = av_inv_q(vtb);
  venc->gop_size = 25;
  // x264's frame threads give the same bytes as one thread (it is only non-deterministic
  // when asked to be), so the encoder may use both cores while frames are drawn.
  venc->thread_count = 2;
  if (out.fmt->oformat->flags & AVFMT_GLOBALHEADER) venc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  ffmpeg::lib().av_opt_set(venc->priv_data, "preset", "veryfast", 0);
  ffmpeg::lib().av_opt_set(venc->priv_data, "crf", std::to_string(crf).c_str(), 0);
  check(ffmpeg::lib().avcodec_open2(venc.get(), venc->codec, nullptr), tpath, "cannot open H.264 encoder");
  AVStream* vst = ffmpeg::lib().avformat_new_stream(out.fmt, nullptr);
  vst->time_base = vtb;
  vst->avg_frame_rate = venc->framerate;
  ffmpeg::lib().avcodec_parameters_from_context(vst->codecpar, venc.get());

  CodecPtr aenc;
  AVStream* ast = nullptr;
  if (audio) {
    aenc = make_encoder(AV_CODEC_ID_AAC, tpath);
    aenc->sample_fmt = AV_SAMPLE_FMT_FLTP;
    aenc->sample_rate = audio->sample_rate();
    aenc->ch_layout = AV_CHANNEL_LAYOUT_MONO;
    aenc->bit_rate = 64000;
    // The fast coder: libavcodec outside x264 (its symbols unresolved; AAC is the only other
    // codec of a WAV-to-MP4 run) was 16 % of a long line's perf samples with the default coder.
    ffmpeg::lib().av_opt_set(aenc->priv_data, "aac_coder", "fast", 0);
    aenc->time_base = {1, audio->sample_rate()};
    if (out.fmt->oformat->flags & AVFMT_GLOBALHEADER) aenc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    check(ffmpeg::lib().avcodec_open2(aenc.get(), aenc->codec, nullptr), tpath, "cannot open AAC encoder");
    ast = ffmpeg::lib().avformat_new_stream(out.fmt, nullptr);
    ast->time_base = aenc->time_base;
    ffmpeg::lib().avcodec_parameters_from_context(ast->codecpar, aenc.get());
  }

  check(ffmpeg::lib().avio_open(&out.fmt->pb, path.c_str(), AVIO_FLAG_WRITE), tpath, "cannot open for writing");
  check(ffmpeg::lib().avformat_write_header(out.fmt, nullptr), tpath, "cannot write MP4 header");

  SwsPtr sws(ffmpeg::lib().sws_getContext(w, h, AV_PIX_FMT_RGB24, ew, eh, AV_PIX_FMT_YUV420P, SWS_BICUBIC, nullptr, nullptr,
                            nullptr));
  FramePtr vframe(ffmpeg::lib().av_frame_alloc());
  vframe->format = AV_PIX_FMT_YUV420P;
  vframe->width = ew;
  vframe->height = eh;
  check(ffmpeg::lib().av_frame_get_buffer(vframe.get(), 0), tpath, "out of memory");

  FramePtr rgb(ffmpeg::lib().av_frame_alloc());
  rgb->format = AV_PIX_FMT_RGB24;
  rgb->width = w;
  rgb->height = h;
  check(ffmpeg::lib().av_frame_get_buffer(rgb.get(), 64), tpath, "out of memory");

  FramePtr aframe;
  int asize = 0;
  if (aenc) {
    asize = aenc->frame_size > 0 ? aenc->frame_size : 1024;
    aframe.reset(ffmpeg::lib().av_frame_alloc());
    aframe->format = AV_SAMPLE_FMT_FLTP;
    aframe->sample_rate = audio->sample_rate();
    aframe->nb_samples = asize;
    ffmpeg::lib().av_channel_layout_copy(&aframe->ch_layout, &aenc->ch_layout);
    check(ffmpeg::lib().av_frame_get_buffer(aframe.get(), 0), tpath, "out of memory");
  }

  std::size_t vi = 0, ai = 0;
  bool audio_left = audio != nullptr;
  while (vi < count || audio_left) {
    double vt = vi < count ? vi / fps : INFINITY;
    double at = audio_left ? static_cast<double>(ai) / audio->sample_rate() : INFINITY;
    if (vt <= at) {
      check(ffmpeg::lib().av_frame_make_writable(vframe.get()), tpath, "out of memory");
      if (vi > 0) current = make(vi);
      if (current.width != w || current.height != h || current.data.size() != static_cast<std::size_t>(w) * h * 3)
        throw InputError(tpath, "frames differ in size");
      // swscale reads past a tightly packed row: go through a padded RGB frame
      for (int y = 0; y < h; ++y)
        std::copy_n(current.data.data() + static_cast<std::size_t>(y) * w * 3, w * 3,
                    rgb->data[0] + static_cast<std::ptrdiff_t>(y) * rgb->linesize[0]);
      ffmpeg::lib().sws_scale(sws.get(), rgb->data, rgb->linesize, 0, h, vframe->data, vframe->linesize);
      vframe->pts = static_cast<int64_t>(vi);
      check(ffmpeg::lib().avcodec_send_frame(venc.get(), vframe.get()), tpath, "encoding failed");
      drain(venc.get(), vst, out.fmt, tpath);
      ++vi;
    } else {
      check(ffmpeg::lib().av_frame_make_writable(aframe.get()), tpath, "out of memory");
      float* dst = reinterpret_cast<float*>(aframe->data[0]);
      const int n = static_cast<int>(audio->read(dst, static_cast<std::size_t>(asize)));
      if (n < asize) audio_left = false;  // the track has ended
      if (n == 0) continue;  // (an empty track is the reader's error, at its first read)
      std::fill(dst + n, dst + asize, 0.0f);
      aframe->nb_samples = n == asize ? asize : n;
      aframe->pts = static_cast<int64_t>(ai);
      check(ffmpeg::lib().avcodec_send_frame(aenc.get(), aframe.get()), tpath, "encoding failed");
      drain(aenc.get(), ast, out.fmt, tpath);
      ai += n;
    }
  }
  check(ffmpeg::lib().avcodec_send_frame(venc.get(), nullptr), tpath, "encoding failed");
  drain(venc.get(), vst, out.fmt, tpath);
  if (aenc) {
    check(ffmpeg::lib().avcodec_send_frame(aenc.get(), nullptr), tpath, "encoding failed");
    drain(aenc.get(), ast, out.fmt, tpath);
  }
  check(ffmpeg::lib().av_write_trailer(out.fmt), tpath, "cannot finish MP4");
  ffmpeg::lib().avio_closep(&out.fmt->pb);
  file.commit();
}

}  // namespace talkhead
