// FFmpeg's libraries, loaded on first use instead of at start-up (internal to the media
// module). Linked, they and the ~110 libraries they bring (x265, SVT-AV1, dav1d, libvpx, GnuTLS,
// ...) were nine tenths of the program's start-up (`talkhead --version` 0.09-0.12 s), though
// most commands never touch media. Every call into FFmpeg goes through ffmpeg::lib(); the
// function types come from FFmpeg's own headers, so a signature cannot drift.
#pragma once
extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/channel_layout.h>
#include <libavutil/error.h>
#include <libavutil/opt.h>
#include <libswresample/swresample.h>
#include <libswscale/swscale.h>
}

namespace talkhead::ffmpeg {

// Every FFmpeg function talkhead calls, with its library.
#define TALKHEAD_FFMPEG_FUNCTIONS(X) \
  X(avutil, av_channel_layout_copy) \
  X(avutil, av_channel_layout_default) \
  X(avutil, av_channel_layout_uninit) \
  X(avutil, av_d2q) \
  X(avutil, av_frame_alloc) \
  X(avutil, av_frame_free) \
  X(avutil, av_frame_get_buffer) \
  X(avutil, av_frame_make_writable) \
  X(avutil, av_frame_unref) \
  X(avutil, av_freep) \
  X(avutil, av_log_set_level) \
  X(avutil, av_malloc) \
  X(avutil, av_opt_set) \
  X(avutil, av_strerror) \
  X(swresample, swr_alloc_set_opts2) \
  X(swresample, swr_convert) \
  X(swresample, swr_free) \
  X(swresample, swr_get_out_samples) \
  X(swresample, swr_init) \
  X(swscale, sws_freeContext) \
  X(swscale, sws_getCachedContext) \
  X(swscale, sws_getContext) \
  X(swscale, sws_scale) \
  X(avcodec, av_packet_alloc) \
  X(avcodec, av_packet_free) \
  X(avcodec, av_packet_rescale_ts) \
  X(avcodec, av_packet_unref) \
  X(avcodec, avcodec_alloc_context3) \
  X(avcodec, avcodec_find_encoder) \
  X(avcodec, avcodec_free_context) \
  X(avcodec, avcodec_get_name) \
  X(avcodec, avcodec_open2) \
  X(avcodec, avcodec_parameters_from_context) \
  X(avcodec, avcodec_parameters_to_context) \
  X(avcodec, avcodec_receive_frame) \
  X(avcodec, avcodec_receive_packet) \
  X(avcodec, avcodec_send_frame) \
  X(avcodec, avcodec_send_packet) \
  X(avformat, av_find_best_stream) \
  X(avformat, av_interleaved_write_frame) \
  X(avformat, av_read_frame) \
  X(avformat, av_write_trailer) \
  X(avformat, avformat_alloc_context) \
  X(avformat, avformat_alloc_output_context2) \
  X(avformat, avformat_close_input) \
  X(avformat, avformat_find_stream_info) \
  X(avformat, avformat_free_context) \
  X(avformat, avformat_new_stream) \
  X(avformat, avformat_open_input) \
  X(avformat, avformat_write_header) \
  X(avformat, avio_alloc_context) \
  X(avformat, avio_closep) \
  X(avformat, avio_context_free) \
  X(avformat, avio_open)

struct Library {
#define TALKHEAD_FFMPEG_POINTER(lib, name) decltype(&::name) name = nullptr;
  TALKHEAD_FFMPEG_FUNCTIONS(TALKHEAD_FFMPEG_POINTER)
#undef TALKHEAD_FFMPEG_POINTER
};

// The libraries of the FFmpeg major versions talkhead was built against (libavcodec.so.59,
// ...), loaded once, thread-safe; FFmpeg's own logging is set to fatal errors only.
// Throws std::runtime_error naming the library when one cannot be loaded or lacks a function.
const Library& lib();

}  // namespace talkhead::ffmpeg
