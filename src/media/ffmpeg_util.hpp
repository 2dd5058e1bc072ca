// RAII holders and error text for FFmpeg objects (internal to the media module).
#pragma once
#include "media/ffmpeg_library.hpp"
#include "media/media_source.hpp"
#include <memory>
#include <string>

namespace talkhead::ffmpeg {

std::string error_text(int err);

// Closes an input; one read from memory (open_input of bytes) also frees its I/O context.
struct FormatCloser { void operator()(AVFormatContext* c) const; };
struct CodecFreer { void operator()(AVCodecContext* c) const { ffmpeg::lib().avcodec_free_context(&c); } };
struct FrameFreer { void operator()(AVFrame* f) const { ffmpeg::lib().av_frame_free(&f); } };
struct PacketFreer { void operator()(AVPacket* p) const { ffmpeg::lib().av_packet_free(&p); } };
struct SwrFreer { void operator()(SwrContext* s) const { ffmpeg::lib().swr_free(&s); } };
struct SwsFreer { void operator()(SwsContext* s) const { ffmpeg::lib().sws_freeContext(s); } };

using FormatPtr = std::unique_ptr<AVFormatContext, FormatCloser>;
using CodecPtr = std::unique_ptr<AVCodecContext, CodecFreer>;
using FramePtr = std::unique_ptr<AVFrame, FrameFreer>;
using PacketPtr = std::unique_ptr<AVPacket, PacketFreer>;
using SwrPtr = std::unique_ptr<SwrContext, SwrFreer>;
using SwsPtr = std::unique_ptr<SwsContext, SwsFreer>;

// Opens the source (a file, or its bytes through an AVIOContext over memory) and reads its
// stream info; throws InputError naming the source on failure.
FormatPtr open_input(const MediaSource& source);
// The duration a stream's header states, in seconds (0 when it states none, or only an
// estimate from the bit rate): the stream's own, or the container's when it is the file's one
// stream. The media policy's truncation check holds a decoded stream to it.
double stated_seconds(const AVFormatContext* fmt, const AVStream* st);

// Finds the best stream of `type` and opens its decoder; throws InputError if absent.
CodecPtr open_decoder(AVFormatContext* fmt, AVMediaType type, const std::string& path, int* stream_index);

}  // namespace talkhead::ffmpeg
