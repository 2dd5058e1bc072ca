#include "media/ffmpeg_util.hpp"

#include <filesystem>

#include "core/error.hpp"

namespace talkhead::ffmpeg {

std::string error_text(int err) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
  ffmpeg::lib().av_strerror(err, buf, sizeof buf);
  return buf;
}

FormatPtr open_input(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path, "no such file");
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "is a directory, expected a media file");
  if (std::filesystem::file_size(path, ec) == 0) throw InputError(path, "empty file");
  AVFormatContext* raw = nullptr;
  int err = ffmpeg::lib().avformat_open_input(&raw, path.c_str(), nullptr, nullptr);
  if (err < 0) throw InputError(path, "not a readable media file (" + error_text(err) + ")");
  FormatPtr fmt(raw);
  err = ffmpeg::lib().avformat_find_stream_info(fmt.get(), nullptr);
  if (err < 0) throw InputError(path, "cannot read stream information (" + error_text(err) + ")");
  return fmt;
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
