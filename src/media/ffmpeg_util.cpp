#include "media/ffmpeg_util.hpp"

#include <algorithm>
#include <cstring>
#include <filesystem>

#include "core/error.hpp"

namespace talkhead::ffmpeg {
namespace {

// The read position in a source's bytes: the opaque state of an AVIOContext over memory.
struct MemoryReader {
  const std::string* bytes = nullptr;
  std::int64_t at = 0;
};

int read_memory(void* opaque, uint8_t* buf, int size) {
  auto& r = *static_cast<MemoryReader*>(opaque);
  const auto left = static_cast<std::int64_t>(r.bytes->size()) - r.at;
  if (left <= 0) return AVERROR_EOF;
  const int n = static_cast<int>(std::min<std::int64_t>(size, left));
  std::memcpy(buf, r.bytes->data() + r.at, static_cast<std::size_t>(n));
  r.at += n;
  return n;
}

int64_t seek_memory(void* opaque, int64_t offset, int whence) {
  auto& r = *static_cast<MemoryReader*>(opaque);
  const auto size = static_cast<std::int64_t>(r.bytes->size());
  if (whence & AVSEEK_SIZE) return size;
  std::int64_t to = 0;
  bool overflow = false;
  switch (whence & ~AVSEEK_FORCE) {
    case SEEK_SET: to = offset; break;
    case SEEK_CUR: overflow = __builtin_add_overflow(r.at, offset, &to); break;
    case SEEK_END: overflow = __builtin_add_overflow(size, offset, &to); break;
    default: return AVERROR(EINVAL);
  }
  if (overflow) return AVERROR(EINVAL);
  if (to < 0 || to > size) return AVERROR(EINVAL);
  r.at = to;
  return to;
}

// Bytes in memory are one file: a playlist or concat list among them (HLS, DASH, ffconcat)
// may not make FFmpeg open other files or URLs on the reader's machine.
int refuse_nested_io(AVFormatContext*, AVIOContext**, const char*, int, AVDictionary**) { return AVERROR(EPERM); }

void free_memory_io(AVIOContext* pb) {
  if (!pb) return;
  delete static_cast<MemoryReader*>(pb->opaque);
  ffmpeg::lib().av_freep(static_cast<void*>(&pb->buffer));
  ffmpeg::lib().avio_context_free(&pb);
}

// An AVFormatContext reading `bytes` (which must outlive it) through a memory AVIOContext.
AVFormatContext* memory_context(const std::string& bytes, const std::string& name) {
  constexpr int kBuffer = 1 << 16;
  auto* buffer = static_cast<unsigned char*>(ffmpeg::lib().av_malloc(kBuffer));
  if (!buffer) throw InputError(name, "out of memory opening the media");
  auto* reader = new MemoryReader{&bytes, 0};
  AVIOContext* pb = ffmpeg::lib().avio_alloc_context(buffer, kBuffer, 0, reader, read_memory, nullptr, seek_memory);
  AVFormatContext* ctx = pb ? ffmpeg::lib().avformat_alloc_context() : nullptr;
  if (!ctx) {
    if (pb) {
      free_memory_io(pb);
    } else {
      delete reader;
      ffmpeg::lib().av_freep(static_cast<void*>(&buffer));
    }
    throw InputError(name, "out of memory opening the media");
  }
  ctx->pb = pb;
  ctx->flags |= AVFMT_FLAG_CUSTOM_IO;
  ctx->io_open = refuse_nested_io;
  return ctx;
}

}  // namespace

void FormatCloser::operator()(AVFormatContext* c) const {
  AVIOContext* own = (c->flags & AVFMT_FLAG_CUSTOM_IO) ? c->pb : nullptr;
  ffmpeg::lib().avformat_close_input(&c);
  free_memory_io(own);
}

std::string error_text(int err) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
  ffmpeg::lib().av_strerror(err, buf, sizeof buf);
  return buf;
}

FormatPtr open_input(const MediaSource& source) {
  const std::string& name = source.name();
  AVFormatContext* raw = nullptr;
  AVIOContext* pb = nullptr;  // ours when reading memory: avformat_open_input never frees it
  if (source.in_memory()) {
    if (source.bytes().empty()) throw InputError(name, "empty file");
    raw = memory_context(source.bytes(), name);
    pb = raw->pb;
  } else {
    std::error_code ec;
    const auto& path = source.path();
    if (!std::filesystem::exists(path, ec)) throw InputError(name, "no such file");
    if (std::filesystem::is_directory(path, ec)) throw InputError(name, "is a directory, expected a media file");
    if (std::filesystem::file_size(path, ec) == 0) throw InputError(name, "empty file");
  }
  const char* url = source.in_memory() ? nullptr : name.c_str();
  int err = ffmpeg::lib().avformat_open_input(&raw, url, nullptr, nullptr);
  if (err < 0) {  // the context is freed, a custom I/O context is not
    free_memory_io(pb);
    throw InputError(name, "not a readable media file (" + error_text(err) + ")");
  }
  FormatPtr fmt(raw);
  err = ffmpeg::lib().avformat_find_stream_info(fmt.get(), nullptr);
  if (err < 0) throw InputError(name, "cannot read stream information (" + error_text(err) + ")");
  return fmt;
}

double stated_seconds(const AVFormatContext* fmt, const AVStream* st) {
  if (fmt->duration_estimation_method == AVFMT_DURATION_FROM_BITRATE) return 0;  // a guess
  if (st->duration != AV_NOPTS_VALUE && st->duration > 0 && st->time_base.den > 0)
    return static_cast<double>(st->duration) * av_q2d(st->time_base);
  if (fmt->nb_streams == 1 && fmt->duration != AV_NOPTS_VALUE && fmt->duration > 0)
    return static_cast<double>(fmt->duration) / AV_TIME_BASE;
  return 0;
}

CodecPtr open_decoder(AVFormatContext* fmt, AVMediaType type, const std::string& path, int* stream_index) {
  const AVCodec* codec = nullptr;
  int idx = ffmpeg::lib().av_find_best_stream(fmt, type, -1, -1, &codec, 0);
  const char* kind = type == AVMEDIA_TYPE_AUDIO ? "audio" : "video";
  if (idx < 0 || !codec) throw InputError(path, std::string("has no decodable ") + kind + " stream");
  CodecPtr ctx(ffmpeg::lib().avcodec_alloc_context3(codec));
  if (!ctx) throw InputError(path, "out of memory opening decoder");
  int err = ffmpeg::lib().avcodec_parameters_to_context(ctx.get(), fmt->streams[idx]->codecpar);
  if (err >= 0) {
    ctx->thread_count = 1;  // corpus-level parallelism is done by the callers
    err = ffmpeg::lib().avcodec_open2(ctx.get(), codec, nullptr);
  }
  if (err < 0) throw InputError(path, std::string("cannot open ") + kind + " decoder (" + error_text(err) + ")");
  *stream_index = idx;
  return ctx;
}

}  // namespace talkhead::ffmpeg
